//! Opens an SSP package for `hevsim run --ssp FILE [--parameter-set NAME]`: unpacks it,
//! reads `SystemStructure.ssd`, checks every component, connection and parameter against the
//! FMUs' model descriptions, and turns them into the master's [`Config`] parts (FMU paths,
//! connection list, settings). Every error names the package, the file in it and the element.
//!
//! What the master supports: one system with two FMU components, one from `hev_vehicle`
//! (the plant) and one from `hev_hcu` (the controller), in any names; FMU-to-FMU
//! connections; the system inputs `v_cycle`, `grade`, `v_limit` routed to the inputs of the
//! same names (the master feeds those from the drive cycle); system outputs; parameter
//! bindings by `source` (SSV files) on the system (names `element.variable`) or on a
//! component (names `variable`), applied in document order, then `--parameter-set NAME`
//! (`resources/NAME.ssv`). A String parameter naming a file of the package
//! (`resources/...`) is given to the FMU as that file's absolute path.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quick_xml::events::Event;
use quick_xml::Reader;

use super::{SSD_FILE, SYSTEM_INPUTS};
use crate::connections::Side;
use crate::cosim::{Config, Setting};
use crate::model_description::{ModelDescription, VarType};

/// One XML element: qualified name, attributes (in document order), line, and the names of
/// its ancestors.
#[derive(Clone, Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    line: usize,
    parents: Vec<String>,
}

impl Element {
    fn get(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The element as written, for error messages: `line N: <ssd:Connection a="b" …>`.
    fn show(&self) -> String {
        let attrs: String = self.attrs.iter().map(|(k, v)| format!(" {k}=\"{v}\"")).collect();
        format!("line {}: <{}{attrs}>", self.line, self.name)
    }

    fn parent(&self) -> Option<&str> {
        self.parents.last().map(String::as_str)
    }
}

/// Every element of an XML text in document order; `origin` names the text in errors.
fn elements(xml: &str, origin: &str) -> Result<Vec<Element>, String> {
    let line_at =
        |pos: u64| xml.as_bytes()[..(pos as usize).min(xml.len())].iter().filter(|&&b| b == b'\n').count() + 1;
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        let pos = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("{origin}: XML error at line {}: {e}", line_at(reader.buffer_position())))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = e.name().as_ref().to_owned();
        let mut attrs = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|err| format!("{origin}: line {}: bad attribute: {err}", line_at(pos)))?;
            let value = a
                .normalized_value(quick_xml::XmlVersion::default())
                .map_err(|err| format!("{origin}: line {}: bad attribute value: {err}", line_at(pos)))?
                .into_owned();
            attrs.push((a.key.as_ref().to_owned(), value));
        }
        out.push(Element { name: name.clone(), attrs, line: line_at(pos), parents: stack.clone() });
        if !empty {
            stack.push(name);
        }
    }
    Ok(out)
}

/// A component of the system.
struct Component {
    side: Side,
    md: ModelDescription,
}

/// An unpacked package, ready to run.
#[derive(Debug)]
pub struct Package {
    /// The folder it is unpacked to (removed on drop).
    pub dir: PathBuf,
    pub plant_fmu: PathBuf,
    pub hcu_fmu: PathBuf,
    /// The connections in the master's list format (`plant.x -> hcu.y`).
    pub connections: String,
    /// The parameter values, in the order they apply.
    pub settings: Vec<Setting>,
    /// The parameter set chosen (`--parameter-set`), or the last one the SSD binds.
    pub parameter_set: String,
}

