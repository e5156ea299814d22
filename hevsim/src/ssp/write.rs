//! Writes `hev_system.ssp` from the two FMUs and the connection list: the SSD is generated
//! from `data/connections.txt` (validated against both model descriptions first), so the
//! package never holds a second, hand-written copy of the wiring. Entries are written in a
//! fixed order with a fixed timestamp, so the same inputs give the same bytes.

use std::io::Write;
use std::path::Path;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use super::{ParameterSet, SsvValue, LAYOUTS, NS_OSP, NS_SSC, NS_SSD, NS_SSV, SSD_FILE, SYSTEM_INPUTS, SYSTEM_NAME};
use super::{PCS_CYCLE, SYSTEM_OUTPUTS, VEHICLE_SET};
use crate::connections::{self, Connection, Side};
use crate::model_description::{ModelDescription, VarType};

/// What a package is made of.
pub struct Sources<'a> {
    /// `hev_vehicle.fmu` and `hev_hcu.fmu`.
    pub plant_fmu: &'a Path,
    pub hcu_fmu: &'a Path,
    /// The connection list (text of `data/connections.txt`) and its name for errors.
    pub connections: &'a str,
    pub connections_origin: &'a str,
    /// The vehicle data file shipped with the FMUs (`data/hev_default.toml`).
    pub vehicle_data: &'a Path,
    /// The WLTC class 3b cycle file the PCS layout plans over (`cycles/wltc_3b.csv`).
    pub pcs_cycle: &'a Path,
    /// The default experiment's stop time [s] (WLTC's duration) and step [s].
    pub stop_time: f64,
    pub step: f64,
}

/// One component of the system: its name in the SSD, its FMU in the package, its description.
struct Component<'a> {
    name: &'static str,
    source: String,
    md: &'a ModelDescription,
}

type XmlResult = std::io::Result<()>;

fn read_file(p: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
}

/// The SSC type element name of an FMI type.
fn type_element(t: VarType) -> &'static str {
    match t {
        VarType::Real => "ssc:Real",
        VarType::Integer => "ssc:Integer",
        VarType::Boolean => "ssc:Boolean",
        VarType::String => "ssc:String",
    }
}

/// The vehicle-data parameter set: the plant's parameters at the values the shipped data file
/// and the FMU's start values give them (so binding it changes nothing, and shows them).
fn vehicle_set(plant: &ModelDescription, data_file: &Path) -> Result<ParameterSet, String> {
    let data = hev_data::VehicleData::from_file(data_file).map_err(|e| e.0)?;
    let b = &data.battery;
    let from_data = [
        ("mass", data.vehicle.mass.value),
        ("bat_capacity", b.capacity.value),
        ("bat_power_charge_max", b.power_charge_max.value),
        ("bat_power_discharge_max", b.power_discharge_max.value),
        ("bat_current_charge_max", b.current_charge_max.value),
        ("bat_current_discharge_max", b.current_discharge_max.value),
    ];
    let mut parameters = Vec::new();
    for name in ["soc_init", "v_init", "temp_ambient"] {
        let v = plant.variable(name).ok_or_else(|| format!("hev_vehicle has no parameter '{name}'"))?;
        let start = v.start.as_deref().and_then(|s| s.parse().ok()).ok_or_else(|| format!("{name}: no start value"))?;
        parameters.push((format!("plant.{name}"), SsvValue::Real(start), v.unit.clone()));
    }
    for (name, value) in from_data {
        let v = plant.variable(name).ok_or_else(|| format!("hev_vehicle has no parameter '{name}'"))?;
        parameters.push((format!("plant.{name}"), SsvValue::Real(value), v.unit.clone()));
    }
    Ok(ParameterSet { name: VEHICLE_SET.to_owned(), parameters })
}

