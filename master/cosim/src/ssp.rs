//! SSP 1.0 System Structure Descriptions: the subset a co-simulation of FMUs needs —
//! components with their FMU sources, parameter values (inline or in .ssv files), connections
//! and the default experiment — read from any tool (matched on local names, so namespace
//! prefixes do not matter) and written in the standard's form. `.ssp` archives are unpacked to a
//! private folder and written with the FMUs inside.

use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A parameter value as SSP writes it; enumerations by item name.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// A Real.
    Real(f64),
    /// An Integer.
    Integer(i32),
    /// A Boolean.
    Boolean(bool),
    /// A String.
    String(String),
    /// An Enumeration, by its item's name (set as that item's value).
    Enumeration(String),
}

impl ParameterValue {
    /// The value as a person wrote it, with its kind: `the text "abc"`, `the number 3.5`.
    pub fn describe(&self) -> String {
        match self {
            ParameterValue::Real(x) => format!("the number {x}"),
            ParameterValue::Integer(x) => format!("the integer {x}"),
            ParameterValue::Boolean(x) => format!("the boolean {x}"),
            ParameterValue::String(x) => format!("the text \"{x}\""),
            ParameterValue::Enumeration(x) => format!("the enumeration item \"{x}\""),
        }
    }

    /// A value typed from its text: true/false, an integer, a number, else a string (which
    /// also names an enumeration item when the variable is an enumeration).
    pub fn from_text(text: &str) -> ParameterValue {
        match text {
            "true" => ParameterValue::Boolean(true),
            "false" => ParameterValue::Boolean(false),
            t => t
                .parse::<i32>()
                .map(ParameterValue::Integer)
                .or_else(|_| t.parse::<f64>().map(ParameterValue::Real))
                .unwrap_or_else(|_| ParameterValue::String(t.to_owned())),
        }
    }
}

/// The name of every component's parameter set in a written SSD: one name across the system,
/// because masters such as Ecos apply one named set at initialization (and libcosim all).
pub const PARAMETER_SET: &str = "parameters";

/// The annotation type (and namespace) of the communication step in a DefaultExperiment.
pub const STEP_ANNOTATION: &str = "org.hevesim.communication-step";
const STEP_NAMESPACE: &str = "urn:org.hevesim:ssp";

/// One component: an FMU and the parameter values bound to it.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentDef {
    /// The component's name, unique in its system.
    pub name: String,
    /// The FMU's location, relative to the SSD's folder.
    pub source: String,
    /// The parameter values bound to it, by variable name, in order (a later one wins).
    pub parameters: Vec<(String, ParameterValue)>,
}

/// A connection from an output of one component to an input of another.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionDef {
    /// The component the connection starts at.
    pub start_element: String,
    /// Its output.
    pub start_connector: String,
    /// The component the connection ends at.
    pub end_element: String,
    /// Its input.
    pub end_connector: String,
}

impl std::fmt::Display for ConnectionDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}.{} -> {}.{}",
            self.start_element, self.start_connector, self.end_element, self.end_connector
        )
    }
}

/// A system structure description.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ssd {
    /// The system structure's name.
    pub name: String,
    /// The name of its one system.
    pub system: String,
    /// Its components.
    pub components: Vec<ComponentDef>,
    /// Its connections.
    pub connections: Vec<ConnectionDef>,
    /// (start, stop) time \[s\].
    pub default_experiment: Option<(f64, f64)>,
    /// The communication step \[s\] the system is meant to run at, kept in a hevesim annotation
    /// of the DefaultExperiment (SSP 1.0 has no attribute for it; other tools ignore it).
    pub default_step: Option<f64>,
}

/// Why an SSD or SSP could not be used; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error("{file}: {source}")]
    /// The file could not be read or written.
    Io {
        /// The file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    #[error("{file}: not valid XML: {source}")]
    /// The file is not valid XML.
    Xml {
        /// The file.
        file: PathBuf,
        /// What the XML reader found.
        source: quick_xml::Error,
    },
    #[error("{file}: {what}")]
    /// The file breaks a rule of SSP 1.0 or of this master; `what` says which.
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        what: String,
    },
    #[error("{file}: not an SSP archive: {source}")]
    /// The `.ssp` is not a zip archive.
    Zip {
        /// The file.
        file: PathBuf,
        /// What the zip reader found.
        source: zip::result::ZipError,
    },
}

