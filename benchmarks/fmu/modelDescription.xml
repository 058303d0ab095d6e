<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FlexibleJoint"
  guid="{6a0f3c2e-8d41-4b7a-9e15-f1e7b0c40036}"
  description="Flexible-joint arm of benchmarks/flexible-joint.toml (order 4): x1' = x2, x2' = x3, x3' = x4, x4' = a*sin(x1)*x2^2 - a*cos(x1)*x3 - (k_j + k_i)*x3 - k_j*a*sin(x1) + u + d (model exchange, from C)"
  author="ppctl benchmark"
  generationTool="hand-written (benchmarks/fmu)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="FlexibleJoint" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="flexible_joint.c"/>
    </SourceFiles>
  </ModelExchange>

  <LogCategories>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-4"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="torque after the actuator">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 2 --><ScalarVariable name="d" valueReference="1" causality="input" variability="continuous" description="disturbance">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 --><ScalarVariable name="x1" valueReference="2" causality="output" variability="continuous" initial="exact" description="link angle y, a continuous state; its start is x1(0)">
      <Real start="0.4"/>
    </ScalarVariable>
    <!-- index 4 --><ScalarVariable name="x2" valueReference="3" causality="output" variability="continuous" initial="exact" description="y', a continuous state">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 5 --><ScalarVariable name="x3" valueReference="4" causality="output" variability="continuous" initial="exact" description="y'', a continuous state">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 6 --><ScalarVariable name="x4" valueReference="5" causality="output" variability="continuous" initial="exact" description="y''', a continuous state">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 7 --><ScalarVariable name="a" valueReference="6" causality="parameter" variability="tunable" description="MgL/I (1/s^2)">
      <Real start="10"/>
    </ScalarVariable>
    <!-- index 8 --><ScalarVariable name="k_i" valueReference="7" causality="parameter" variability="tunable" description="k/I, joint stiffness over link inertia (1/s^2)">
      <Real start="100"/>
    </ScalarVariable>
    <!-- index 9 --><ScalarVariable name="k_j" valueReference="8" causality="parameter" variability="tunable" description="k/J, joint stiffness over motor inertia (1/s^2)">
      <Real start="100"/>
    </ScalarVariable>
    <!-- index 10 --><ScalarVariable name="der(x1)" valueReference="9" causality="local" variability="continuous" initial="calculated" description="x1'">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- index 11 --><ScalarVariable name="der(x2)" valueReference="10" causality="local" variability="continuous" initial="calculated" description="x2'">
      <Real derivative="4"/>
    </ScalarVariable>
    <!-- index 12 --><ScalarVariable name="der(x3)" valueReference="11" causality="local" variability="continuous" initial="calculated" description="x3'">
      <Real derivative="5"/>
    </ScalarVariable>
    <!-- index 13 --><ScalarVariable name="der(x4)" valueReference="12" causality="local" variability="continuous" initial="calculated" description="x4' = f + u + d">
      <Real derivative="6"/>
    </ScalarVariable>
    <!-- index 14 --><ScalarVariable name="time" valueReference="13" causality="independent" variability="continuous" description="time">
      <Real/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </Outputs>
    <Derivatives>
      <Unknown index="10" dependencies="4"/>
      <Unknown index="11" dependencies="5"/>
      <Unknown index="12" dependencies="6"/>
      <Unknown index="13" dependencies="1 2 3 4 5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