/// An XML document (UTF-8, indented by two spaces): the declaration, then what `body`
/// writes; `what` names the document in an error.
fn xml_document(what: &str, body: impl FnOnce(&mut Writer<Vec<u8>>) -> XmlResult) -> Result<String, String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|()| body(&mut w))
        .map_err(|e| format!("{what}: {e}"))?;
    String::from_utf8(w.into_inner()).map_err(|e| e.to_string())
}

/// The text of an SSV file (SSP 1.0 SystemStructureParameterValues).
pub fn ssv_xml(set: &ParameterSet, description: &str) -> Result<String, String> {
    xml_document(&format!("SSV {}", set.name), |w| {
        w.create_element("ssv:ParameterSet")
            .with_attributes([
                ("xmlns:ssc", NS_SSC),
                ("xmlns:ssv", NS_SSV),
                ("version", "1.0"),
                ("name", set.name.as_str()),
                ("description", description),
            ])
            .write_inner_content(|w| {
                w.create_element("ssv:Parameters").write_inner_content(|w| {
                    for (name, value, unit) in &set.parameters {
                        w.create_element("ssv:Parameter").with_attribute(("name", name.as_str())).write_inner_content(
                            |w| {
                                let text = value.text();
                                let mut e = w
                                    .create_element(format!("ssv:{}", value.type_name()))
                                    .with_attribute(("value", text.as_str()));
                                if let (Some(u), SsvValue::Real(_)) = (unit, value) {
                                    e = e.with_attribute(("unit", u.as_str()));
                                }
                                e.write_empty()?;
                                Ok(())
                            },
                        )?;
                    }
                    Ok(())
                })?;
                Ok(())
            })?;
        Ok(())
    })
}

/// The connectors of one component: its parameters, the inputs the system feeds (from the
/// other FMU or a system input) and every output.
fn component_connectors(c: &Component, links: &[Connection]) -> Vec<(String, &'static str, VarType, Option<String>)> {
    let side = if c.name == "plant" { Side::Plant } else { Side::Hcu };
    let fed = |name: &str| {
        links.iter().any(|l| l.to == side && l.input == name)
            || SYSTEM_INPUTS.iter().any(|&(_, comp, input)| comp == c.name && input == name)
    };
    let mut out = Vec::new();
    for v in &c.md.variables {
        let kind = match v.causality.as_str() {
            "parameter" => "parameter",
            "input" if fed(&v.name) => "input",
            "output" => "output",
            _ => continue,
        };
        out.push((v.name.clone(), kind, v.var_type, v.unit.clone()));
    }
    out
}

/// Writes one `<ssd:Connector>`.
fn connector(w: &mut Writer<Vec<u8>>, name: &str, kind: &str, t: VarType, unit: Option<&str>) -> XmlResult {
    w.create_element("ssd:Connector").with_attributes([("name", name), ("kind", kind)]).write_inner_content(|w| {
        let mut e = w.create_element(type_element(t));
        if let (Some(u), VarType::Real) = (unit, t) {
            e = e.with_attribute(("unit", u));
        }
        e.write_empty()?;
        Ok(())
    })?;
    Ok(())
}

