//! The FMI 3.0 `modelDescription.xml`, generated from the same [`FmuInfo`] as the FMI 2.0
//! one ([`crate::description`]): the same variables with the same value references, units,
//! log categories and default experiment, written in the FMI 3.0 schema (FMI 3.0 §2.4):
//! typed variable elements (`Float64`, `Int32`, `Boolean`, `String`), the independent
//! variable `time`, and a `ModelStructure` of `Output` / `InitialUnknown` by value reference.
//!
//! The `instantiationToken` is the FMI 2.0 GUID (a hash of the 2.0 description, which
//! follows the variable table), so one table has one identity in both standards and an FMU
//! state serialised by the 2.0 instance is accepted by the 3.0 instance and vice versa.

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use crate::description::{
    bound, format_start, guid, initial_unknown_indices, output_indices, unit_names,
    write_log_categories_and_experiment, write_units, GENERATION_TOOL,
};
use crate::variables::{Kind, Start};
use crate::FmuInfo;

/// The FMI 3.0 element name of a variable kind.
pub const fn type_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "Float64",
        Kind::Integer => "Int32",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    }
}

/// The `instantiationToken` of the FMU described by `info` (its FMI 2.0 GUID).
pub fn instantiation_token(info: &FmuInfo) -> String {
    guid(info)
}

/// The complete FMI 3.0 `modelDescription.xml`.
pub fn model_description(info: &FmuInfo) -> Result<String, String> {
    write_xml(info, &instantiation_token(info)).map_err(|e| e.to_string())
}

