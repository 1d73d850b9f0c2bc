//! A connected system of FMU instances, built from an SSD and checked before anything runs.
//!
//! Every connection must start at an output and end at an input, with matching types and, for
//! Reals declaring units, the same unit; each input is driven once. The stepping order is
//! Gauss–Seidel along the causal chain: breadth-first along the connections from the first
//! component of the SSD, then ordered so that every direct-feedthrough connection (one whose
//! input an output of the receiving FMU depends on, by its ModelStructure) runs upstream first.
//! A cycle made only of direct-feedthrough paths is an algebraic loop and is refused by name.

use crate::importer::{FmiError, Fmu, ImportError, Instance, Unit, Unpacked, Value};
use crate::ssp::{ComponentDef, ConnectionDef, ParameterValue, Ssd};
use model_description::{Causality, ModelDescription, ValueKind};
use std::collections::{HashMap, VecDeque};
use std::path::Path;
use std::sync::Arc;

/// Why a system cannot be built; each names the component, connection or loop at fault.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("component \"{component}\": {source}")]
    /// A component's FMU could not be imported.
    Import {
        /// The component.
        component: String,
        /// Why its FMU could not be imported.
        source: Box<ImportError>,
    },
    #[error("component \"{component}\": {source}")]
    /// A component's FMU refused a call while the system was set up.
    Fmi {
        /// The component.
        component: String,
        /// The call that failed.
        source: Box<FmiError>,
    },
    #[error("connection {connection}: {why}")]
    /// A connection is not possible (no such variable, wrong causality, mismatched type or unit).
    Connection {
        /// The connection, `a.y -> b.u`.
        connection: String,
        /// Why it is not possible.
        why: String,
    },
    #[error("component \"{component}\", parameter \"{parameter}\": {why}")]
    /// A parameter value cannot be bound.
    Parameter {
        /// The component.
        component: String,
        /// The parameter.
        parameter: String,
        /// Why it cannot be bound.
        why: String,
    },
    #[error("algebraic loop of direct-feedthrough variables: {0}")]
    /// The direct-feedthrough variables that feed back on themselves, in order.
    AlgebraicLoop(String),
    #[error("{0}")]
    /// The system is not usable as given; the text says why.
    Invalid(String),
}

/// A variable of a component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Port {
    /// The component's index in [`System::components`].
    pub component: usize,
    /// The variable's value reference.
    pub vr: u32,
    /// Its type.
    pub kind: ValueKind,
}

/// A checked connection, output to input.
#[derive(Debug, Clone)]
pub struct Link {
    /// The output.
    pub from: Port,
    /// The input it feeds.
    pub to: Port,
    /// The connection as text, `a.y -> b.u`.
    pub name: String,
}

/// One instance of the system with the parameter values bound to it.
pub struct Component {
    /// The component's name.
    pub name: String,
    /// Its instance.
    pub instance: Box<dyn Unit>,
    /// The parameter values set on it before initialization, by value reference.
    pub parameters: Vec<(u32, Value)>,
}

/// The checked system and its stepping order.
pub struct System {
    /// The components, in the SSD's order.
    pub components: Vec<Component>,
    /// The connections.
    pub links: Vec<Link>,
    /// The stepping order: component indices, each after the outputs it depends on.
    pub order: Vec<usize>,
}

