//! The truck's contract: what it needs of each of its six components, so that any FMU can stand
//! in for one of them.
//!
//! Every need is derived from where the truck uses the component, never listed by hand: the
//! connections and the parameters of [`truck::system`], the parameters the linked rules set
//! ([`crate::truck::linked`]) and the plant parameters the controller copies, the outputs the summary
//! reads ([`truck::reads::SUMMARY_READS`]) and those the energy audit integrates
//! ([`truck::reads::AUDIT_TERMS`]). The type and unit of each need are the built-in unit's declaration,
//! so the contract is the built-in FMUs' interface as the truck uses it. [`check`] holds a
//! model description to it, before anything runs, and says every mismatch at once.

use crate::truck::{self, Truck};
use cosim::ssp::{ParameterValue, Ssd};
use fmi_export::{Catalog, FmuModel};
use model_description::{Causality, ModelDescription, ScalarVariable, ValueKind};
use serde::Serialize;
use std::collections::BTreeMap;

/// The six components, in the order the truck's signals flow.
pub const COMPONENTS: [&str; 6] = [
    "controller",
    "engine",
    "driveline",
    "motor",
    "battery",
    "vehicle",
];

/// What a unit may do with a need it does not meet.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(tag = "if_missing", rename_all = "snake_case")]
pub enum Missing {
    /// The truck cannot run without it: the unit is refused.
    Refused,
    /// Only the energy audit's `term` needs it: the audit reports that term as unknown.
    AuditTerm { term: String },
    /// A linked rule sets it: the rule is skipped, with a warning.
    Skipped { rule: String },
    /// The controller copies it: the copy keeps the built-in unit's value, with a warning.
    CopyKeepsBuiltIn { copy: String },
    /// A counter of numerical fallbacks ([`truck::reads::FALLBACKS`]): the run cannot fail on
    /// what the unit does not count, with a warning.
    Unchecked,
}

/// One variable the truck needs of a component.
#[derive(Debug, Clone, Serialize)]
pub struct Need {
    pub component: String,
    pub variable: String,
    /// `input` (the truck drives it), `output` (the truck reads it) or `parameter` (the truck
    /// sets or copies it).
    pub causality: String,
    /// The FMI type: Real, Integer, Boolean or String.
    #[serde(rename = "type")]
    pub kind: String,
    /// The unit a Real must have (the built-in unit's); none for the other types.
    pub unit: Option<String>,
    /// What the truck does with it: `from engine.speed`, `to motor.bus_voltage`, `the summary`,
    /// `the audit's battery losses`, `set by the truck`, a linked rule, a copy.
    pub uses: Vec<String>,
    pub missing: Missing,
    /// The trucks that have this need.
    pub trucks: Vec<Truck>,
}

/// The whole contract: every need of every component, in [`COMPONENTS`] order.
#[derive(Debug, Clone, Serialize)]
pub struct Contract {
    pub needs: Vec<Need>,
}

/// The built-in unit's model description of `component`.
pub fn builtin(component: &str) -> Result<&'static ModelDescription, String> {
    fn of<M: FmuModel>() -> Result<&'static ModelDescription, String> {
        Ok(&Catalog::<M>::get()?.description)
    }
    match component {
        "controller" => of::<fmu_controller::ControllerFmu>(),
        "engine" => of::<fmu_engine::EngineFmu>(),
        "driveline" => of::<fmu_driveline::DrivelineFmu>(),
        "motor" => of::<fmu_motor::MotorFmu>(),
        "battery" => of::<fmu_battery::BatteryFmu>(),
        "vehicle" => of::<fmu_vehicle::VehicleFmu>(),
        other => Err(unknown_component(other)),
    }
}

/// The error for a component name the truck does not have, with the nearest one.
pub fn unknown_component(name: &str) -> String {
    let nearest = COMPONENTS
        .iter()
        .map(|c| (strsim::jaro_winkler(name, c), *c))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .filter(|(score, _)| *score > 0.7)
        .map(|(_, c)| format!(" (did you mean {c}?)"))
        .unwrap_or_default();
    format!(
        "the truck has no component \"{name}\"{nearest}: it has {}",
        COMPONENTS.join(", ")
    )
}