fn local(name: &[u8]) -> &[u8] {
    name.rsplit(|&c| c == b':').next().unwrap_or(name)
}

fn attr(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| local(a.key.as_ref()) == key.as_bytes())
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// Parameters of an SSV document or of an inline ParameterValues element, from XML events.
fn read_parameters(xml: &str, file: &Path) -> Result<Vec<(String, ParameterValue)>, SspError> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    let mut name: Option<String> = None;
    loop {
        match reader.read_event().map_err(|source| SspError::Xml {
            file: file.to_owned(),
            source,
        })? {
            Event::Start(e) | Event::Empty(e) => {
                let tag = local(e.name().as_ref()).to_vec();
                if tag == b"Parameter" {
                    name = attr(&e, "name");
                } else if let (Some(n), Some(v)) = (&name, attr(&e, "value")) {
                    let bad = |what: &str| SspError::Invalid {
                        file: file.to_owned(),
                        what: format!("parameter \"{n}\": \"{v}\" is not {what}"),
                    };
                    let value = match tag.as_slice() {
                        b"Real" => ParameterValue::Real(v.parse().map_err(|_| bad("a number"))?),
                        b"Integer" => {
                            ParameterValue::Integer(v.parse().map_err(|_| bad("an integer"))?)
                        }
                        b"Boolean" => ParameterValue::Boolean(match v.as_str() {
                            "true" | "1" => true,
                            "false" | "0" => false,
                            _ => return Err(bad("a boolean")),
                        }),
                        b"String" => ParameterValue::String(v.clone()),
                        b"Enumeration" => ParameterValue::Enumeration(v.clone()),
                        _ => continue,
                    };
                    out.push((n.clone(), value));
                }
            }
            Event::Eof => return Ok(out),
            _ => {}
        }
    }
}

impl Ssd {
    /// Binds `component.parameter=value` overrides, replacing earlier values of the same name.
    pub fn set_parameters(&mut self, assignments: &[String]) -> Result<(), String> {
        for a in assignments {
            let (target, value) = a
                .split_once('=')
                .ok_or_else(|| format!("\"{a}\" is not component.parameter=value"))?;
            let (comp, name) = target
                .split_once('.')
                .ok_or_else(|| format!("\"{target}\" is not component.parameter"))?;
            let Some(c) = self.components.iter_mut().find(|c| c.name == comp) else {
                let names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
                return Err(format!(
                    "no component \"{comp}\" (in \"{a}\"){} (the system has {})",
                    crate::names::did_you_mean(comp, names.iter().copied()),
                    names.join(", ")
                ));
            };
            c.parameters.retain(|(n, _)| n != name);
            c.parameters
                .push((name.to_owned(), ParameterValue::from_text(value)));
        }
        Ok(())
    }

