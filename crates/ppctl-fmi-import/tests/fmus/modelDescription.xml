<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Duffing"
  guid="{d0ff1e5a-ppct-4fmi-import-duffing00036}"
  description="Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (ppctl-fmi-import's test FMU)"
  generationTool="hand-written (crates/ppctl-fmi-import/tests/fmus)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="duffing"/>
  <CoSimulation modelIdentifier="duffing" canHandleVariableCommunicationStepSize="true"/>

  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusError"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="d" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="x1" valueReference="2" causality="output" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="x2" valueReference="3" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="delta" valueReference="4" causality="parameter" variability="tunable" description="damping"><Real start="0.3" min="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="alpha" valueReference="5" causality="parameter" variability="tunable"><Real start="-1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="beta" valueReference="6" causality="parameter" variability="tunable"><Real start="1"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="h" valueReference="7" causality="parameter" variability="fixed" description="internal RK4 step of co-simulation"><Real start="1e-4"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="der(x1)" valueReference="8"><Real derivative="3"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="der(x2)" valueReference="9"><Real derivative="4"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="fault" valueReference="10" causality="parameter" variability="tunable" description="failure to inject (see duffing.c)"><Real start="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="t_kick" valueReference="11" causality="parameter" variability="fixed" description="time of the kick x2 += 1 (model exchange; 0: none)"><Real start="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="time" valueReference="12" causality="independent"><Real/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </Derivatives>
  </ModelStructure>
</fmiModelDescription>
