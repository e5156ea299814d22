//! `modelDescription.xml` and `documentation/index.html`, generated from the variable table.
//!
//! The GUID is derived from the generated description itself (SHA-256 of the XML written
//! with an empty GUID), so it changes exactly when the interface changes, and two FMUs with
//! different tables have different GUIDs.

use std::fmt::Write as _;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use sha2::{Digest, Sha256};

use crate::logger::CATEGORIES;
use crate::variables::{Causality, Initial, Kind, Start, Variable};
use crate::FmuInfo;

/// Name of the tool written to `generationTool`.
pub const GENERATION_TOOL: &str = concat!("fmi_shell ", env!("CARGO_PKG_VERSION"));

pub(crate) fn format_start(start: Start) -> String {
    match start {
        Start::Real(x) => format_real(x),
        Start::Integer(x) => x.to_string(),
        Start::Boolean(x) => x.to_string(),
        Start::String(x) => x.to_owned(),
    }
}

/// Shortest decimal text that reads back as the same `f64` (valid xs:double).
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

/// 1-based indices of the ModelStructure `<Outputs>`.
pub fn output_indices(table: &[Variable]) -> Vec<usize> {
    (0..table.len()).filter(|&i| table[i].causality == Causality::Output).map(|i| i + 1).collect()
}

/// 1-based indices of the ModelStructure `<InitialUnknowns>` (FMI 2.0 §2.2.8, co-simulation:
/// outputs with `initial` calculated or approx, and calculated parameters).
pub fn initial_unknown_indices(table: &[Variable]) -> Vec<usize> {
    (0..table.len())
        .filter(|&i| {
            let v = &table[i];
            (v.causality == Causality::Output && matches!(v.initial, Some(Initial::Calculated) | Some(Initial::Approx)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|i| i + 1)
        .collect()
}

/// The units of `table` and `extra`, sorted, each once.
pub(crate) fn unit_names(table: &[Variable], extra: &[&'static str]) -> Vec<&'static str> {
    let mut units: Vec<&'static str> = table.iter().filter_map(|v| v.unit).chain(extra.iter().copied()).collect();
    units.sort_unstable();
    units.dedup();
    units
}

/// `<UnitDefinitions>` of `units` (the same element in FMI 2.0 and 3.0).
pub(crate) fn write_units(w: &mut Writer<Vec<u8>>, units: &[&str]) -> std::io::Result<()> {
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions").write_inner_content(|w| {
        for name in units {
            let Some(u) = crate::units::lookup(name) else { continue };
            w.create_element("Unit").with_attribute(("name", u.name)).write_inner_content(|w| {
                let mut base = w.create_element("BaseUnit");
                for (attr, exp) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a), ("K", u.k), ("rad", u.rad)] {
                    if exp != 0 {
                        base = base.with_attribute((attr, exp.to_string().as_str()));
                    }
                }
                if u.offset != 0.0 {
                    base = base.with_attribute(("offset", format_real(u.offset).as_str()));
                }
                base.write_empty()?;
                Ok(())
            })?;
        }
        Ok(())
    })?;
    Ok(())
}

/// `<LogCategories>` (the shell's categories) and `<DefaultExperiment>`, the same in FMI 2.0
/// and 3.0 but for the words of the category descriptions: `describe` turns the shell's
/// description (in FMI 2.0 words, "status fmi2Warning") into the one written.
pub(crate) fn write_log_categories_and_experiment(
    w: &mut Writer<Vec<u8>>,
    (start, stop, step): (f64, f64, f64),
    describe: fn(&str) -> String,
) -> std::io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for (name, description) in CATEGORIES {
            let description = describe(description);
            w.create_element("Category")
                .with_attributes([("name", *name), ("description", description.as_str())])
                .write_empty()?;
        }
        Ok(())
    })?;
    w.create_element("DefaultExperiment")
        .with_attributes([
            ("startTime", format_real(start).as_str()),
            ("stopTime", format_real(stop).as_str()),
            ("stepSize", format_real(step).as_str()),
        ])
        .write_empty()?;
    Ok(())
}

