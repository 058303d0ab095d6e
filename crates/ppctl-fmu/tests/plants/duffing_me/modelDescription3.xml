<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="DuffingME"
  instantiationToken="{5f0c8a4e-3b7d-4e61-9a2f-d0ff1e5a0036}"
  description="Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (model exchange, from C)"
  author="ppctl tests"
  generationTool="hand-written (crates/ppctl-fmu/tests/plants/duffing_me)"
  variableNamingConvention="structured">

  <ModelExchange modelIdentifier="DuffingME"/>

  <LogCategories>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-4"/>

  <ModelVariables>
    <Float64 name="time" valueReference="9" causality="independent" variability="continuous" description="time"/>
    <Float64 name="u" valueReference="0" causality="input" start="0" description="control input (after the actuator)"/>
    <Float64 name="d" valueReference="1" causality="input" start="0" description="disturbance"/>
    <Float64 name="x1" valueReference="2" causality="output" initial="exact" start="1" description="position, a continuous state; its start is x1(0)"/>
    <Float64 name="x2" valueReference="3" causality="output" initial="exact" start="0" description="velocity, a continuous state; its start is x2(0)"/>
    <Float64 name="delta" valueReference="4" causality="parameter" variability="tunable" start="0.3" min="0" description="damping"/>
    <Float64 name="alpha" valueReference="5" causality="parameter" variability="tunable" start="-1" description="linear stiffness"/>
    <Float64 name="beta" valueReference="6" causality="parameter" variability="tunable" start="1" description="cubic stiffness"/>
    <Float64 name="der(x1)" valueReference="7" causality="local" initial="calculated" derivative="2" description="x1'"/>
    <Float64 name="der(x2)" valueReference="8" causality="local" initial="calculated" derivative="3" description="x2'"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="7" dependencies="3"/>
    <ContinuousStateDerivative valueReference="8" dependencies="0 1 2 3"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
  </ModelStructure>

</fmiModelDescription>