/// A variable's FMI type name (Enumeration counts as Integer: it travels as one).
fn kind_name(v: &ScalarVariable) -> &'static str {
    match v.value_kind() {
        Ok(ValueKind::Real) => "Real",
        Ok(ValueKind::Integer | ValueKind::Enumeration) => "Integer",
        Ok(ValueKind::Boolean) => "Boolean",
        Ok(ValueKind::String) => "String",
        Err(_) => "untyped",
    }
}

/// A causality as the standard spells it.
fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

impl Contract {
    /// [`Self::of_trucks`], derived once per process: every run with a swapped unit fits its
    /// truck to it.
    pub fn get() -> Result<&'static Contract, String> {
        static CONTRACT: std::sync::OnceLock<Result<Contract, String>> = std::sync::OnceLock::new();
        CONTRACT
            .get_or_init(Contract::of_trucks)
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The contract of the two trucks, derived from their assembly and the built-in units.
    pub fn of_trucks() -> Result<Contract, String> {
        let mut needs = Needs(BTreeMap::new());
        for truck in [Truck::Conventional, Truck::Hybrid] {
            let plain = truck::system(truck, truck.paper_strategy(), "udds", 0.6);
            needs.connections(truck, &plain)?;
            needs.settings(truck, &plain)?;
            needs.linked(truck, &plain)?;
            needs.copies(truck, &plain)?;
            needs.reads(truck, &plain)?;
        }
        Ok(Contract {
            needs: needs.0.into_values().collect(),
        })
    }

    /// The needs of `component` that `trucks` have.
    pub fn of<'a>(
        &'a self,
        component: &'a str,
        trucks: &'a [Truck],
    ) -> impl Iterator<Item = &'a Need> {
        self.needs.iter().filter(move |n| {
            n.component == component && n.trucks.iter().any(|t| trucks.contains(t))
        })
    }

    /// The contract as Markdown: one table per component.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        for component in COMPONENTS {
            md.push_str(&format!(
                "\n### {component}\n\n| variable | causality | type | unit | what the truck does with it | if a unit lacks it |\n|---|---|---|---|---|---|\n"
            ));
            for n in self.needs.iter().filter(|n| n.component == component) {
                let only = match n.trucks.as_slice() {
                    [t] => format!(" ({} only)", t.name()),
                    _ => String::new(),
                };
                let missing = match &n.missing {
                    Missing::Refused => "refused".to_owned(),
                    Missing::AuditTerm { term } => format!("the audit's {term} unknown"),
                    Missing::Skipped { .. } => "the rule skipped, warned".to_owned(),
                    Missing::CopyKeepsBuiltIn { copy } => {
                        format!("`{copy}` keeps the built-in value, warned")
                    }
                    Missing::Unchecked => "not checked, warned".to_owned(),
                };
                md.push_str(&format!(
                    "| `{}` | {} | {} | {} | {}{only} | {missing} |\n",
                    n.variable,
                    n.causality,
                    n.kind,
                    n.unit
                        .as_deref()
                        .map_or(String::new(), |u| format!("`{u}`")),
                    n.uses.join("; "),
                ));
            }
        }
        md
    }
}

/// What [`check`] found: the mismatches that refuse the unit and the warnings it runs with.
#[derive(Debug, Default)]
pub struct Verdict {
    pub refused: Vec<String>,
    pub warnings: Vec<String>,
}