impl System {
    /// Loads every component's FMU (sources relative to `base`), instantiates it, binds its
    /// parameters and checks the connections. The FMUs are unpacked side by side, one thread
    /// each, then loaded one at a time (a library's initializers may not run concurrently with
    /// another's); an FMU used by several components is loaded once.
    pub fn build(ssd: &Ssd, base: &Path, logging: bool) -> Result<System, SystemError> {
        let mut paths: Vec<(std::path::PathBuf, &str)> = Vec::new();
        for def in &ssd.components {
            let path = base.join(&def.source);
            if !paths.iter().any(|(p, _)| *p == path) {
                paths.push((path, &def.name));
            }
        }
        let import = |component: &str| {
            let component = component.to_string();
            move |e| SystemError::Import {
                component,
                source: Box::new(e),
            }
        };
        let unpacked: Vec<Result<Unpacked, SystemError>> = std::thread::scope(|scope| {
            let handles: Vec<_> = paths
                .iter()
                .map(|(path, component)| {
                    scope.spawn(move || Unpacked::new(path).map_err(import(component)))
                })
                .collect();
            handles
                .into_iter()
                .zip(&paths)
                .map(|(h, (path, component))| {
                    h.join().unwrap_or_else(|_| {
                        Err(SystemError::Invalid(format!(
                            "component \"{component}\": unpacking {} panicked",
                            path.display()
                        )))
                    })
                })
                .collect()
        });
        let mut loaded = Vec::with_capacity(paths.len());
        for ((_, component), u) in paths.iter().zip(unpacked) {
            loaded.push(u?.load().map(Arc::new).map_err(import(component)));
        }
        let mut fmus: HashMap<std::path::PathBuf, Arc<Fmu>> = HashMap::new();
        for ((path, _), fmu) in paths.into_iter().zip(loaded) {
            fmus.insert(path, fmu?);
        }
        System::assemble(ssd, |def| {
            let fmu = fmus[&base.join(&def.source)].clone();
            let instance =
                Instance::new(fmu, &def.name, logging).map_err(|e| SystemError::Fmi {
                    component: def.name.clone(),
                    source: Box::new(e),
                })?;
            Ok(Box::new(instance))
        })
    }

    /// The system of `ssd` with each component made by `make`: binds the parameters, checks
    /// the connections and finds the stepping order.
    pub fn assemble(
        ssd: &Ssd,
        mut make: impl FnMut(&ComponentDef) -> Result<Box<dyn Unit>, SystemError>,
    ) -> Result<System, SystemError> {
        let mut components = Vec::new();
        let mut index = HashMap::new();
        for def in &ssd.components {
            if index.insert(def.name.clone(), components.len()).is_some() {
                return Err(SystemError::Invalid(format!(
                    "two components are named \"{}\"",
                    def.name
                )));
            }
            let instance = make(def)?;
            let parameters = def
                .parameters
                .iter()
                .map(|(n, v)| bind(instance.description(), &def.name, n, v))
                .collect::<Result<_, _>>()?;
            components.push(Component {
                name: def.name.clone(),
                instance,
                parameters,
            });
        }
        let links = ssd
            .connections
            .iter()
            .map(|c| link(c, &index, &components))
            .collect::<Result<Vec<_>, _>>()?;
        let mut driven = HashMap::new();
        for l in &links {
            if let Some(other) = driven.insert(l.to, l.name.clone()) {
                return Err(SystemError::Connection {
                    connection: l.name.clone(),
                    why: format!("its input is already driven by {other}"),
                });
            }
        }
        let order = stepping_order(&components, &links)?;
        Ok(System {
            components,
            links,
            order,
        })
    }

    /// Component index by name.
    pub fn component(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }
}

/// The variable `name` of `md` with its kind.
pub fn variable<'a>(
    md: &'a ModelDescription,
    name: &str,
) -> Option<(&'a model_description::ScalarVariable, ValueKind)> {
    let v = md.variable(name)?;
    Some((v, v.value_kind().ok()?))
}

