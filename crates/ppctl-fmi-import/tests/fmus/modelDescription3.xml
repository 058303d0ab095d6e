<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Duffing3"
  instantiationToken="{d0ff1e5a-ppct-4fmi-import-duffing30036}"
  description="Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (ppctl-fmi-import's FMI 3.0 test FMU)"
  generationTool="hand-written (crates/ppctl-fmi-import/tests/fmus)"
  variableNamingConvention="structured">

  <ModelExchange modelIdentifier="duffing3"/>
  <CoSimulation modelIdentifier="duffing3" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="1e-4"/>

  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusError"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>

  <ModelVariables>
    <Float64 name="time" valueReference="12" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" causality="input" start="0"/>
    <Float64 name="d" valueReference="1" causality="input" start="0"/>
    <Float64 name="x1" valueReference="2" causality="output" initial="exact" start="1"/>
    <Float64 name="x2" valueReference="3" causality="output" initial="exact" start="0"/>
    <Float64 name="delta" valueReference="4" causality="parameter" variability="tunable" start="0.3" min="0" description="damping"/>
    <Float64 name="alpha" valueReference="5" causality="parameter" variability="tunable" start="-1"/>
    <Float64 name="beta" valueReference="6" causality="parameter" variability="tunable" start="1"/>
    <Float64 name="h" valueReference="7" causality="parameter" variability="fixed" start="1e-4" description="internal RK4 step of co-simulation"/>
    <Float64 name="der(x1)" valueReference="8" derivative="2"/>
    <Float64 name="der(x2)" valueReference="9" derivative="3"/>
    <Float64 name="fault" valueReference="10" causality="parameter" variability="tunable" start="0" description="failure to inject (see duffing3.c)"/>
    <Float64 name="t_kick" valueReference="11" causality="parameter" variability="fixed" start="0" description="time of the kick x2 += 1 (model exchange; 0: none)"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="8"/>
    <ContinuousStateDerivative valueReference="9"/>
  </ModelStructure>
</fmiModelDescription>