/// The unit described by `md` as `component` of `trucks`, held to the contract. `label` names
/// it in every message (`battery (my_pack.fmu)`).
pub fn check(
    contract: &Contract,
    component: &str,
    label: &str,
    md: &ModelDescription,
    trucks: &[Truck],
) -> Verdict {
    let mut verdict = Verdict::default();
    let builtin = builtin(component).ok();
    for need in contract.of(component, trucks) {
        let unit = need
            .unit
            .as_deref()
            .map_or(String::new(), |u| format!(" [{u}]"));
        let uses = need.uses.join("; ");
        let Some(v) = md.variable(&need.variable) else {
            let what = format!(
                "{label} has no {} \"{}\"{unit}",
                need.causality, need.variable
            );
            match &need.missing {
                Missing::Refused => verdict.refused.push(format!("{what} ({uses})")),
                Missing::AuditTerm { term } => verdict.warnings.push(format!(
                    "{what}: the energy audit cannot close its {term} term"
                )),
                Missing::Skipped { rule } => verdict
                    .warnings
                    .push(format!("{what}: the rule that sets {rule} is skipped")),
                Missing::CopyKeepsBuiltIn { copy } => verdict.warnings.push(format!(
                    "{what}: {copy} keeps the built-in {component}'s value, so the controller computes with another {component} than the one it drives"
                )),
                Missing::Unchecked => verdict.warnings.push(format!(
                    "{what}: a run cannot fail on the numerical fallbacks it would count"
                )),
            }
            continue;
        };
        let strict = matches!(need.missing, Missing::Refused);
        let mut fault = |why: String| {
            if strict {
                verdict.refused.push(format!("{label}: {why}"));
            } else {
                verdict
                    .warnings
                    .push(format!("{label}: {why}; it is left alone"));
            }
        };
        let kind = kind_name(v);
        if kind != need.kind {
            fault(format!(
                "\"{}\" is {kind} here; the truck needs {} ({uses})",
                need.variable, need.kind
            ));
            continue;
        }
        let causality = causality_name(v.causality);
        let fits = match need.causality.as_str() {
            "input" => v.causality == Causality::Input,
            "parameter" => v.causality == Causality::Parameter,
            // The summary and the audit only read; a connection needs an output.
            _ if need.uses.iter().all(|u| !u.starts_with("to ")) => {
                matches!(v.causality, Causality::Output | Causality::Local)
            }
            _ => v.causality == Causality::Output,
        };
        if !fits {
            let does = match need.causality.as_str() {
                "input" => "drives it as an input",
                "parameter" => "sets it as a parameter",
                _ => "reads it as an output",
            };
            fault(format!(
                "\"{}\" is {} {causality} here; the truck {does} ({uses})",
                need.variable,
                if causality.starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "an"
                } else {
                    "a"
                }
            ));
            continue;
        }
        if let Some(wanted) = &need.unit {
            match md.unit_of(v) {
                None => verdict.warnings.push(format!(
                    "{label}: \"{}\" declares no unit: taken as \"{wanted}\"",
                    need.variable
                )),
                Some(u) if u != wanted => fault(format!(
                    "\"{}\": unit \"{u}\" where the truck needs \"{wanted}\"",
                    need.variable
                )),
                Some(_) => {}
            }
        }
        if let (Missing::CopyKeepsBuiltIn { copy }, Some(b)) = (&need.missing, builtin) {
            let start = |md: &ModelDescription| md.variable(&need.variable).and_then(start_value);
            if start(md) != start(b) && start(md).is_some() {
                verdict.warnings.push(format!(
                    "{label}: \"{}\" starts at {} where the built-in {component}'s is {}: {copy} follows it only when it is set (--set {component}.{})",
                    need.variable,
                    shown(start(md)),
                    shown(start(b)),
                    need.variable
                ));
            }
        }
    }
    verdict
}

/// A variable's start value as a parameter value.
fn start_value(v: &ScalarVariable) -> Option<ParameterValue> {
    if let Some(r) = &v.real {
        return r.start.map(ParameterValue::Real);
    }
    if let Some(i) = &v.integer {
        return i.start.map(ParameterValue::Integer);
    }
    if let Some(b) = &v.boolean {
        return b.start.map(ParameterValue::Boolean);
    }
    v.string
        .as_ref()
        .and_then(|s| s.start.clone())
        .map(ParameterValue::String)
}

fn shown(value: Option<ParameterValue>) -> String {
    value.map_or_else(|| "none".into(), |v| v.describe())
}

/// The needs found so far, keyed by the component's place in [`COMPONENTS`] and the need.
struct Needs(BTreeMap<(usize, String), Need>);