/// The text of `SystemStructure.ssd`.
fn ssd_xml(components: &[Component; 2], links: &[Connection], sources: &Sources) -> Result<String, String> {
    let find = |comp: &str, var: &str| {
        components
            .iter()
            .find(|c| c.name == comp)
            .and_then(|c| c.md.variable(var))
            .cloned()
            .ok_or_else(|| format!("the system connector of {comp}.{var}: {comp} has no such variable"))
    };
    let mut system_connectors = Vec::new();
    for &(name, comp, var) in SYSTEM_INPUTS {
        let v = find(comp, var)?;
        system_connectors.push((name, "input", v.var_type, v.unit));
    }
    for &(name, comp, var) in SYSTEM_OUTPUTS {
        let v = find(comp, var)?;
        system_connectors.push((name, "output", v.var_type, v.unit));
    }
    let mut units: Vec<String> = system_connectors.iter().filter_map(|c| c.3.clone()).collect();
    for c in components {
        units.extend(component_connectors(c, links).into_iter().filter_map(|c| c.3));
    }
    units.sort_unstable();
    units.dedup();
    let stop = format!("{:?}", sources.stop_time);
    let step = format!("{:?}", sources.step);
    xml_document(SSD_FILE, |w| {
        w.create_element("ssd:SystemStructureDescription")
            .with_attributes([
                ("xmlns:ssc", NS_SSC),
                ("xmlns:ssd", NS_SSD),
                ("xmlns:ssv", NS_SSV),
                ("version", "1.0"),
                ("name", SYSTEM_NAME),
                (
                    "description",
                    "HEV plant (hev_vehicle) and hybrid control unit (hev_hcu), coupled per data/connections.txt",
                ),
                ("generationTool", concat!("hev-ssp ", env!("CARGO_PKG_VERSION"))),
            ])
            .write_inner_content(|w| {
                w.create_element("ssd:System")
                    .with_attributes([
                        ("name", SYSTEM_NAME),
                        ("description", "Inputs v_cycle, grade, v_limit from the drive cycle"),
                    ])
                    .write_inner_content(|w| {
                        w.create_element("ssd:Connectors").write_inner_content(|w| {
                            for (name, kind, t, unit) in &system_connectors {
                                connector(w, name, kind, *t, unit.as_deref())?;
                            }
                            Ok(())
                        })?;
                        w.create_element("ssd:ParameterBindings").write_inner_content(|w| {
                            for set in [VEHICLE_SET, super::DEFAULT_LAYOUT] {
                                w.create_element("ssd:ParameterBinding")
                                    .with_attributes([
                                        ("type", "application/x-ssp-parameter-set"),
                                        ("source", super::ssv_path(set).as_str()),
                                    ])
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                        w.create_element("ssd:Elements").write_inner_content(|w| {
                            for c in components {
                                w.create_element("ssd:Component")
                                    .with_attributes([
                                        ("name", c.name),
                                        ("type", "application/x-fmu-sharedlibrary"),
                                        ("source", c.source.as_str()),
                                        ("description", c.md.model_name.as_str()),
                                    ])
                                    .write_inner_content(|w| {
                                        w.create_element("ssd:Connectors").write_inner_content(|w| {
                                            for (name, kind, t, unit) in component_connectors(c, links) {
                                                connector(w, &name, kind, t, unit.as_deref())?;
                                            }
                                            Ok(())
                                        })?;
                                        Ok(())
                                    })?;
                            }
                            Ok(())
                        })?;
                        w.create_element("ssd:Connections").write_inner_content(|w| {
                            for l in links {
                                w.create_element("ssd:Connection")
                                    .with_attributes([
                                        ("startElement", l.from.name()),
                                        ("startConnector", l.output.as_str()),
                                        ("endElement", l.to.name()),
                                        ("endConnector", l.input.as_str()),
                                    ])
                                    .write_empty()?;
                            }
                            for &(name, comp, var) in SYSTEM_INPUTS {
                                w.create_element("ssd:Connection")
                                    .with_attributes([
                                        ("startConnector", name),
                                        ("endElement", comp),
                                        ("endConnector", var),
                                    ])
                                    .write_empty()?;
                            }
                            for &(name, comp, var) in SYSTEM_OUTPUTS {
                                w.create_element("ssd:Connection")
                                    .with_attributes([
                                        ("startElement", comp),
                                        ("startConnector", var),
                                        ("endConnector", name),
                                    ])
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                        Ok(())
                    })?;
                w.create_element("ssd:Units").write_inner_content(|w| {
                    for name in &units {
                        let Some(u) = fmi_shell::units::lookup(name) else { continue };
                        w.create_element("ssc:Unit").with_attribute(("name", u.name)).write_inner_content(|w| {
                            let mut base = w.create_element("ssc:BaseUnit");
                            for (attr, exp) in
                                [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a), ("K", u.k), ("rad", u.rad)]
                            {
                                if exp != 0 {
                                    base = base.with_attribute((attr, exp.to_string().as_str()));
                                }
                            }
                            if u.offset != 0.0 {
                                base = base.with_attribute(("offset", format!("{:?}", u.offset).as_str()));
                            }
                            base.write_empty()?;
                            Ok(())
                        })?;
                    }
                    Ok(())
                })?;
                w.create_element("ssd:DefaultExperiment")
                    .with_attributes([("startTime", "0.0"), ("stopTime", stop.as_str())])
                    .write_inner_content(|w| {
                        // The communication step: SSP 1.0 has no attribute for it; libcosim
                        // reads this annotation (type com.opensimulationplatform), and takes
                        // every child of osp:Algorithm, attributes too, for an algorithm: the
                        // namespace is declared on the annotation.
                        w.create_element("ssd:Annotations").write_inner_content(|w| {
                            w.create_element("ssc:Annotation")
                                .with_attributes([("type", "com.opensimulationplatform"), ("xmlns:osp", NS_OSP)])
                                .write_inner_content(|w| {
                                    w.create_element("osp:Algorithm").write_inner_content(|w| {
                                        w.create_element("osp:FixedStepAlgorithm")
                                            .with_attribute(("baseStepSize", step.as_str()))
                                            .write_empty()?;
                                        Ok(())
                                    })?;
                                    Ok(())
                                })?;
                            Ok(())
                        })?;
                        Ok(())
                    })?;
                Ok(())
            })?;
        Ok(())
    })
}

/// The package's entries (name, bytes) in archive order.
pub fn entries(sources: &Sources) -> Result<Vec<(String, Vec<u8>)>, String> {
    let plant_bytes = read_file(sources.plant_fmu)?;
    let hcu_bytes = read_file(sources.hcu_fmu)?;
    let plant_md = super::fmu_description(sources.plant_fmu, &plant_bytes)?;
    let hcu_md = super::fmu_description(sources.hcu_fmu, &hcu_bytes)?;
    let links = connections::parse(sources.connections, sources.connections_origin, &plant_md, &hcu_md)?;
    let source = |md: &ModelDescription| format!("resources/{}.fmu", md.model_identifier);
    let components = [
        Component { name: "plant", source: source(&plant_md), md: &plant_md },
        Component { name: "hcu", source: source(&hcu_md), md: &hcu_md },
    ];
    let mut out = vec![(SSD_FILE.to_owned(), ssd_xml(&components, &links, sources)?.into_bytes())];
    out.push((components[0].source.clone(), plant_bytes));
    out.push((components[1].source.clone(), hcu_bytes));
    let vehicle = vehicle_set(&plant_md, sources.vehicle_data)?;
    out.push((
        super::ssv_path(VEHICLE_SET),
        ssv_xml(&vehicle, "Shipped vehicle data (data/hev_default.toml) and the plant's initial conditions")?
            .into_bytes(),
    ));
    for layout in LAYOUTS {
        out.push((
            super::ssv_path(layout.key),
            ssv_xml(&super::parameter_set(layout), layout.description)?.into_bytes(),
        ));
    }
    out.push((format!("resources/{}", hev_data::DEFAULT_FILE_NAME), read_file(sources.vehicle_data)?));
    out.push((PCS_CYCLE.to_owned(), read_file(sources.pcs_cycle)?));
    Ok(out)
}

/// Writes the package to `out`.
pub fn write_package(sources: &Sources, out: &Path) -> Result<(), String> {
    let entries = entries(sources)?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    for (name, bytes) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(0o644);
        zip.start_file(name.as_str(), options).map_err(|e| format!("{}: {e}", out.display()))?;
        zip.write_all(&bytes).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}
