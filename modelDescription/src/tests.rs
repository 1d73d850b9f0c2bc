use super::*;

/// A description in the style of another exporter: vendor annotations, attributes this crate
/// does not model, comments, an enumeration type and a dependency list.
const FOREIGN: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- written by some other tool -->
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall" guid="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
  generationDateAndTime="2024-01-01T00:00:00Z" numberOfEventIndicators="1" vendorAttribute="x">
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="1" canGetAndSetFMUstate="true">
    <SourceFiles><File name="model.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <VendorAnnotations><Tool name="Dymola"><Anything deep="1"><More/></Anything></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" initial="exact"><Real start="1" unit="m"/>
      <Annotations><Tool name="x"/></Annotations></ScalarVariable>
    <ScalarVariable name="g" valueReference="2" causality="parameter" variability="fixed"><Real start="-9.81" unit="m/s2" min="-INF"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="3" causality="input"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies="" /></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies="3 4" dependenciesKind="dependent dependent"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn reads_a_foreign_description_ignoring_what_it_does_not_model() {
    let md = ModelDescription::from_xml(FOREIGN).unwrap();
    assert_eq!(md.model_name, "BouncingBall");
    assert_eq!(md.co_simulation_identifier(), Some("BouncingBall"));
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(md.model_variables.variables.len(), 4);
    let g = md.variable("g").unwrap();
    assert_eq!(g.real.as_ref().unwrap().start, Some(-9.81));
    assert_eq!(g.real.as_ref().unwrap().min, Some(f64::NEG_INFINITY));
    assert_eq!(
        md.variable("mode").unwrap().value_kind(),
        Ok(ValueKind::Enumeration)
    );
    assert_eq!(md.variable("h").unwrap().causality, Causality::Output);
    let outputs = &md.model_structure.outputs.as_ref().unwrap().unknowns;
    assert_eq!(outputs[0].dependencies, Some(vec![]));
    let init = &md
        .model_structure
        .initial_unknowns
        .as_ref()
        .unwrap()
        .unknowns;
    assert_eq!(init[0].dependencies, Some(vec![3, 4]));
    assert_eq!(md.index_of("mode"), Some(4));
}

#[test]
fn defaults_follow_the_standard() {
    let md = ModelDescription::from_xml(FOREIGN).unwrap();
    let time = md.variable("time").unwrap();
    assert_eq!(time.effective_initial(), None);
    assert_eq!(
        md.variable("g").unwrap().effective_initial(),
        Some(Initial::Exact)
    );
}

#[test]
fn writes_children_in_xsd_order_and_reads_back_identically() {
    let md = ModelDescription::from_xml(FOREIGN).unwrap();
    let xml = md.to_xml().unwrap();
    let order = [
        "<CoSimulation",
        "<UnitDefinitions",
        "<TypeDefinitions",
        "<ModelVariables",
        "<ModelStructure",
    ];
    let positions: Vec<usize> = order.iter().map(|tag| xml.find(tag).unwrap()).collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{xml}");
    let outputs_at = xml.find("<Outputs").unwrap();
    assert!(outputs_at < xml.find("<InitialUnknowns").unwrap());
    // The only attribute written empty is `dependencies` ("depends on nothing").
    for (at, _) in xml.match_indices("=\"\"") {
        assert!(
            xml[..at].ends_with("dependencies"),
            "empty attribute at {at}: {}",
            &xml[at.saturating_sub(30)..at + 3]
        );
    }
    assert_eq!(ModelDescription::from_xml(&xml).unwrap(), md);
}

#[test]
fn doubles_round_trip_bit_for_bit() {
    for x in [0.1, 1e-7, 1e300, -2.5e-12, 123456.789, 1.0 / 3.0, 0.0, -0.0] {
        let text = format::double(x);
        assert_eq!(
            text.parse::<f64>().unwrap().to_bits(),
            x.to_bits(),
            "{text}"
        );
    }
    assert_eq!(format::double(f64::INFINITY), "INF");
}

#[test]
fn refuses_out_of_range_indices_and_typeless_variables() {
    let bad_index = FOREIGN.replace(
        r#"<Unknown index="2" dependencies="" />"#,
        r#"<Unknown index="9"/>"#,
    );
    let err = ModelDescription::from_xml(&bad_index)
        .unwrap_err()
        .to_string();
    assert!(err.contains("Outputs") && err.contains("index 9"), "{err}");

    let typeless = FOREIGN.replace(r#"<Real start="-9.81" unit="m/s2" min="-INF"/>"#, "");
    let err = ModelDescription::from_xml(&typeless)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("\"g\"") && err.contains("no type element"),
        "{err}"
    );
}

#[test]
fn refuses_broken_xml_and_other_fmi_versions() {
    assert!(ModelDescription::from_xml("<fmiModelDescription").is_err());
    let v3 = FOREIGN.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
    assert!(ModelDescription::from_xml(&v3)
        .unwrap_err()
        .to_string()
        .contains("3.0"));
}