impl Needs {
    /// Adds that `truck` uses `variable` of `component` as `causality`, `using` it so; a need
    /// found again gains the use and the truck, and keeps the strictest `missing`.
    fn add(
        &mut self,
        truck: Truck,
        component: &str,
        variable: &str,
        causality: &str,
        using: String,
        missing: Missing,
    ) -> Result<(), String> {
        let md = builtin(component)?;
        let v = md.variable(variable).ok_or_else(|| {
            format!("the built-in {component} has no variable \"{variable}\" the truck uses")
        })?;
        let order = COMPONENTS
            .iter()
            .position(|c| *c == component)
            .unwrap_or(COMPONENTS.len());
        let need = self
            .0
            .entry((order, format!("{causality} {variable}")))
            .or_insert_with(|| Need {
                component: component.into(),
                variable: variable.into(),
                causality: causality.into(),
                kind: kind_name(v).into(),
                unit: md.unit_of(v).map(str::to_owned),
                uses: Vec::new(),
                missing: missing.clone(),
                trucks: Vec::new(),
            });
        if !need.uses.contains(&using) {
            need.uses.push(using);
        }
        if !need.trucks.contains(&truck) {
            need.trucks.push(truck);
        }
        need.missing = need.missing.clone().min(missing);
        Ok(())
    }

    /// Both ends of every connection of the truck's system `plain`.
    fn connections(&mut self, truck: Truck, plain: &Ssd) -> Result<(), String> {
        for c in &plain.connections {
            let (from, to) = (&c.start_element, &c.end_element);
            let (output, input) = (&c.start_connector, &c.end_connector);
            let (to_input, from_output) =
                (format!("to {to}.{input}"), format!("from {from}.{output}"));
            self.add(truck, from, output, "output", to_input, Missing::Refused)?;
            self.add(truck, to, input, "input", from_output, Missing::Refused)?;
        }
        Ok(())
    }

    /// The parameters the truck's system `plain` sets.
    fn settings(&mut self, truck: Truck, plain: &Ssd) -> Result<(), String> {
        for c in &plain.components {
            for (p, _) in &c.parameters {
                let why = if c.name == "battery" && p == "soc_initial" {
                    "set by the truck (and by the J2711 charge balance's runs)"
                } else {
                    "set by the truck"
                };
                self.add(truck, &c.name, p, "parameter", why.into(), Missing::Refused)?;
            }
        }
        Ok(())
    }

    /// The parameters the linked rules set when the truck is assembled.
    fn linked(&mut self, truck: Truck, plain: &Ssd) -> Result<(), String> {
        let (linked, _) = truck::assemble(truck, truck.paper_strategy(), "udds", 0.6, &[])?;
        for c in &linked.components {
            let own = plain.components.iter().find(|p| p.name == c.name);
            for (p, _) in &c.parameters {
                if own.is_some_and(|o| o.parameters.iter().any(|(n, _)| n == p)) {
                    continue;
                }
                let name = format!("{}.{p}", c.name);
                let rule = crate::truck::linked::rule(&name).unwrap_or_else(|| "linked".into());
                let using = format!("{name} {rule}");
                self.add(
                    truck,
                    &c.name,
                    p,
                    "parameter",
                    using,
                    Missing::Skipped { rule: name },
                )?;
            }
        }
        Ok(())
    }

    /// The plant parameters the controller copies, of the components the truck has.
    fn copies(&mut self, truck: Truck, plain: &Ssd) -> Result<(), String> {
        let has = |component: &str| plain.components.iter().any(|c| c.name == component);
        for copy in fmu_controller::PLANT_COPIES
            .iter()
            .filter(|c| has(c.component))
        {
            let name = format!("controller.{}", copy.name);
            let using = format!("copied by {name}");
            let missing = Missing::CopyKeepsBuiltIn { copy: name };
            self.add(
                truck,
                copy.component,
                copy.parameter,
                "parameter",
                using,
                missing,
            )?;
        }
        Ok(())
    }

