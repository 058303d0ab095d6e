<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DuffingME"
  guid="{5f0c8a4e-3b7d-4e61-9a2f-d0ff1e5a0036}"
  description="Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (model exchange, from C)"
  author="ppctl tests"
  generationTool="hand-written (crates/ppctl-fmu/tests/plants/duffing_me)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="DuffingME" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="duffing_me2.c"/>
    </SourceFiles>
  </ModelExchange>

  <LogCategories>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-4"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="control input (after the actuator)">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 2 --><ScalarVariable name="d" valueReference="1" causality="input" variability="continuous" description="disturbance">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 --><ScalarVariable name="x1" valueReference="2" causality="output" variability="continuous" initial="exact" description="position, a continuous state; its start is x1(0)">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 4 --><ScalarVariable name="x2" valueReference="3" causality="output" variability="continuous" initial="exact" description="velocity, a continuous state; its start is x2(0)">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 5 --><ScalarVariable name="delta" valueReference="4" causality="parameter" variability="tunable" description="damping">
      <Real start="0.3" min="0"/>
    </ScalarVariable>
    <!-- index 6 --><ScalarVariable name="alpha" valueReference="5" causality="parameter" variability="tunable" description="linear stiffness">
      <Real start="-1"/>
    </ScalarVariable>
    <!-- index 7 --><ScalarVariable name="beta" valueReference="6" causality="parameter" variability="tunable" description="cubic stiffness">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 8 --><ScalarVariable name="der(x1)" valueReference="7" causality="local" variability="continuous" initial="calculated" description="x1'">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- index 9 --><ScalarVariable name="der(x2)" valueReference="8" causality="local" variability="continuous" initial="calculated" description="x2'">
      <Real derivative="4"/>
    </ScalarVariable>
    <!-- index 10 --><ScalarVariable name="time" valueReference="9" causality="independent" variability="continuous" description="time">
      <Real/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="8" dependencies="4"/>
      <Unknown index="9" dependencies="1 2 3 4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="9"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