fn write_xml(info: &FmuInfo, token: &str) -> Result<String, quick_xml::Error> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let table = info.variables;
    let time_vr = super::time_value_reference(info).to_string();
    w.create_element("fmiModelDescription")
        .with_attributes([
            ("fmiVersion", super::VERSION),
            ("modelName", info.model_name),
            ("instantiationToken", token),
            ("description", info.description),
            ("author", info.author),
            ("version", info.version),
            ("license", info.license),
            ("generationTool", GENERATION_TOOL),
            ("variableNamingConvention", "flat"),
        ])
        .write_inner_content(|w| {
            w.create_element("CoSimulation")
                .with_attributes([
                    ("modelIdentifier", info.model_identifier),
                    ("needsExecutionTool", "false"),
                    ("canBeInstantiatedOnlyOncePerProcess", "false"),
                    ("canGetAndSetFMUState", "true"),
                    ("canSerializeFMUState", "true"),
                    ("providesDirectionalDerivatives", "false"),
                    ("providesAdjointDerivatives", "false"),
                    ("providesPerElementDependencies", "false"),
                    ("canHandleVariableCommunicationStepSize", "true"),
                    ("maxOutputDerivativeOrder", "0"),
                    ("providesIntermediateUpdate", "false"),
                    ("mightReturnEarlyFromDoStep", "false"),
                    ("canReturnEarlyAfterIntermediateUpdate", "false"),
                    ("hasEventMode", "false"),
                    ("providesEvaluateDiscreteStates", "false"),
                ])
                .write_empty()?;
            write_units(w, &unit_names(table, &["s"]))?;
            // The categories' descriptions in FMI 3.0 words ("status fmi3Warning").
            write_log_categories_and_experiment(w, info.default_experiment, super::names::fmi3_message)?;
            w.create_element("ModelVariables").write_inner_content(|w| {
                w.create_element("Float64")
                    .with_attributes([
                        ("name", "time"),
                        ("valueReference", time_vr.as_str()),
                        ("description", "Simulation time"),
                        ("causality", "independent"),
                        ("variability", "continuous"),
                        ("unit", "s"),
                    ])
                    .write_empty()?;
                for (vr, v) in table.iter().enumerate() {
                    let vr = vr.to_string();
                    let mut e = w.create_element(type_name(v.kind)).with_attributes([
                        ("name", v.name),
                        ("valueReference", vr.as_str()),
                        ("description", v.description),
                        ("causality", v.causality.xml_name()),
                        ("variability", v.variability.xml_name()),
                    ]);
                    if let Some(initial) = v.initial {
                        e = e.with_attribute(("initial", initial.xml_name()));
                    }
                    if let Some(unit) = v.unit {
                        e = e.with_attribute(("unit", unit));
                    }
                    if let Some(min) = v.min {
                        e = e.with_attribute(("min", bound(v.kind, min).as_str()));
                    }
                    if let Some(max) = v.max {
                        e = e.with_attribute(("max", bound(v.kind, max).as_str()));
                    }
                    match v.start {
                        // FMI 3.0: a String's start value is a <Start value=".."/> child.
                        Start::String(text) if v.has_xml_start() => {
                            e.write_inner_content(|w| {
                                w.create_element("Start").with_attribute(("value", text)).write_empty()?;
                                Ok(())
                            })?;
                        }
                        start if v.has_xml_start() && v.kind != Kind::String => {
                            e.with_attribute(("start", format_start(start).as_str())).write_empty()?;
                        }
                        _ => {
                            e.write_empty()?;
                        }
                    }
                }
                Ok(())
            })?;
            w.create_element("ModelStructure").write_inner_content(|w| {
                // No output depends directly on an input: they change only in fmi3DoStep.
                for index in output_indices(table) {
                    let vr = (index - 1).to_string();
                    w.create_element("Output")
                        .with_attributes([("valueReference", vr.as_str()), ("dependencies", "")])
                        .write_empty()?;
                }
                for index in initial_unknown_indices(table) {
                    let vr = (index - 1).to_string();
                    w.create_element("InitialUnknown").with_attribute(("valueReference", vr.as_str())).write_empty()?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
    let mut xml = String::from_utf8_lossy(&w.into_inner()).into_owned();
    xml.push('\n');
    Ok(xml)
}

/// `documentation/index.html` of the FMI 3.0 archive: the FMI 2.0 page in 3.0's terms (the
/// standard, the instantiation token, the functions `fmi3…` and the types `Float64`, `Int32`).
pub fn documentation(info: &FmuInfo) -> String {
    let mut html = crate::description::documentation(info)
        .replacen("FMI 2.0 co-simulation FMU", "FMI 3.0 co-simulation FMU", 1)
        .replacen(", GUID <code>", ", instantiation token <code>", 1)
        .replace("<code>fmi2", "<code>fmi3");
    // The type column of the variable tables (the cell after the value reference).
    for kind in [Kind::Real, Kind::Integer] {
        html = html.replace(
            &format!("</td><td>{}</td><td>", kind.xml_name()),
            &format!("</td><td>{}</td><td>", type_name(kind)),
        );
    }
    html
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{Causality, Variable};

    const VARS: &[Variable] = &[
        Variable::real("p", Causality::Parameter, "a parameter").start(2.0).unit("kg"),
        Variable::string("file", Causality::Parameter, "a file").start_str("a.toml"),
        Variable::integer("mode", Causality::Input, "an input").range(0.0, 2.0),
        Variable::real("y", Causality::Output, "an output").unit("m"),
        Variable::boolean("b", Causality::Output, "a flag"),
    ];
    const INFO: FmuInfo = FmuInfo { default_experiment: (0.0, 2.0, 0.001), ..FmuInfo::test_model("desc3", "d", VARS) };

    #[test]
    fn variables_keep_their_value_references_and_time_comes_after_them() {
        let xml = model_description(&INFO).unwrap();
        assert!(xml.contains(r#"fmiVersion="3.0""#));
        assert!(xml.contains(&format!(r#"instantiationToken="{}""#, guid(&INFO))), "same identity as 2.0");
        assert!(xml.contains(r#"<Float64 name="time" valueReference="5" description="Simulation time" causality="independent" variability="continuous" unit="s"/>"#), "{xml}");
        assert!(xml.contains(r#"<Float64 name="p" valueReference="0" description="a parameter" causality="parameter" variability="fixed" initial="exact" unit="kg" start="2.0"/>"#), "{xml}");
        assert!(xml.contains(r#"<Start value="a.toml"/>"#), "{xml}");
        assert!(
            xml.contains(r#"<Int32 name="mode" valueReference="2""#) && xml.contains(r#"min="0" max="2" start="0"/>"#),
            "{xml}"
        );
        assert!(xml.contains(r#"<Float64 name="y" valueReference="3" description="an output" causality="output" variability="continuous" initial="calculated" unit="m"/>"#), "no start for a calculated output: {xml}");
        assert!(xml.contains(r#"<Output valueReference="3" dependencies=""/>"#));
        assert!(xml.contains(r#"<Output valueReference="4" dependencies=""/>"#));
        assert!(xml.contains(r#"<InitialUnknown valueReference="4"/>"#));
        assert!(xml.contains(r#"<Unit name="s">"#), "time's unit is defined: {xml}");
    }

    #[test]
    fn log_categories_are_described_in_fmi3_words() {
        let xml = model_description(&INFO).unwrap();
        assert!(
            xml.contains(
                r#"<Category name="logStatusWarning" description="Messages logged with status fmi3Warning"/>"#
            ),
            "{xml}"
        );
        assert!(
            xml.contains(r#"description="Messages logged with status fmi3Error or fmi3Fatal (always on)""#),
            "{xml}"
        );
        assert!(!xml.contains("fmi2"), "no FMI 2.0 word in the 3.0 description: {xml}");
    }

    #[test]
    fn documentation_names_the_standard() {
        let html = documentation(&INFO);
        assert!(html.contains("FMI 3.0 co-simulation FMU") && html.contains("instantiation token"));
        assert!(html.contains("<td>Float64</td>") && !html.contains("<td>Real</td>"), "{html}");
        let info = FmuInfo { documentation_html: "<p>Outputs change in <code>fmi2DoStep</code>.</p>", ..INFO };
        assert!(documentation(&info).contains("<code>fmi3DoStep</code>"));
    }
}