    /// Reads an `.ssd` file; external `.ssv` parameter files are read relative to it.
    pub fn read(path: &Path) -> Result<Ssd, SspError> {
        let text = std::fs::read_to_string(path).map_err(|source| SspError::Io {
            file: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses SSD text; `path` names the file in errors and anchors relative .ssv sources.
    pub fn parse(text: &str, path: &Path) -> Result<Ssd, SspError> {
        let invalid = |what: String| SspError::Invalid {
            file: path.to_owned(),
            what,
        };
        let xml_err = |source| SspError::Xml {
            file: path.to_owned(),
            source,
        };
        let mut reader = quick_xml::Reader::from_str(text);
        let mut ssd = Ssd::default();
        let mut saw_root = false;
        let mut component: Option<ComponentDef> = None;
        let mut inline_start: Option<usize> = None;
        loop {
            let pos = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(xml_err)?;
            let (e, is_start) = match &event {
                Event::Start(e) => (e.clone(), true),
                Event::Empty(e) => (e.clone(), false),
                Event::End(e) => {
                    match local(e.name().as_ref()) {
                        b"Component" => ssd.components.extend(component.take()),
                        b"ParameterValues" => {
                            if let (Some(start), Some(c)) =
                                (inline_start.take(), component.as_mut())
                            {
                                let end = reader.buffer_position() as usize;
                                c.parameters
                                    .extend(read_parameters(&text[start..end], path)?);
                            }
                        }
                        _ => {}
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            match local(e.name().as_ref()) {
                b"SystemStructureDescription" => {
                    saw_root = true;
                    ssd.name = attr(&e, "name").unwrap_or_default();
                }
                b"System" => ssd.system = attr(&e, "name").unwrap_or_default(),
                b"DefaultExperiment" => {
                    let num = |k| attr(&e, k).and_then(|v| v.parse::<f64>().ok());
                    if let (Some(a), Some(b)) = (num("startTime").or(Some(0.0)), num("stopTime")) {
                        ssd.default_experiment = Some((a, b));
                    }
                }
                b"CommunicationStep" => {
                    ssd.default_step = attr(&e, "value")
                        .and_then(|v| v.parse::<f64>().ok())
                        .filter(|h| h.is_finite() && *h > 0.0);
                }
                b"Component" => {
                    let name = attr(&e, "name")
                        .ok_or_else(|| invalid("a Component has no name".into()))?;
                    let source = attr(&e, "source")
                        .ok_or_else(|| invalid(format!("component \"{name}\" has no source")))?;
                    let c = ComponentDef {
                        name,
                        source,
                        parameters: Vec::new(),
                    };
                    if is_start {
                        component = Some(c);
                    } else {
                        ssd.components.push(c);
                    }
                }
                b"ParameterBinding" => {
                    if let (Some(src), Some(c)) = (attr(&e, "source"), component.as_mut()) {
                        let file = path.parent().unwrap_or(Path::new(".")).join(&src);
                        let xml =
                            std::fs::read_to_string(&file).map_err(|source| SspError::Io {
                                file: file.clone(),
                                source,
                            })?;
                        c.parameters.extend(read_parameters(&xml, &file)?);
                    }
                }
                b"ParameterValues" if is_start => inline_start = Some(pos),
                b"Connection" => {
                    let get = |k: &str| attr(&e, k).unwrap_or_default();
                    let c = ConnectionDef {
                        start_element: get("startElement"),
                        start_connector: get("startConnector"),
                        end_element: get("endElement"),
                        end_connector: get("endConnector"),
                    };
                    if c.start_element.is_empty() || c.end_element.is_empty() {
                        return Err(invalid(format!("connection {c}: connections to the system's own connectors are not supported")));
                    }
                    ssd.connections.push(c);
                }
                _ => {}
            }
        }
        if !saw_root {
            return Err(invalid("no SystemStructureDescription element".into()));
        }
        Ok(ssd)
    }

    /// The SSD as SSP 1.0 XML.
    pub fn to_xml(&self) -> String {
        self.xml(&HashMap::new())
    }

    /// The SSD as XML, declaring for each component the `connectors` given (name, kind
    /// `input`/`output`, SSC type element) — what masters such as libcosim require of every
    /// connected variable.
    fn xml(
        &self,
        connectors: &HashMap<String, Vec<(String, &'static str, &'static str)>>,
    ) -> String {
        use quick_xml::escape::escape;
        let mut x = String::new();
        x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        x.push_str(&format!(
            "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
             xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
             xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">\n",
            escape(&self.name)
        ));
        x.push_str(&format!(
            "  <ssd:System name=\"{}\">\n    <ssd:Elements>\n",
            escape(&self.system)
        ));
        for c in &self.components {
            x.push_str(&format!(
                "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\">\n",
                escape(&c.name),
                escape(&c.source)
            ));
            if let Some(list) = connectors.get(&c.name).filter(|l| !l.is_empty()) {
                x.push_str("        <ssd:Connectors>\n");
                for (name, kind, ty) in list {
                    x.push_str(&format!(
                        "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>\n",
                        escape(name)
                    ));
                }
                x.push_str("        </ssd:Connectors>\n");
            }
            if !c.parameters.is_empty() {
                x.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
                x.push_str(&format!("              <ssv:ParameterSet version=\"1.0\" name=\"{PARAMETER_SET}\">\n                <ssv:Parameters>\n"));
                for (n, v) in &c.parameters {
                    let (tag, value) = match v {
                        ParameterValue::Real(r) => ("Real", model_description::double(*r)),
                        ParameterValue::Integer(i) => ("Integer", i.to_string()),
                        ParameterValue::Boolean(b) => ("Boolean", b.to_string()),
                        ParameterValue::String(s) => ("String", s.clone()),
                        ParameterValue::Enumeration(s) => ("Enumeration", s.clone()),
                    };
                    x.push_str(&format!(
                        "                  <ssv:Parameter name=\"{}\"><ssv:{tag} value=\"{}\"/></ssv:Parameter>\n",
                        escape(n),
                        escape(&value)
                    ));
                }
                x.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
            }
            x.push_str("      </ssd:Component>\n");
        }
        x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
        for c in &self.connections {
            x.push_str(&format!(
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
                escape(&c.start_element),
                escape(&c.start_connector),
                escape(&c.end_element),
                escape(&c.end_connector)
            ));
        }
        x.push_str("    </ssd:Connections>\n  </ssd:System>\n");
        if let Some((start, stop)) = self.default_experiment {
            x.push_str(&format!(
                "  <ssd:DefaultExperiment startTime=\"{start}\" stopTime=\"{stop}\""
            ));
            match self.default_step {
                Some(h) => x.push_str(&format!(
                    ">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{STEP_ANNOTATION}\">\n        <hevesim:CommunicationStep xmlns:hevesim=\"{STEP_NAMESPACE}\" value=\"{h}\"/>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n"
                )),
                None => x.push_str("/>\n"),
            }
        }
        x.push_str("</ssd:SystemStructureDescription>\n");
        x
    }

    /// Writes a self-contained `.ssp`: `SystemStructure.ssd` plus each component's FMU under
    /// `resources/`, the sources rewritten to point there. `fmu_path` locates each source.
    pub fn write_ssp(
        &self,
        path: &Path,
        fmu_path: impl Fn(&ComponentDef) -> PathBuf,
    ) -> Result<(), SspError> {
        let io = |source| SspError::Io {
            file: path.to_owned(),
            source,
        };
        let mut packed = self.clone();
        let connectors = packed.portable(path, &fmu_path)?;
        let file = std::fs::File::create(path).map_err(io)?;
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        let mut written = std::collections::HashSet::new();
        for c in &mut packed.components {
            let src = fmu_path(c);
            let name = src
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| format!("{}.fmu", c.name));
            c.source = format!("resources/{name}");
            if written.insert(name.clone()) {
                let bytes = std::fs::read(&src).map_err(|source| SspError::Io {
                    file: src.clone(),
                    source,
                })?;
                zip.start_file(c.source.as_str(), options)
                    .map_err(|source| SspError::Zip {
                        file: path.to_owned(),
                        source,
                    })?;
                zip.write_all(&bytes).map_err(io)?;
            }
        }
        zip.start_file("SystemStructure.ssd", options)
            .map_err(|source| SspError::Zip {
                file: path.to_owned(),
                source,
            })?;
        zip.write_all(packed.xml(&connectors).as_bytes())
            .map_err(io)?;
        zip.finish().map_err(|source| SspError::Zip {
            file: path.to_owned(),
            source,
        })?;
        Ok(())
    }
}

type Connectors = HashMap<String, Vec<(String, &'static str, &'static str)>>;

impl Ssd {
    /// Prepares the SSD for masters we did not write: enumeration parameters become their
    /// integer values (libcosim reads no ssv:Enumeration), and returns the connectors each
    /// component must declare, typed from its FMU's model description.
    fn portable(
        &mut self,
        ssp: &Path,
        fmu_path: &impl Fn(&ComponentDef) -> PathBuf,
    ) -> Result<Connectors, SspError> {
        let mut connectors: Connectors = HashMap::new();
        let invalid = |what: String| SspError::Invalid {
            file: ssp.to_owned(),
            what,
        };
        for c in &mut self.components {
            let md = crate::importer::read_description(&fmu_path(c))
                .map_err(|e| invalid(format!("component \"{}\": {e}", c.name)))?;
            for (name, value) in &mut c.parameters {
                if let ParameterValue::Enumeration(item) = value {
                    let v = md.variable(name).ok_or_else(|| {
                        invalid(format!("component \"{}\" has no parameter {name}", c.name))
                    })?;
                    let n = md
                        .enumeration_value(v, item)
                        .map_err(|e| invalid(format!("{}.{name}: {e}", c.name)))?;
                    *value = ParameterValue::Integer(n);
                }
            }
            let mut list = Vec::new();
            for conn in &self.connections {
                let ends = [
                    (&conn.start_element, &conn.start_connector, "output"),
                    (&conn.end_element, &conn.end_connector, "input"),
                ];
                for (element, connector, kind) in ends {
                    if *element != c.name || list.iter().any(|(n, _, _)| n == connector) {
                        continue;
                    }
                    let v = md.variable(connector).ok_or_else(|| {
                        invalid(format!(
                            "component \"{}\" has no variable {connector}",
                            c.name
                        ))
                    })?;
                    let ty = match v.value_kind().map_err(invalid)? {
                        model_description::ValueKind::Real => "Real",
                        model_description::ValueKind::Boolean => "Boolean",
                        model_description::ValueKind::String => "String",
                        _ => "Integer",
                    };
                    list.push((connector.clone(), kind, ty));
                }
            }
            connectors.insert(c.name.clone(), list);
        }
        Ok(connectors)
    }
}

/// An `.ssp` unpacked into a private folder (removed on drop) with its parsed SSD.
pub struct UnpackedSsp {
    /// The folder it is unpacked into.
    pub dir: tempfile::TempDir,
    /// Its SystemStructure.ssd.
    pub ssd: Ssd,
}

/// Unpacks an `.ssp` and reads its `SystemStructure.ssd`.
pub fn unpack_ssp(path: &Path) -> Result<UnpackedSsp, SspError> {
    let file = std::fs::File::open(path).map_err(|source| SspError::Io {
        file: path.to_owned(),
        source,
    })?;
    let mut archive = zip::ZipArchive::new(file).map_err(|source| SspError::Zip {
        file: path.to_owned(),
        source,
    })?;
    let dir = tempfile::Builder::new()
        .prefix("hevesim-ssp-")
        .tempdir()
        .map_err(|source| SspError::Io {
            file: path.to_owned(),
            source,
        })?;
    archive
        .extract(dir.path())
        .map_err(|source| SspError::Zip {
            file: path.to_owned(),
            source,
        })?;
    let ssd = Ssd::read(&dir.path().join("SystemStructure.ssd"))?;
    Ok(UnpackedSsp { dir, ssd })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_reads_back_the_same_system() {
        let ssd = Ssd {
            name: "t".into(),
            system: "s".into(),
            components: vec![ComponentDef {
                name: "a".into(),
                source: "resources/a.fmu".into(),
                parameters: vec![
                    ("x".into(), ParameterValue::Real(0.1)),
                    ("n".into(), ParameterValue::Integer(6)),
                    ("b".into(), ParameterValue::Boolean(true)),
                    ("f".into(), ParameterValue::String("a<b".into())),
                    ("e".into(), ParameterValue::Enumeration("hybrid".into())),
                ],
            }],
            connections: vec![ConnectionDef {
                start_element: "a".into(),
                start_connector: "y".into(),
                end_element: "a".into(),
                end_connector: "u".into(),
            }],
            default_experiment: Some((0.0, 1369.0)),
            default_step: Some(0.01),
        };
        assert_eq!(Ssd::parse(&ssd.to_xml(), Path::new("t.ssd")).unwrap(), ssd);
    }

    #[test]
    fn reads_another_tools_prefixes_and_external_ssv() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("p.ssv"),
            r#"<ParameterSet xmlns="http://ssp-standard.org/SSP1/SystemStructureParameterValues"><Parameters><Parameter name="k"><Real value="2.5"/></Parameter></Parameters></ParameterSet>"#,
        )
        .unwrap();
        let text = r#"<SystemStructureDescription xmlns="http://ssp-standard.org/SSP1/SystemStructureDescription" name="x" version="1.0">
          <System name="sys"><Elements>
            <Component name="c" source="c.fmu"><ParameterBindings><ParameterBinding source="p.ssv"/></ParameterBindings></Component>
          </Elements></System></SystemStructureDescription>"#;
        let ssd = Ssd::parse(text, &dir.path().join("x.ssd")).unwrap();
        assert_eq!(
            ssd.components[0].parameters,
            vec![("k".into(), ParameterValue::Real(2.5))]
        );
    }

    #[test]
    fn bad_documents_name_the_file() {
        let e = Ssd::parse("<a><b></a>", Path::new("bad.ssd"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.ssd"), "{e}");
        let e = Ssd::parse("<Other/>", Path::new("bad.ssd"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no SystemStructureDescription"), "{e}");
    }
}