fn write_xml(info: &FmuInfo, guid: &str) -> Result<String, quick_xml::Error> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let table = info.variables;
    let units = unit_names(table, &[]);
    w.create_element("fmiModelDescription")
        .with_attributes([
            ("fmiVersion", "2.0"),
            ("modelName", info.model_name),
            ("guid", guid),
            ("description", info.description),
            ("author", info.author),
            ("version", info.version),
            ("license", info.license),
            ("generationTool", GENERATION_TOOL),
            ("variableNamingConvention", "flat"),
            ("numberOfEventIndicators", "0"),
        ])
        .write_inner_content(|w| {
            w.create_element("CoSimulation")
                .with_attributes([
                    ("modelIdentifier", info.model_identifier),
                    ("needsExecutionTool", "false"),
                    ("canHandleVariableCommunicationStepSize", "true"),
                    ("canInterpolateInputs", "false"),
                    ("maxOutputDerivativeOrder", "0"),
                    ("canRunAsynchronuously", "false"),
                    ("canBeInstantiatedOnlyOncePerProcess", "false"),
                    ("canNotUseMemoryManagementFunctions", "true"),
                    ("canGetAndSetFMUstate", "true"),
                    ("canSerializeFMUstate", "true"),
                    ("providesDirectionalDerivative", "false"),
                ])
                .write_empty()?;
            write_units(w, &units)?;
            write_log_categories_and_experiment(w, info.default_experiment, str::to_owned)?;
            w.create_element("ModelVariables").write_inner_content(|w| {
                for (vr, v) in table.iter().enumerate() {
                    let vr = vr.to_string();
                    let mut sv = w.create_element("ScalarVariable").with_attributes([
                        ("name", v.name),
                        ("valueReference", vr.as_str()),
                        ("description", v.description),
                        ("causality", v.causality.xml_name()),
                        ("variability", v.variability.xml_name()),
                    ]);
                    if let Some(initial) = v.initial {
                        sv = sv.with_attribute(("initial", initial.xml_name()));
                    }
                    sv.write_inner_content(|w| {
                        let mut ty = w.create_element(v.kind.xml_name());
                        if let Some(unit) = v.unit {
                            ty = ty.with_attribute(("unit", unit));
                        }
                        if let Some(min) = v.min {
                            ty = ty.with_attribute(("min", bound(v.kind, min).as_str()));
                        }
                        if let Some(max) = v.max {
                            ty = ty.with_attribute(("max", bound(v.kind, max).as_str()));
                        }
                        if v.has_xml_start() {
                            ty = ty.with_attribute(("start", format_start(v.start).as_str()));
                        }
                        ty.write_empty()?;
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
            w.create_element("ModelStructure").write_inner_content(|w| {
                let outputs = output_indices(table);
                if !outputs.is_empty() {
                    w.create_element("Outputs").write_inner_content(|w| {
                        for index in &outputs {
                            // No output depends directly on an input: they change only in fmi2DoStep.
                            w.create_element("Unknown")
                                .with_attributes([("index", index.to_string().as_str()), ("dependencies", "")])
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
                }
                let initial = initial_unknown_indices(table);
                if !initial.is_empty() {
                    w.create_element("InitialUnknowns").write_inner_content(|w| {
                        for index in &initial {
                            w.create_element("Unknown")
                                .with_attribute(("index", index.to_string().as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
    let mut xml = String::from_utf8_lossy(&w.into_inner()).into_owned();
    xml.push('\n');
    Ok(xml)
}

/// A min/max bound written in the variable's type (Integer bounds without a fraction).
pub(crate) fn bound(kind: Kind, x: f64) -> String {
    match kind {
        Kind::Integer => format!("{}", x as i64),
        _ => format_real(x),
    }
}

/// The GUID of the FMU described by `info`: a hash of its description.
pub fn guid(info: &FmuInfo) -> String {
    let Ok(xml) = write_xml(info, "") else {
        return String::new();
    };
    let digest = Sha256::digest(xml.as_bytes());
    let hex: String = digest.iter().take(16).fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    });
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// The complete `modelDescription.xml`.
pub fn model_description(info: &FmuInfo) -> Result<String, String> {
    write_xml(info, &guid(info)).map_err(|e| e.to_string())
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// `documentation/index.html`: what the FMU is and every variable with unit and meaning.
pub fn documentation(info: &FmuInfo) -> String {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{id}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:0.2em 0.5em;text-align:left;vertical-align:top}}\
         th{{background:#eee}}code{{font-size:95%}}</style>\n</head>\n<body>\n<h1>{id}</h1>\n<p>{desc}</p>\n\
         <p>FMI 2.0 co-simulation FMU, version {version}, GUID <code>{guid}</code>, generated by {tool}.</p>\n{extra}\n",
        id = html_escape(info.model_identifier),
        desc = html_escape(info.description),
        version = html_escape(info.version),
        guid = guid(info),
        tool = GENERATION_TOOL,
        extra = info.documentation_html,
    );
    for (title, causalities) in [
        ("Parameters", &[Causality::Parameter, Causality::CalculatedParameter][..]),
        ("Inputs", &[Causality::Input][..]),
        ("Outputs", &[Causality::Output][..]),
        ("Local variables", &[Causality::Local][..]),
    ] {
        let rows: Vec<(usize, &Variable)> =
            info.variables.iter().enumerate().filter(|(_, v)| causalities.contains(&v.causality)).collect();
        if rows.is_empty() {
            continue;
        }
        let _ = write!(
            html,
            "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>unit</th>\
             <th>variability</th><th>start / initial value</th><th>range</th><th>meaning</th></tr>\n"
        );
        for (vr, v) in rows {
            let start = if v.has_xml_start() {
                format_start(v.start)
            } else {
                format!("{} (until computed)", format_start(v.start))
            };
            let range = match (v.min, v.max) {
                (None, None) => String::new(),
                (min, max) => format!(
                    "[{}, {}]",
                    min.map_or("-∞".to_owned(), |x| bound(v.kind, x)),
                    max.map_or("∞".to_owned(), |x| bound(v.kind, x))
                ),
            };
            let _ = writeln!(
                html,
                "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                html_escape(v.name),
                v.kind.xml_name(),
                html_escape(v.unit.unwrap_or("")),
                v.variability.xml_name(),
                html_escape(&start),
                html_escape(&range),
                html_escape(v.description)
            );
        }
        html.push_str("</table>\n");
    }
    html.push_str("</body>\n</html>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Variable;

    const VARS: &[Variable] = &[
        Variable::real("p", Causality::Parameter, "a parameter").start(2.0).unit("kg"),
        Variable::real("u", Causality::Input, "an input").unit("m/s"),
        Variable::real("y", Causality::Output, "an output").unit("m"),
        Variable::boolean("b", Causality::Output, "a flag"),
    ];
    const INFO: FmuInfo = FmuInfo {
        default_experiment: (0.0, 2.0, 0.001),
        ..FmuInfo::test_model("desc", "description <test> & more", VARS)
    };

    #[test]
    fn model_structure_lists_outputs_and_initial_unknowns() {
        assert_eq!(output_indices(VARS), [3, 4]);
        assert_eq!(initial_unknown_indices(VARS), [3, 4]);
        let xml = model_description(&INFO).unwrap();
        assert!(xml.contains(r#"<Unknown index="3" dependencies=""/>"#), "{xml}");
        assert!(xml.contains(r#"<Real unit="kg" start="2.0"/>"#), "{xml}");
        assert!(xml.contains(r#"<Real unit="m"/>"#), "calculated output without start: {xml}");
        assert!(xml.contains(r#"<BaseUnit m="1" s="-1"/>"#), "{xml}");
        assert!(xml.contains("description &lt;test&gt; &amp; more"), "escaped: {xml}");
        assert!(xml.contains(r#"stepSize="0.001""#));
    }

    #[test]
    fn guid_is_stable_and_follows_the_table() {
        let g = guid(&INFO);
        assert_eq!(g, guid(&INFO));
        assert_eq!(g.len(), 38);
        assert!(model_description(&INFO).unwrap().contains(&format!("guid=\"{g}\"")));
        let other = FmuInfo { variables: &VARS[..3], ..INFO };
        assert_ne!(g, guid(&other));
    }

    #[test]
    fn documentation_lists_every_variable() {
        let html = documentation(&INFO);
        for v in VARS {
            assert!(html.contains(&format!("<code>{}</code>", v.name)), "{}", v.name);
        }
        assert!(html.contains("(until computed)"));
    }
}
