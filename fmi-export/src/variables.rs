//! Variables declared once, in Rust: name, causality, variability, start, unit, limits,
//! description and how to read and write the value on the model. Value references are the
//! declaration order; the model description, ModelStructure and GUID are derived from it.

use model_description::{Causality, Initial, Variability};

/// Reads and writes one variable's value on a model of type `M`.
pub enum Access<M> {
    /// A Real variable.
    Real {
        /// Its start value, if it has one.
        start: Option<f64>,
        /// Reads it from the model.
        get: fn(&M) -> f64,
        /// Writes it on the model (none: an output or a calculated value).
        set: Option<fn(&mut M, f64)>,
    },
    /// An Integer variable (or an Enumeration's value).
    Integer {
        /// Its start value, if it has one.
        start: Option<i32>,
        /// Reads it from the model.
        get: fn(&M) -> i32,
        /// Writes it on the model (none: an output or a calculated value).
        set: Option<fn(&mut M, i32)>,
    },
    /// A Boolean variable.
    Boolean {
        /// Its start value, if it has one.
        start: Option<bool>,
        /// Reads it from the model.
        get: fn(&M) -> bool,
        /// Writes it on the model (none: an output or a calculated value).
        set: Option<fn(&mut M, bool)>,
    },
    /// A String variable.
    String {
        /// Its start value, if it has one.
        start: Option<&'static str>,
        /// Reads it from the model.
        get: fn(&M) -> &str,
        /// Writes it on the model (none: an output or a calculated value).
        set: Option<fn(&mut M, &str)>,
    },
}

/// The named items of an enumeration type: `(name, description)`, values 1, 2, …
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Enumeration {
    /// The enumeration type's name in the model description.
    pub type_name: &'static str,
    /// Its items.
    pub items: &'static [(&'static str, &'static str)],
}

/// One declared variable.
pub struct Variable<M> {
    /// The variable's name, unique in the model.
    pub name: &'static str,
    /// What it is, with its unit in brackets: the model description's `description`.
    pub description: &'static str,
    /// Parameter, input, output or local.
    pub causality: Causality,
    /// Constant, fixed, tunable, discrete or continuous.
    pub variability: Variability,
    /// Exact, approx or calculated, where the standard asks for one.
    pub initial: Option<Initial>,
    /// Unit name from [`crate::units`] (Real variables only).
    pub unit: Option<&'static str>,
    /// Preferred display unit (must be one the unit defines).
    pub display_unit: Option<&'static str>,
    /// The least value it may take (Real variables), checked on every set.
    pub min: Option<f64>,
    /// The greatest value it may take (Real variables), checked on every set.
    pub max: Option<f64>,
    /// Names of the inputs this output depends on directly at a communication point.
    pub depends_on: &'static [&'static str],
    /// Set for Integer variables that are enumerations.
    pub enumeration: Option<Enumeration>,
    /// How to read and write it on the model.
    pub access: Access<M>,
}

impl<M> Variable<M> {
    /// True if the importer may set this variable in the given state.
    #[inline]
    pub fn settable_in(&self, state: crate::State) -> bool {
        use crate::State::*;
        match (self.causality, self.variability) {
            (_, Variability::Constant) => false,
            (Causality::Input, _) => {
                matches!(state, Instantiated | InitializationMode | StepComplete)
            }
            (Causality::Parameter, Variability::Tunable) => {
                matches!(state, Instantiated | InitializationMode | StepComplete)
            }
            (Causality::Parameter, _) => matches!(state, Instantiated | InitializationMode),
            _ => false,
        }
    }

    /// Refuses a Real value the variable cannot take: not finite, or outside its [min, max].
    /// The one check fmi2SetReal and the in-process path both apply.
    #[inline]
    pub fn check_real(&self, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("{x} is not a finite number"));
        }
        self.check_range(x)
    }

    /// Refuses an Integer value the variable cannot take: outside its [min, max], or not an
    /// item of its enumeration.
    #[inline]
    pub fn check_integer(&self, x: i32) -> Result<(), String> {
        self.check_range(f64::from(x))?;
        if let Some(e) = self.enumeration {
            if x < 1 || x as usize > e.items.len() {
                return Err(format!("{x} is not an item of enumeration {}", e.type_name));
            }
        }
        Ok(())
    }

    #[inline]
    fn check_range(&self, x: f64) -> Result<(), String> {
        if self.min.is_some_and(|m| x < m) || self.max.is_some_and(|m| x > m) {
            return Err(self.out_of_range(x));
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn out_of_range(&self, x: f64) -> String {
        format!(
            "{x} is outside [{}, {}]",
            self.min.unwrap_or(f64::NEG_INFINITY),
            self.max.unwrap_or(f64::INFINITY)
        )
    }

    /// "Real", "Integer", "Boolean" or "String", for messages.
    pub fn type_name(&self) -> &'static str {
        self.family().name()
    }

    /// Which of the four FMI value families the variable belongs to.
    #[inline]
    pub fn family(&self) -> Family {
        match self.access {
            Access::Real { .. } => Family::Real,
            Access::Integer { .. } => Family::Integer,
            Access::Boolean { .. } => Family::Boolean,
            Access::String { .. } => Family::String,
        }
    }
}

/// The FMI 2.0 value families a get or set function serves (Enumerations are Integers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// fmi2GetReal and fmi2SetReal.
    Real,
    /// fmi2GetInteger and fmi2SetInteger (Enumerations too).
    Integer,
    /// fmi2GetBoolean and fmi2SetBoolean.
    Boolean,
    /// fmi2GetString and fmi2SetString.
    String,
}

