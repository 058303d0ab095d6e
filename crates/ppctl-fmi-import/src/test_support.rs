//! What the tests of the model description and its parser share: two model descriptions, of
//! FMI 2.0 and 3.0, and how to read one.

use std::path::Path;

use crate::description::ModelDescription;
use crate::error::{ImportError, Result};

pub(crate) const DUFFING: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Duffing" guid="{abc}"
    generationTool="hand" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="duffing" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="duffing_cs" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false"/>
  <TypeDefinitions>
    <SimpleType name="Position"><Real unit="m" min="-10" max="10" nominal="2"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" causality="output" initial="exact">
      <Real declaredType="Position" start="1" max="5"/></ScalarVariable>
    <ScalarVariable name="x2" valueReference="3"><Real/></ScalarVariable>
    <ScalarVariable name="delta" valueReference="4" causality="parameter" variability="tunable"
        description="damping"><Real start="0.3" min="0"/></ScalarVariable>
    <ScalarVariable name="h" valueReference="5" causality="parameter" variability="fixed"><Real start="1e-4"/></ScalarVariable>
    <ScalarVariable name="der(x1)" valueReference="6"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="der(x2)" valueReference="7"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="8" variability="constant"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="omega" valueReference="9" causality="calculatedParameter" variability="fixed"><Real/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Integer start="2"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="1" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
    <ScalarVariable name="time" valueReference="10" causality="independent"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
    <Derivatives><Unknown index="7"/><Unknown index="6"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>"#;

pub(crate) const DUFFING3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Duffing3" instantiationToken="{tok}"
    generationTool="hand">
  <ModelExchange modelIdentifier="duffing3" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="duffing3_cs" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUState="true" fixedInternalStepSize="1e-4"/>
  <TypeDefinitions>
    <Float64Type name="Position" unit="m" min="-10" max="10" nominal="2"/>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float64 name="x1" valueReference="2" causality="output" initial="exact" declaredType="Position" start="1" max="5">
      <Alias name="position" description="x1 by another name"/>
    </Float64>
    <Float64 name="x2" valueReference="3" causality="local"/>
    <Float64 name="delta" valueReference="4" causality="parameter" variability="tunable" start="0.3" min="0" description="damping"/>
    <Float64 name="h" valueReference="5" causality="parameter" variability="fixed" start="1e-4"/>
    <Float64 name="der(x1)" valueReference="6" derivative="2"/>
    <Float64 name="der(x2)" valueReference="7" derivative="3"/>
    <Float64 name="omega" valueReference="8" causality="calculatedParameter" variability="fixed"/>
    <Float64 name="g" valueReference="9" variability="constant" start="9.81"/>
    <Float64 name="z" valueReference="10" causality="local"/>
    <UInt16 name="n" valueReference="11" causality="structuralParameter" variability="fixed" start="3"/>
    <Int32 name="mode" valueReference="12" causality="parameter" variability="fixed" start="2"/>
    <Boolean name="on" valueReference="13" causality="parameter" variability="fixed" start="true"/>
    <Float32 name="f32" valueReference="14" causality="output"/>
    <String name="label" valueReference="15" causality="parameter" variability="fixed"><Start value="hi"/></String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="14"/>
    <ContinuousStateDerivative valueReference="7"/>
    <ContinuousStateDerivative valueReference="6"/>
    <InitialUnknown valueReference="6"/>
    <EventIndicator valueReference="10"/>
  </ModelStructure>
</fmiModelDescription>"#;

pub(crate) fn parse(xml: &str) -> Result<ModelDescription> {
    ModelDescription::parse(xml, Path::new("test.fmu"))
}

pub(crate) fn malformed(xml: &str) -> (u32, String) {
    match parse(xml) {
        Err(ImportError::DescriptionMalformed { line, message, .. }) => (line, message),
        other => panic!("expected DescriptionMalformed, got {other:?}"),
    }
}
