//! cosim: a general FMI 2.0 co-simulation master. It runs anyone's co-simulation FMUs, not
//! only hevesim's, and knows nothing of trucks.
//!
//! A run is four steps, each in its own module:
//!
//! 1. **load** — [`importer::Fmu::load`] unpacks an `.fmu`, reads its `modelDescription.xml` and
//!    loads its binary; [`ssp::Ssd`] describes a system (read from an `.ssd`, unpacked from an
//!    `.ssp` by [`run::SystemFile::open`], or built in code).
//! 2. **connect** — [`system::System::build`] instantiates every component, binds its
//!    parameters, checks each connection (names, causality, type, unit) and finds the stepping
//!    order along the causal chain.
//! 3. **step** — [`simulate::Simulation`] initializes the system and advances it by
//!    fixed communication steps, Gauss–Seidel in that order.
//! 4. **record** — [`simulate::Probe`] reads any variable after a step; [`record::Recorder`]
//!    streams chosen variables to CSV, and what it wrote survives a failed run.
//!
//! [`run::run`] ties them together for a whole run. Every error names its culprit: the
//! component, the FMI function, the time and the FMU's own message.
//!
//! A system read from SSP 1.0, and what building it says when an FMU is missing:
//!
//! ```
//! use cosim::ssp::{ParameterValue, Ssd};
//! use cosim::system::System;
//! use std::path::Path;
//!
//! let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
//! <ssd:SystemStructureDescription version="1.0" name="chain"
//!     xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
//!     xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
//!     xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
//!   <ssd:System name="chain">
//!     <ssd:Elements>
//!       <ssd:Component name="source" source="sine.fmu">
//!         <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
//!           <ssv:ParameterSet version="1.0" name="source"><ssv:Parameters>
//!             <ssv:Parameter name="amplitude"><ssv:Real value="2.5"/></ssv:Parameter>
//!           </ssv:Parameters></ssv:ParameterSet>
//!         </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
//!       </ssd:Component>
//!       <ssd:Component name="filter" source="lag.fmu"/>
//!     </ssd:Elements>
//!     <ssd:Connections>
//!       <ssd:Connection startElement="source" startConnector="y" endElement="filter" endConnector="u"/>
//!     </ssd:Connections>
//!   </ssd:System>
//! </ssd:SystemStructureDescription>"#;
//! let ssd = Ssd::parse(xml, Path::new("chain.ssd"))?;
//! assert_eq!(ssd.components[0].parameters, [("amplitude".to_owned(), ParameterValue::Real(2.5))]);
//! assert_eq!(ssd.connections[0].to_string(), "source.y -> filter.u");
//!
//! let missing = System::build(&ssd, Path::new("no/such/folder"), false).err().unwrap();
//! assert!(missing.to_string().starts_with("component \"source\": "), "{missing}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A whole run of two FMUs, output to input:
//!
//! ```no_run
//! use cosim::ssp::{ComponentDef, ConnectionDef, Ssd};
//! use cosim::{simulate::Simulation, system::System};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let component = |name: &str, source: &str| ComponentDef {
//!     name: name.into(),
//!     source: source.into(),
//!     parameters: vec![],
//! };
//! let ssd = Ssd {
//!     components: vec![component("source", "sine.fmu"), component("filter", "lag.fmu")],
//!     connections: vec![ConnectionDef {
//!         start_element: "source".into(),
//!         start_connector: "y".into(),
//!         end_element: "filter".into(),
//!         end_connector: "u".into(),
//!     }],
//!     ..Ssd::default()
//! };
//! let system = System::build(&ssd, std::path::Path::new("."), false)?;
//! let mut sim = Simulation::new(system, 0.0, 0.01)?;
//! let y = sim.probe("filter.y")?;
//! sim.initialize(Some(1.0))?;
//! for _ in 0..100 {
//!     sim.advance()?;
//! }
//! println!("filter.y = {} at t = {} s", sim.value(y), sim.time);
//! # Ok(())
//! # }
//! ```

#![deny(missing_docs)]

pub mod check;
pub mod importer;
pub mod interrupt;
pub mod names;
pub mod output;
pub mod record;
pub mod run;
pub mod simulate;
pub mod ssp;
pub mod system;