    /// What a run reads by name: the summary's figures, the pack's mass, the audit's terms.
    fn reads(&mut self, truck: Truck, plain: &Ssd) -> Result<(), String> {
        let has = |component: &str| plain.components.iter().any(|c| c.name == component);
        let summary = truck::reads::SUMMARY_READS
            .iter()
            .map(|r| (*r, "the summary".to_owned(), Missing::Refused));
        let mass = std::iter::once((
            truck::reads::PACK_MASS,
            "vehicle.sprung_mass follows it when the battery is another unit".to_owned(),
            Missing::Skipped {
                rule: "vehicle.sprung_mass".into(),
            },
        ));
        let audit = truck::reads::AUDIT_TERMS.iter().flat_map(|t| {
            t.outputs.iter().map(move |r| {
                let term = t.name.to_owned();
                (
                    *r,
                    format!("the audit's {term}"),
                    Missing::AuditTerm { term },
                )
            })
        });
        let fallbacks = truck::reads::FALLBACKS.iter().map(|(r, _)| {
            (
                *r,
                "the run's checks (0 in a sound run)".to_owned(),
                Missing::Unchecked,
            )
        });
        for (read, using, missing) in summary.chain(mass).chain(audit).chain(fallbacks) {
            let (component, variable) = read.split_once('.').unwrap_or_default();
            if has(component) {
                self.add(truck, component, variable, "output", using, missing)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contract() -> Contract {
        Contract::of_trucks().unwrap()
    }

    /// The built-in battery's description with `change` made to it.
    fn battery_with(change: impl FnOnce(&mut ModelDescription)) -> Verdict {
        let mut md = builtin("battery").unwrap().clone();
        change(&mut md);
        check(
            &contract(),
            "battery",
            "battery (my_pack.fmu)",
            &md,
            &[Truck::Hybrid],
        )
    }

    fn variable<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut ScalarVariable {
        md.model_variables
            .variables
            .iter_mut()
            .find(|v| v.name == name)
            .unwrap()
    }

    fn remove(md: &mut ModelDescription, name: &str) {
        md.model_variables.variables.retain(|v| v.name != name);
    }

    #[test]
    fn the_docs_are_the_contract() {
        let c = contract();
        let json = std::fs::read_to_string("../docs/contract.json").unwrap();
        assert_eq!(
            json.trim_end(),
            serde_json::to_string_pretty(&c).unwrap(),
            "docs/contract.json is stale: `hevesim contract --json > docs/contract.json`"
        );
        let page = std::fs::read_to_string("../docs/interface.md").unwrap();
        let begin = "<!-- generated by `hevesim contract --markdown`: begin -->\n";
        let end = "<!-- generated by `hevesim contract --markdown`: end -->";
        let (_, rest) = page.split_once(begin).unwrap();
        let (tables, _) = rest.split_once(end).unwrap();
        assert_eq!(
            tables,
            c.markdown(),
            "docs/interface.md's tables are stale: paste `hevesim contract --markdown`"
        );
    }

    #[test]
    fn every_builtin_unit_meets_it_without_a_word() {
        let c = contract();
        for component in COMPONENTS {
            let v = check(
                &c,
                component,
                component,
                builtin(component).unwrap(),
                &[Truck::Conventional, Truck::Hybrid],
            );
            assert!(
                v.refused.is_empty() && v.warnings.is_empty(),
                "{component}: {v:?}"
            );
        }
    }

    #[test]
    fn the_contract_holds_what_the_truck_uses() {
        let c = contract();
        let need = |component: &str, variable: &str| {
            c.needs
                .iter()
                .find(|n| n.component == component && n.variable == variable)
                .unwrap_or_else(|| panic!("{component}.{variable} is not in the contract"))
        };
        let current = need("battery", "current");
        assert_eq!(
            (current.causality.as_str(), current.unit.as_deref()),
            ("input", Some("A"))
        );
        assert_eq!(current.trucks, [Truck::Hybrid]);
        assert_eq!(need("battery", "soc_initial").missing, Missing::Refused);
        assert!(matches!(
            need("battery", "loss_power").missing,
            Missing::AuditTerm { .. }
        ));
        assert!(matches!(
            need("engine", "inertia").missing,
            Missing::Skipped { .. }
        ));
        assert!(matches!(
            need("motor", "scale").missing,
            Missing::CopyKeepsBuiltIn { .. }
        ));
        assert_eq!(need("engine", "fuel_used").missing, Missing::Refused);
        let speed = need("engine", "speed");
        assert!(
            speed.uses.contains(&"to driveline.engine_speed".to_owned()),
            "{speed:?}"
        );
        assert_eq!(speed.trucks.len(), 2);
    }

    #[test]
    fn a_unit_that_breaks_it_is_refused_with_every_mismatch() {
        let v = battery_with(|md| {
            remove(md, "terminal_voltage");
            variable(md, "current").causality = Causality::Output;
            variable(md, "soc").real.as_mut().unwrap().unit = Some("%".into());
            remove(md, "soc_initial");
        });
        let all = v.refused.join("\n");
        assert_eq!(v.refused.len(), 4, "{all}");
        assert!(all.contains("battery (my_pack.fmu) has no output \"terminal_voltage\" [V] (to motor.bus_voltage)"), "{all}");
        assert!(all.contains("\"current\" is an output here; the truck drives it as an input (from motor.current)"), "{all}");
        assert!(
            all.contains("\"soc\": unit \"%\" where the truck needs \"1\""),
            "{all}"
        );
        assert!(
            all.contains("has no parameter \"soc_initial\" [1]"),
            "{all}"
        );
    }

    #[test]
    fn a_type_or_a_unit_of_a_declared_type_is_held_to_it() {
        let v = battery_with(|md| {
            let soc = variable(md, "soc");
            soc.real = None;
            soc.integer = Some(Default::default());
        });
        assert!(
            v.refused[0].contains("\"soc\" is Integer here; the truck needs Real"),
            "{v:?}"
        );
        // A unit given by the variable's declared type counts as its own.
        let v = battery_with(|md| {
            let real = variable(md, "current").real.as_mut().unwrap();
            real.unit = None;
            real.declared_type = Some("Current".into());
            md.type_definitions = Some(model_description::TypeDefinitions {
                simple_types: vec![model_description::SimpleType {
                    name: "Current".into(),
                    real: Some(model_description::RealType {
                        quantity: None,
                        unit: Some("kA".into()),
                    }),
                    ..Default::default()
                }],
            });
        });
        assert!(
            v.refused[0].contains("\"current\": unit \"kA\" where the truck needs \"A\""),
            "{v:?}"
        );
    }

    #[test]
    fn what_a_unit_may_lack_is_said_and_taken() {
        let v = battery_with(|md| {
            variable(md, "terminal_voltage").real.as_mut().unwrap().unit = None;
            remove(md, "loss_power");
        });
        assert!(v.refused.is_empty(), "{v:?}");
        let all = v.warnings.join("\n");
        assert!(
            all.contains("\"terminal_voltage\" declares no unit: taken as \"V\""),
            "{all}"
        );
        assert!(all.contains("has no output \"loss_power\" [W]: the energy audit cannot close its battery losses term"), "{all}");
        let mut engine = builtin("engine").unwrap().clone();
        remove(&mut engine, "inertia");
        remove(&mut engine, "idle_speed");
        let v = check(
            &contract(),
            "engine",
            "engine (v6.fmu)",
            &engine,
            &[Truck::Hybrid],
        );
        assert!(v.refused.is_empty(), "{v:?}");
        let all = v.warnings.join("\n");
        assert!(
            all.contains("the rule that sets engine.inertia is skipped"),
            "{all}"
        );
        assert!(
            all.contains("controller.engine_idle_speed keeps the built-in engine's value"),
            "{all}"
        );
    }

    #[test]
    fn a_motor_or_battery_is_not_asked_of_the_conventional_truck() {
        let c = contract();
        assert_eq!(c.of("battery", &[Truck::Conventional]).count(), 0);
        assert!(c
            .of("controller", &[Truck::Conventional])
            .all(|n| n.variable != "soc"));
        assert!(unknown_component("moter").contains("did you mean motor?"));
    }
}