/// The value reference and typed value that give parameter (or input) `name` of `md` the
/// value `value`, or an error naming `component`, the parameter and why it cannot.
pub fn bind(
    md: &ModelDescription,
    component: &str,
    name: &str,
    value: &ParameterValue,
) -> Result<(u32, Value), SystemError> {
    let err = |why: String| SystemError::Parameter {
        component: component.into(),
        parameter: name.into(),
        why,
    };
    let (v, kind) = variable(md, name).ok_or_else(|| {
        let settable = md
            .model_variables
            .variables
            .iter()
            .filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input))
            .map(|v| v.name.as_str());
        err(format!(
            "{} has no such variable{}",
            md.model_name,
            crate::names::did_you_mean(name, settable)
        ))
    })?;
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(err(format!(
            "is a {:?}, only parameters and inputs can be given values",
            v.causality
        )));
    }
    let value = match (kind, value) {
        (ValueKind::Real, ParameterValue::Real(x)) => Value::Real(*x),
        (ValueKind::Real, ParameterValue::Integer(x)) => Value::Real(*x as f64),
        (ValueKind::Integer, ParameterValue::Integer(x))
        | (ValueKind::Enumeration, ParameterValue::Integer(x)) => Value::Integer(*x),
        (ValueKind::Boolean, ParameterValue::Boolean(x)) => Value::Boolean(*x),
        (ValueKind::String, ParameterValue::String(x)) => Value::String(x.clone()),
        (ValueKind::String, ParameterValue::Integer(x)) => Value::String(x.to_string()),
        (ValueKind::String, ParameterValue::Real(x)) => Value::String(x.to_string()),
        (
            ValueKind::Enumeration,
            ParameterValue::Enumeration(item) | ParameterValue::String(item),
        ) => Value::Integer(md.enumeration_value(v, item).map_err(err)?),
        (k, v) => {
            return Err(err(format!(
                "a {} variable cannot take {}",
                format!("{k:?}").to_lowercase(),
                v.describe()
            )))
        }
    };
    Ok((v.value_reference, value))
}

fn link(
    c: &ConnectionDef,
    index: &HashMap<String, usize>,
    components: &[Component],
) -> Result<Link, SystemError> {
    let name = c.to_string();
    let fail = |why: String| SystemError::Connection {
        connection: name.clone(),
        why,
    };
    let port = |element: &str,
                connector: &str,
                want: Causality|
     -> Result<(Port, Option<String>), SystemError> {
        let &k = index
            .get(element)
            .ok_or_else(|| fail(format!("there is no component \"{element}\"")))?;
        let md = components[k].instance.description();
        let (v, kind) = variable(md, connector).ok_or_else(|| {
            fail(format!(
                "component \"{element}\" ({}) has no variable \"{connector}\"",
                md.model_name
            ))
        })?;
        if v.causality != want {
            let role = if want == Causality::Output {
                "start at an output"
            } else {
                "end at an input"
            };
            return Err(fail(format!(
                "{element}.{connector} is a {:?}; a connection must {role}",
                v.causality
            )));
        }
        Ok((
            Port {
                component: k,
                vr: v.value_reference,
                kind,
            },
            v.unit().map(str::to_owned),
        ))
    };
    let (from, from_unit) = port(&c.start_element, &c.start_connector, Causality::Output)?;
    let (to, to_unit) = port(&c.end_element, &c.end_connector, Causality::Input)?;
    if from.kind.access() != to.kind.access() {
        let a = |k: ValueKind| {
            let name = format!("{k:?}");
            let vowel = name.starts_with(['A', 'E', 'I', 'O', 'U']);
            format!("{} {name}", if vowel { "an" } else { "a" })
        };
        return Err(fail(format!(
            "{}.{} is {} output and {}.{} {} input: a connection joins one type",
            c.start_element,
            c.start_connector,
            a(from.kind),
            c.end_element,
            c.end_connector,
            a(to.kind)
        )));
    }
    if let (Some(a), Some(b)) = (&from_unit, &to_unit) {
        if a != b {
            return Err(fail(format!("units differ: {a} to {b}")));
        }
    }
    Ok(Link { from, to, name })
}

/// Inputs of component `k` that some output depends on directly (None in the model
/// description means "may depend on all inputs").
fn feedthrough_inputs(component: &Component) -> Vec<(u32, u32)> {
    let md = component.instance.description();
    let vars = &md.model_variables.variables;
    let inputs: Vec<u32> = (1..=vars.len() as u32)
        .filter(|&i| vars[i as usize - 1].causality == Causality::Input)
        .collect();
    let mut pairs = Vec::new();
    for u in md.model_structure.outputs.iter().flat_map(|o| &o.unknowns) {
        let out = vars[u.index as usize - 1].value_reference;
        let deps = u.dependencies.clone().unwrap_or_else(|| inputs.clone());
        for d in deps {
            if let Some(v) = vars
                .get(d as usize - 1)
                .filter(|v| v.causality == Causality::Input)
            {
                pairs.push((v.value_reference, out));
            }
        }
    }
    pairs
}