impl Drop for Package {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Package {
    /// Unpacks and checks `path`; `parameter_set` names `resources/NAME.ssv`, applied after
    /// the SSD's own bindings.
    pub fn open(path: &Path, parameter_set: Option<&str>) -> Result<Package, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open SSP {}: {e}", path.display()))?;
        let mut zip =
            zip::ZipArchive::new(file).map_err(|e| format!("{}: not an SSP (zip) archive: {e}", path.display()))?;
        let unique = format!(
            "hevsim-ssp-{}-{}",
            std::process::id(),
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0)
        );
        let dir = std::env::temp_dir().join(unique);
        zip.extract(&dir).map_err(|e| format!("{}: cannot unpack to {}: {e}", path.display(), dir.display()))?;
        let mut package = Package {
            dir,
            plant_fmu: PathBuf::new(),
            hcu_fmu: PathBuf::new(),
            connections: String::new(),
            settings: Vec::new(),
            parameter_set: String::new(),
        };
        package.load(path, parameter_set)?;
        Ok(package)
    }

    /// Reads the SSD and the parameter sets of the unpacked package.
    fn load(&mut self, path: &Path, parameter_set: Option<&str>) -> Result<(), String> {
        let ssd_origin = format!("{}: {SSD_FILE}", path.display());
        let xml = std::fs::read_to_string(self.dir.join(SSD_FILE))
            .map_err(|e| format!("{}: no {SSD_FILE} at the package root: {e}", path.display()))?;
        let all = elements(&xml, &ssd_origin)?;
        let at = |e: &Element, msg: String| format!("{ssd_origin}: {}: {msg}", e.show());
        let root = all.first().ok_or_else(|| format!("{ssd_origin}: empty document"))?;
        if root.name != "ssd:SystemStructureDescription" {
            return Err(at(root, "not an SSP 1.0 SystemStructureDescription".to_owned()));
        }
        if root.get("version") != Some("1.0") {
            return Err(at(root, "version must be 1.0".to_owned()));
        }
        // Only one system (nested systems are not supported).
        if all.iter().filter(|e| e.name == "ssd:System").count() != 1 {
            return Err(format!("{ssd_origin}: exactly one <ssd:System> is supported"));
        }
        let mut components: BTreeMap<String, Component> = BTreeMap::new();
        for e in all.iter().filter(|e| e.name == "ssd:Component") {
            let name = e.get("name").ok_or_else(|| at(e, "no name".to_owned()))?;
            let source = e.get("source").ok_or_else(|| at(e, "no source".to_owned()))?;
            let fmu = self.dir.join(source);
            if !fmu.is_file() {
                return Err(at(e, format!("the FMU {source} is not in the package")));
            }
            let bytes = std::fs::read(&fmu).map_err(|err| at(e, format!("cannot read {source}: {err}")))?;
            let md = super::fmu_description(Path::new(source), &bytes).map_err(|err| at(e, err))?;
            let side = match md.model_identifier.as_str() {
                "hev_vehicle" => Side::Plant,
                "hev_hcu" => Side::Hcu,
                other => return Err(at(e, format!("hevsim runs hev_vehicle and hev_hcu, not '{other}'"))),
            };
            if components.values().any(|c| c.side == side) {
                return Err(at(e, format!("a second {} component", md.model_identifier)));
            }
            match side {
                Side::Plant => self.plant_fmu = fmu,
                Side::Hcu => self.hcu_fmu = fmu,
            }
            components.insert(name.to_owned(), Component { side, md });
        }
        if components.len() != 2 {
            return Err(format!("{ssd_origin}: the system needs one hev_vehicle and one hev_hcu component"));
        }
        let system_connectors: BTreeMap<&str, &str> = all
            .iter()
            .filter(|e| {
                e.name == "ssd:Connector" && e.parents.iter().rev().nth(1).map(String::as_str) == Some("ssd:System")
            })
            .filter_map(|e| Some((e.get("name")?, e.get("kind")?)))
            .collect();
        let mut lines = String::new();
        let mut routed = Vec::new();
        for e in all.iter().filter(|e| e.name == "ssd:Connection") {
            let attr = |k: &str| e.get(k).ok_or_else(|| at(e, format!("no {k}")));
            let end = |element: &str, connector: &str, causality: &str| -> Result<(Side, VarType), String> {
                let c = components.get(element).ok_or_else(|| at(e, format!("no component named '{element}'")))?;
                let v = c.md.variable(connector).ok_or_else(|| {
                    at(e, format!("component '{element}' ({}) has no variable '{connector}'", c.md.model_identifier))
                })?;
                if v.causality != causality {
                    return Err(at(
                        e,
                        format!("{element}.{connector} is a {} variable, not an {causality}", v.causality),
                    ));
                }
                Ok((c.side, v.var_type))
            };
            match (e.get("startElement"), e.get("endElement")) {
                (Some(from), Some(to)) => {
                    let (from_side, t1) = end(from, attr("startConnector")?, "output")?;
                    let (to_side, t2) = end(to, attr("endConnector")?, "input")?;
                    if t1 != t2 {
                        return Err(at(e, format!("type mismatch: {t1:?} -> {t2:?}")));
                    }
                    if from_side == to_side {
                        return Err(at(e, "a connection must go from one FMU to the other".to_owned()));
                    }
                    lines.push_str(&format!(
                        "{}.{} -> {}.{}\n",
                        from_side.name(),
                        attr("startConnector")?,
                        to_side.name(),
                        attr("endConnector")?
                    ));
                }
                (None, Some(to)) => {
                    let name = attr("startConnector")?;
                    if system_connectors.get(name) != Some(&"input") {
                        return Err(at(e, format!("the system has no input connector '{name}'")));
                    }
                    let input = attr("endConnector")?;
                    let (side, _) = end(to, input, "input")?;
                    let want = SYSTEM_INPUTS.iter().find(|s| s.0 == name);
                    if want.map(|w| (w.1, w.2)) != Some((side.name(), input)) {
                        return Err(at(
                            e,
                            "hevsim feeds the drive cycle into plant.v_cycle, plant.grade and hcu.v_limit only"
                                .to_owned(),
                        ));
                    }
                    routed.push(name.to_owned());
                }
                (Some(from), None) => {
                    end(from, attr("startConnector")?, "output")?;
                }
                (None, None) => return Err(at(e, "connects the system to itself".to_owned())),
            }
        }
        for (name, _, _) in SYSTEM_INPUTS {
            if !routed.iter().any(|r| r == name) {
                return Err(format!("{ssd_origin}: the system input '{name}' is not connected"));
            }
        }
        self.connections = lines;
        // Parameter bindings in document order, then the chosen set.
        let mut bindings = Vec::new();
        for (i, e) in all.iter().enumerate().filter(|(_, e)| e.name == "ssd:ParameterBinding") {
            let source = e
                .get("source")
                .ok_or_else(|| at(e, "only parameter bindings with a source (an SSV file) are supported".to_owned()))?;
            // The binding's owner: the system, or the component two levels up.
            let owner = match e.parents.iter().rev().nth(1).map(String::as_str) {
                Some("ssd:Component") => {
                    all[..i].iter().rfind(|c| c.name == "ssd:Component").and_then(|c| c.get("name")).map(str::to_owned)
                }
                _ => None,
            };
            bindings.push((source.to_owned(), owner));
        }
        if let Some(name) = parameter_set {
            let source = super::ssv_path(name);
            if !self.dir.join(&source).is_file() {
                return Err(format!(
                    "{}: no parameter set '{name}' ({source}); the package has: {}",
                    path.display(),
                    self.available_sets().join(", ")
                ));
            }
            bindings.push((source, None));
        }
        for (source, owner) in &bindings {
            self.apply_ssv(path, source, owner.as_deref(), &components)?;
        }
        self.parameter_set = match parameter_set {
            Some(n) => n.to_owned(),
            None => bindings
                .last()
                .map(|(s, _)| s.trim_start_matches("resources/").trim_end_matches(".ssv").to_owned())
                .unwrap_or_default(),
        };
        Ok(())
    }

    /// The names of the package's SSV files (`resources/*.ssv`).
    fn available_sets(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.dir.join("resources"))
            .map(|d| {
                d.filter_map(|f| f.ok())
                    .filter_map(|f| f.file_name().to_str()?.strip_suffix(".ssv").map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default();
        names.sort();
        names
    }

    /// Reads one SSV file and appends its parameters to the settings.
    fn apply_ssv(
        &mut self,
        path: &Path,
        source: &str,
        owner: Option<&str>,
        components: &BTreeMap<String, Component>,
    ) -> Result<(), String> {
        let origin = format!("{}: {source}", path.display());
        let xml = std::fs::read_to_string(self.dir.join(source))
            .map_err(|e| format!("{origin}: the parameter set is not in the package: {e}"))?;
        let all = elements(&xml, &origin)?;
        let at = |e: &Element, msg: String| format!("{origin}: {}: {msg}", e.show());
        match all.first() {
            Some(root) if root.name == "ssv:ParameterSet" => {}
            Some(root) => return Err(at(root, "not an SSP 1.0 ssv:ParameterSet".to_owned())),
            None => return Err(format!("{origin}: empty document")),
        }
        for (i, e) in all.iter().enumerate().filter(|(_, e)| e.parent() == Some("ssv:Parameter")) {
            let p = all[..i]
                .iter()
                .rfind(|p| p.name == "ssv:Parameter")
                .ok_or_else(|| at(e, "outside a parameter".to_owned()))?;
            let full = p.get("name").ok_or_else(|| at(p, "no name".to_owned()))?;
            let (element, variable) = match owner {
                Some(o) => (o, full),
                None => full
                    .split_once('.')
                    .ok_or_else(|| at(p, "a system-level parameter is named <component>.<variable>".to_owned()))?,
            };
            let c = components.get(element).ok_or_else(|| at(p, format!("no component named '{element}'")))?;
            let v = c.md.variable(variable).ok_or_else(|| {
                at(p, format!("component '{element}' ({}) has no variable '{variable}'", c.md.model_identifier))
            })?;
            if v.causality != "parameter" && v.causality != "input" {
                return Err(at(p, format!("{element}.{variable} is a {} variable and cannot be set", v.causality)));
            }
            let want = match v.var_type {
                VarType::Real => "ssv:Real",
                VarType::Integer => "ssv:Integer",
                VarType::Boolean => "ssv:Boolean",
                VarType::String => "ssv:String",
            };
            if e.name != want {
                return Err(at(e, format!("{element}.{variable} is a {:?}: expected <{want}>", v.var_type)));
            }
            let mut value = e.get("value").ok_or_else(|| at(e, "no value".to_owned()))?.to_owned();
            if v.var_type == VarType::String && value.starts_with("resources/") {
                let file = self.dir.join(&value);
                if !file.is_file() {
                    return Err(at(e, format!("the file {value} is not in the package")));
                }
                value = file.display().to_string();
            }
            self.settings.push(Setting { name: format!("{}.{variable}", c.side.name()), value });
        }
        Ok(())
    }

    /// The value the parameters give `name` (`hcu.pcs_cycle_file`): the last one applied.
    pub fn setting(&self, name: &str) -> Option<&str> {
        self.settings.iter().rev().find(|s| s.name == name).map(|s| s.value.as_str())
    }

    /// The controller strategy the parameters select (`hcu.strategy`; 0 when unset).
    pub fn strategy(&self) -> i32 {
        self.setting("hcu.strategy").and_then(|v| v.parse().ok()).unwrap_or(0)
    }

    /// `config` with this package's FMUs, connections and parameters (then `extra`, e.g.
    /// `--set` values, applied after them).
    pub fn configure(&self, config: Config, extra: Vec<Setting>) -> Config {
        let mut settings = self.settings.clone();
        settings.extend(extra);
        Config {
            plant_fmu: self.plant_fmu.clone(),
            hcu_fmu: self.hcu_fmu.clone(),
            connections: self.connections.clone(),
            settings,
            ..config
        }
    }
}
