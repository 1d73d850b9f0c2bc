//! The battery the DP plans on: the Rust model of the unit the truck drives, whichever of the
//! project's packs it is (the lead-acid pack, or the lithium-ion unit swapped in). Another
//! tool's battery has no model here, and the DP refuses it rather than plan on another pack.

use fmu_battery::Battery;
use fmu_li_ion::LiIon;

/// How long a pack current of one sign lasts, as the branches of the lead-acid pack see it
/// [s]: a stage's current is part of a run of like currents (a stretch of motoring, of
/// charging), so its branches are neither relaxed at each 1 s stage (Rb and a little of the
/// rest: 25–35 % below the truck's losses) nor settled (the DC resistance: twice the truck's).
/// Fitted on the six FMUs' rule-based and ECMS runs over HWFET and UDDS HDV, never FUDS: the
/// pack's resistive losses over the runs' own 1 s mean currents match the truck's at 9.4–22.7 s
/// (docs/assumptions.md).
pub const CURRENT_PERSISTENCE: f64 = 15.0;

/// One of the project's battery models, with the parameters the truck gave its unit.
#[derive(Debug, Clone)]
pub enum PlannedPack {
    LeadAcid(Battery),
    /// Planned at its initial temperature: the DP has no thermal state (docs/assumptions.md).
    LiIon(Box<LiIon>),
}

/// The pack at one SOC as a DP stage uses it [V, Ω, W].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackAt {
    pub voc: f64,
    pub r_discharge: f64,
    pub r_charge: f64,
    pub max_discharge: f64,
    pub max_charge: f64,
}

impl PlannedPack {
    /// The pack's usable SOC range, its own `soc_min` and `soc_max` [1]: where its power
    /// limits taper to zero.
    pub fn soc_limits(&self) -> (f64, f64) {
        match self {
            PlannedPack::LeadAcid(b) => (b.params().soc_min, b.params().soc_max),
            PlannedPack::LiIon(p) => (p.params().soc_min, p.params().soc_max),
        }
    }

    /// The pack at `soc` as a stage sees it: the mean resistance of a current held for
    /// [`CURRENT_PERSISTENCE`] from relaxed branches ([`Battery::stage_resistance`]), the
    /// power limits the pack reports (its sustained ones).
    pub fn at(&self, soc: f64) -> PackAt {
        let dt = CURRENT_PERSISTENCE;
        match self {
            PlannedPack::LeadAcid(b) => {
                let b = b.with_soc(soc);
                let lim = b.power_limits();
                PackAt {
                    voc: b.open_circuit_voltage(),
                    r_discharge: b.stage_resistance(true, dt),
                    r_charge: b.stage_resistance(false, dt),
                    max_discharge: lim.discharge,
                    max_charge: lim.charge,
                }
            }
            PlannedPack::LiIon(p) => {
                let p = p.with_soc(soc);
                let lim = p.power_limits();
                PackAt {
                    voc: p.open_circuit_voltage(),
                    r_discharge: p.resistance(1.0),
                    r_charge: p.resistance(-1.0),
                    max_discharge: lim.discharge,
                    max_charge: lim.charge,
                }
            }
        }
    }

    /// The pack's open-circuit voltage at `soc` [V].
    pub fn open_circuit_voltage(&self, soc: f64) -> f64 {
        match self {
            PlannedPack::LeadAcid(b) => b.with_soc(soc).open_circuit_voltage(),
            PlannedPack::LiIon(p) => p.with_soc(soc).open_circuit_voltage(),
        }
    }

    /// The pack's capacity [A·h].
    pub fn capacity_ah(&self) -> f64 {
        match self {
            PlannedPack::LeadAcid(b) => b.params().capacity_ah,
            PlannedPack::LiIon(p) => p.capacity_ah(),
        }
    }

    /// The fraction of a charging current stored [1].
    pub fn coulombic_efficiency(&self) -> f64 {
        match self {
            PlannedPack::LeadAcid(b) => b.params().coulombic_efficiency,
            PlannedPack::LiIon(p) => p.coulombic_efficiency(),
        }
    }
}