impl Family {
    /// The XML element name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Real => "Real",
            Family::Integer => "Integer",
            Family::Boolean => "Boolean",
            Family::String => "String",
        }
    }
}

/// Starts variable declarations for models of type `M`; fixes `M` for closure inference.
pub struct Declare<M>(std::marker::PhantomData<M>);

impl<M> Default for Declare<M> {
    fn default() -> Self {
        Declare(std::marker::PhantomData)
    }
}

/// A declaration under construction; finished by [`Builder::rw`] or [`Builder::ro`].
pub struct Builder<M, T> {
    var: Variable<M>,
    start: Option<T>,
}

impl<M> Declare<M> {
    fn new_var<T>(
        &self,
        name: &'static str,
        description: &'static str,
        access: Access<M>,
    ) -> Builder<M, T> {
        Builder {
            var: Variable {
                name,
                description,
                causality: Causality::Local,
                variability: Variability::Continuous,
                initial: None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                depends_on: &[],
                enumeration: None,
                access,
            },
            start: None,
        }
    }

    /// A Real variable in `unit`; the description should say what it is and its sign.
    pub fn real(
        &self,
        name: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Builder<M, f64> {
        let mut b = self.new_var(
            name,
            description,
            Access::Real {
                start: None,
                get: |_| 0.0,
                set: None,
            },
        );
        b.var.unit = Some(unit);
        b
    }

    /// An Integer variable.
    pub fn integer(&self, name: &'static str, description: &'static str) -> Builder<M, i32> {
        let mut b = self.new_var(
            name,
            description,
            Access::Integer {
                start: None,
                get: |_| 0,
                set: None,
            },
        );
        b.var.variability = Variability::Discrete;
        b
    }

    /// An Enumeration variable (accessed as Integer) with its items, valued 1, 2, …
    pub fn enumeration(
        &self,
        name: &'static str,
        description: &'static str,
        e: Enumeration,
    ) -> Builder<M, i32> {
        let mut b = self.integer(name, description);
        b.var.enumeration = Some(e);
        b
    }

    /// A Boolean variable.
    pub fn boolean(&self, name: &'static str, description: &'static str) -> Builder<M, bool> {
        let mut b = self.new_var(
            name,
            description,
            Access::Boolean {
                start: None,
                get: |_| false,
                set: None,
            },
        );
        b.var.variability = Variability::Discrete;
        b
    }

    /// A String variable.
    pub fn string(
        &self,
        name: &'static str,
        description: &'static str,
    ) -> Builder<M, &'static str> {
        let mut b = self.new_var(
            name,
            description,
            Access::String {
                start: None,
                get: |_| "",
                set: None,
            },
        );
        b.var.variability = Variability::Discrete;
        b
    }
}

impl<M, T> Builder<M, T> {
    /// A parameter fixed after initialization, with its start value.
    pub fn parameter(mut self, start: T) -> Self {
        self.var.causality = Causality::Parameter;
        self.var.variability = Variability::Fixed;
        self.var.initial = Some(Initial::Exact);
        self.start = Some(start);
        self
    }

    /// An input with its start value (used until the importer sets one).
    pub fn input(mut self, start: T) -> Self {
        self.var.causality = Causality::Input;
        self.start = Some(start);
        self
    }

    /// An output, computed by the model (initial = calculated, no start).
    pub fn output(mut self) -> Self {
        self.var.causality = Causality::Output;
        self.var.initial = Some(Initial::Calculated);
        self
    }

    /// Inputs this output depends on directly (direct feedthrough); default none.
    pub fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.var.depends_on = inputs;
        self
    }

    /// Lower limit; values below are refused when set.
    pub fn min(mut self, v: f64) -> Self {
        self.var.min = Some(v);
        self
    }

    /// Upper limit; values above are refused when set.
    pub fn max(mut self, v: f64) -> Self {
        self.var.max = Some(v);
        self
    }

    /// The unit tools should display (e.g. "rpm" for "rad/s").
    pub fn display(mut self, unit: &'static str) -> Self {
        self.var.display_unit = Some(unit);
        self
    }
}

macro_rules! bind_copy {
    ($t:ty, $variant:ident) => {
        impl<M> Builder<M, $t> {
            /// A settable variable (input or parameter).
            pub fn rw(mut self, get: fn(&M) -> $t, set: fn(&mut M, $t)) -> Variable<M> {
                self.var.access = Access::$variant {
                    start: self.start,
                    get,
                    set: Some(set),
                };
                self.var
            }

            /// A read-only variable (output or local).
            pub fn ro(mut self, get: fn(&M) -> $t) -> Variable<M> {
                self.var.access = Access::$variant {
                    start: self.start,
                    get,
                    set: None,
                };
                self.var
            }
        }
    };
}
bind_copy!(f64, Real);
bind_copy!(i32, Integer);
bind_copy!(bool, Boolean);

impl<M> Builder<M, &'static str> {
    /// A settable String variable.
    pub fn rw(mut self, get: fn(&M) -> &str, set: fn(&mut M, &str)) -> Variable<M> {
        self.var.access = Access::String {
            start: self.start,
            get,
            set: Some(set),
        };
        self.var
    }

    /// A read-only String variable.
    pub fn ro(mut self, get: fn(&M) -> &str) -> Variable<M> {
        self.var.access = Access::String {
            start: self.start,
            get,
            set: None,
        };
        self.var
    }
}
