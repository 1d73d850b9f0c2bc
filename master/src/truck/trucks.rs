//! The paper's two trucks and the power managers a hybrid runs, as the command line, the JSON
//! summaries and the controller FMU name them.

use serde::{Deserialize, Serialize};

/// Which truck.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Truck {
    Conventional,
    Hybrid,
}

impl Truck {
    /// The strategy the paper runs this truck with: conventional, or the rules for the hybrid.
    pub fn paper_strategy(self) -> Strategy {
        match self {
            Truck::Conventional => Strategy::Conventional,
            Truck::Hybrid => Strategy::RuleBased,
        }
    }

    /// The truck's name as the command line spells it.
    pub fn name(self) -> String {
        spelling(&self)
    }
}

/// A value's name as the command line spells it (clap's, the one list of spellings).
fn spelling(value: &impl clap::ValueEnum) -> String {
    value
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

/// The value of `T` that `text` names, as the command line takes it (aliases included), or an
/// error listing the choices.
pub fn parse_choice<T: clap::ValueEnum>(what: &str, text: &str) -> Result<T, String> {
    T::from_str(text, false).map_err(|_| {
        let choices: Vec<String> = T::value_variants().iter().map(spelling).collect();
        format!("{what} \"{text}\": choose one of {}", choices.join(", "))
    })
}

/// Which power management.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    Conventional,
    #[value(alias = "rule_based")]
    #[serde(alias = "rule-based")]
    RuleBased,
    /// Replays a dynamic-programming policy (controller.dp_policy_file).
    Dp,
    /// Adaptive ECMS: the split of least fuel + equivalence factor × electrical power, the
    /// factor adapted on the SOC error (beyond the paper).
    Ecms,
    /// Rules fitted to the DP's decisions (`hevesim learn`; beyond the paper).
    Learned,
}

impl Strategy {
    /// The strategy's name as the command line spells it.
    pub fn name(self) -> String {
        spelling(&self)
    }

    /// The controller's strategy this one selects: the controller FMU's `strategy` parameter
    /// is its value.
    pub fn controller(self) -> fmu_controller::Strategy {
        use fmu_controller::Strategy as C;
        match self {
            Strategy::Conventional => C::Conventional,
            Strategy::RuleBased => C::RuleBased,
            Strategy::Dp => C::DpPolicy,
            Strategy::Ecms => C::Ecms,
            Strategy::Learned => C::Learned,
        }
    }
}