fn stepping_order(components: &[Component], links: &[Link]) -> Result<Vec<usize>, SystemError> {
    let n = components.len();
    // Variable graph: connections and, inside each FMU, input → output feedthrough.
    let through: Vec<Vec<(u32, u32)>> = components.iter().map(feedthrough_inputs).collect();
    type Node = (usize, u32);
    let mut next: HashMap<Node, Vec<Node>> = HashMap::new();
    for l in links {
        next.entry((l.from.component, l.from.vr))
            .or_default()
            .push((l.to.component, l.to.vr));
    }
    for (k, pairs) in through.iter().enumerate() {
        for &(u, y) in pairs {
            next.entry((k, u)).or_default().push((k, y));
        }
    }
    // A cycle in that graph passes through feedthrough in every FMU on it: an algebraic loop.
    if let Some(cycle) = find_cycle(&next) {
        let name = |(k, vr): Node| {
            let c = &components[k];
            let v = c
                .instance
                .description()
                .model_variables
                .variables
                .iter()
                .find(|v| v.value_reference == vr);
            format!("{}.{}", c.name, v.map_or("?", |v| v.name.as_str()))
        };
        return Err(SystemError::AlgebraicLoop(
            cycle.into_iter().map(name).collect::<Vec<_>>().join(" -> "),
        ));
    }
    // Breadth-first rank along the connections from the first component.
    let mut rank = vec![usize::MAX; n];
    let mut queue = VecDeque::new();
    let mut r = 0;
    for start in 0..n {
        if rank[start] != usize::MAX {
            continue;
        }
        rank[start] = r;
        r += 1;
        queue.push_back(start);
        while let Some(k) = queue.pop_front() {
            let mut targets: Vec<usize> = links
                .iter()
                .filter(|l| l.from.component == k)
                .map(|l| l.to.component)
                .collect();
            targets.sort_unstable();
            targets.dedup();
            for t in targets {
                if rank[t] == usize::MAX {
                    rank[t] = r;
                    r += 1;
                    queue.push_back(t);
                }
            }
        }
    }
    // Feedthrough connections constrain the order; otherwise the rank decides (Kahn's algorithm).
    let mut before: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut pending = vec![0usize; n];
    for l in links {
        let feeds = through[l.to.component].iter().any(|&(u, _)| u == l.to.vr);
        if feeds && l.from.component != l.to.component {
            before[l.from.component].push(l.to.component);
            pending[l.to.component] += 1;
        }
    }
    let mut ready: Vec<usize> = (0..n).filter(|&k| pending[k] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while !ready.is_empty() {
        ready.sort_by_key(|&k| std::cmp::Reverse(rank[k]));
        let k = ready.pop().expect("not empty");
        order.push(k);
        for &t in &before[k] {
            pending[t] -= 1;
            if pending[t] == 0 {
                ready.push(t);
            }
        }
    }
    Ok(order)
}

/// A cycle in a directed graph, as its nodes in order, if there is one.
fn find_cycle<N: Copy + Eq + std::hash::Hash>(next: &HashMap<N, Vec<N>>) -> Option<Vec<N>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit<N: Copy + Eq + std::hash::Hash>(
        n: N,
        next: &HashMap<N, Vec<N>>,
        mark: &mut HashMap<N, Mark>,
        path: &mut Vec<N>,
    ) -> Option<Vec<N>> {
        match mark.get(&n) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let start = path
                    .iter()
                    .position(|&p| p == n)
                    .expect("open nodes are on the path");
                let mut cycle = path[start..].to_vec();
                cycle.push(n);
                return Some(cycle);
            }
            None => {}
        }
        mark.insert(n, Mark::Open);
        path.push(n);
        for &m in next.get(&n).into_iter().flatten() {
            if let Some(c) = visit(m, next, mark, path) {
                return Some(c);
            }
        }
        path.pop();
        mark.insert(n, Mark::Done);
        None
    }
    let mut mark = HashMap::new();
    for &n in next.keys() {
        if let Some(c) = visit(n, next, &mut mark, &mut Vec::new()) {
            return Some(c);
        }
    }
    None
}
