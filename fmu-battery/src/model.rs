//! Battery physics, free of FMI: a pack of identical modules in series.
//!
//! Terminal voltage `e = Voc(SOC) − Rb·i − v_p − v_i`, with two RC branches in series:
//! polarization (`R_p ∥ C_p`, slow) and incipient (`R_i ∥ C_i`, fast). The branch resistances
//! share the state-dependent part of ADVISOR's measured DC resistance, `R̃ = R(SOC) − Rb`, so
//! once the branches settle `e = Voc − R(SOC)·i` exactly as in the Rint data. The capacitances
//! and Rb are constant, as in the paper. Current `i` is positive when discharging.

use lookup::{DataError, DataFile, Table1D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One module's measured maps versus SOC (fraction): open-circuit voltage and resistances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModuleMaps {
    /// Open-circuit voltage per module [V].
    pub open_circuit_voltage: Table1D,
    /// DC resistance per module while discharging [Ω].
    pub discharge_resistance: Table1D,
    /// DC resistance per module while charging [Ω].
    pub charge_resistance: Table1D,
}

impl ModuleMaps {
    /// Reads a module file with columns `soc`, `open_circuit_voltage_V`,
    /// `discharge_resistance_ohm`, `charge_resistance_ohm`.
    pub fn read(path: &Path) -> Result<Self, DataError> {
        let f = DataFile::read(path)?;
        let soc = f.column("soc")?.to_vec();
        let table = |col: &str| -> Result<Table1D, DataError> {
            let y = f.column(col)?.to_vec();
            if y.iter().any(|&v| v <= 0.0) {
                return Err(f.table_error(format!("column \"{col}\" must be positive")));
            }
            Table1D::new(soc.clone(), y).map_err(|e| f.table_error(e))
        };
        let maps = ModuleMaps {
            open_circuit_voltage: table("open_circuit_voltage_V")?,
            discharge_resistance: table("discharge_resistance_ohm")?,
            charge_resistance: table("charge_resistance_ohm")?,
        };
        if soc.first() != Some(&0.0) || soc.last() != Some(&1.0) {
            return Err(f.table_error("the soc column must run from 0 to 1"));
        }
        Ok(maps)
    }

    /// The smallest resistance anywhere in the maps [Ω]: Rb must stay below it.
    fn min_resistance(&self) -> f64 {
        let all = self
            .discharge_resistance
            .y()
            .iter()
            .chain(self.charge_resistance.y());
        all.copied().fold(f64::INFINITY, f64::min)
    }
}

/// Pack parameters. Per-module values are scaled to the pack by the module count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatteryParams {
    /// Modules in series.
    pub modules: u32,
    /// Capacity [A·h].
    pub capacity_ah: f64,
    /// Fraction of charging current stored as charge.
    pub coulombic_efficiency: f64,
    /// Terminal ohmic resistance Rb per module [Ω].
    pub ohmic_resistance: f64,
    /// Share of R̃ = R(SOC) − Rb in the polarization branch (the rest is incipient).
    pub polarization_share: f64,
    /// Polarization capacitance Cp per module [F].
    pub polarization_capacitance: f64,
    /// Incipient capacitance Ci per module [F].
    pub incipient_capacitance: f64,
    /// Lowest terminal voltage per module allowed when discharging [V].
    pub min_module_voltage: f64,
    /// Highest terminal voltage per module allowed when charging [V].
    pub max_module_voltage: f64,
    /// SOC below which no discharge power is available.
    pub soc_min: f64,
    /// SOC above which no charge power is accepted.
    pub soc_max: f64,
    /// SOC band over which the available power tapers to zero at soc_min / soc_max.
    pub soc_taper: f64,
    /// Mass of one module [kg] (ADVISOR ESS_PB25: 11 kg).
    pub module_mass: f64,
}

impl Default for BatteryParams {
    /// 25 × Hawker Genesis 12 V 25 A·h (ADVISOR ESS_PB25) with the project's RC assumptions.
    fn default() -> Self {
        BatteryParams {
            modules: 25,
            capacity_ah: 25.0,
            coulombic_efficiency: 0.9,
            ohmic_resistance: 0.006,
            polarization_share: 0.7,
            polarization_capacitance: 12_000.0,
            incipient_capacitance: 1_000.0,
            min_module_voltage: 9.5,
            max_module_voltage: 16.5,
            soc_min: 0.3,
            soc_max: 0.9,
            soc_taper: 0.02,
            module_mass: 11.0,
        }
    }
}

/// Power the pack can deliver or accept at its terminals, both ≥ 0 [W].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PowerLimits {
    pub discharge: f64,
    pub charge: f64,
}

/// What limits a Rint pack's terminal power: its voltage window [V] and its SOC window with
/// the band the power tapers over at its ends [1]. The lead-acid pack and the lithium-ion unit
/// both limit themselves by this one rule, so they compare on equal terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RintLimits {
    pub v_min: f64,
    pub v_max: f64,
    pub soc_min: f64,
    pub soc_max: f64,
    pub soc_taper: f64,
}

impl RintLimits {
    /// Sustained power a pack of open-circuit voltage `voc` [V] and resistances `r_discharge`,
    /// `r_charge` [Ω] can deliver and accept at its terminals at `soc` [W]: on discharge the
    /// better of matched load (e = Voc/2) and the current that pulls e to `v_min`; on charge the
    /// current that lifts e to `v_max`; both tapering to zero at the SOC window's ends.
    pub fn power(&self, voc: f64, r_discharge: f64, r_charge: f64, soc: f64) -> PowerLimits {
        let (v_min, v_max) = (self.v_min, self.v_max);
        let discharge = if voc <= v_min {
            0.0
        } else if 0.5 * voc >= v_min {
            voc * voc / (4.0 * r_discharge)
        } else {
            v_min * (voc - v_min) / r_discharge
        };
        let charge = if voc >= v_max {
            0.0
        } else {
            v_max * (v_max - voc) / r_charge
        };
        let taper = |distance: f64| (distance / self.soc_taper).clamp(0.0, 1.0);
        PowerLimits {
            discharge: discharge * taper(soc - self.soc_min),
            charge: charge * taper(self.soc_max - soc),
        }
    }
}

/// The current that draws terminal power `power` [W] from a Rint pack of open-circuit voltage
/// `voc` [V] and resistance `r` [Ω] in steady state, `None` if it cannot deliver it [A].
pub fn rint_current(voc: f64, r: f64, power: f64) -> Option<f64> {
    let disc = voc * voc - 4.0 * r * power;
    (disc >= 0.0).then(|| (voc - disc.sqrt()) / (2.0 * r))
}

/// The pack and its three states: SOC and the two branch voltages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Battery {
    params: BatteryParams,
    /// The module's maps, shared (read-only) with snapshots and copies.
    maps: fmi_export::Shared<ModuleMaps>,
    soc: f64,
    /// Polarization branch voltage [V], positive while discharging.
    v_polarization: f64,
    /// Incipient branch voltage [V].
    v_incipient: f64,
}

/// The largest SOC change one exact sub-step may span, so resistances frozen over a sub-step
/// stay accurate for any communication step.
const MAX_SOC_PER_SUBSTEP: f64 = 0.001;

impl Battery {
    /// A pack at rest (branches discharged) at `soc`.
    pub fn new(
        params: BatteryParams,
        maps: impl Into<fmi_export::Shared<ModuleMaps>>,
        soc: f64,
    ) -> Result<Self, String> {
        let maps = maps.into();
        let p = &params;
        let positive = [
            ("capacity_ah", p.capacity_ah),
            ("polarization_capacitance", p.polarization_capacitance),
            ("incipient_capacitance", p.incipient_capacitance),
            ("min_module_voltage", p.min_module_voltage),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| v.is_nan() || *v <= 0.0) {
            return Err(format!("{name} = {v} must be positive"));
        }
        if p.modules == 0 {
            return Err("the pack needs at least one module".into());
        }
        if !(p.coulombic_efficiency > 0.0 && p.coulombic_efficiency <= 1.0) {
            return Err(format!(
                "coulombic_efficiency = {} must be in (0, 1]",
                p.coulombic_efficiency
            ));
        }
        if !(0.0..1.0).contains(&p.polarization_share) {
            return Err(format!(
                "polarization_share = {} must be in [0, 1)",
                p.polarization_share
            ));
        }
        let r_min = maps.min_resistance();
        if !(0.0 <= p.ohmic_resistance && p.ohmic_resistance < r_min) {
            return Err(format!(
                "ohmic_resistance = {} Ω must lie in [0, {r_min}) Ω, below every resistance of the module map",
                p.ohmic_resistance
            ));
        }
        if !(0.0 <= p.soc_min && p.soc_min < p.soc_max && p.soc_max <= 1.0) {
            return Err(format!(
                "need 0 ≤ soc_min ({}) < soc_max ({}) ≤ 1",
                p.soc_min, p.soc_max
            ));
        }
        if p.min_module_voltage.is_nan() || p.min_module_voltage >= p.max_module_voltage {
            return Err("min_module_voltage must be below max_module_voltage".into());
        }
        if !(0.0..=1.0).contains(&soc) {
            return Err(format!("initial SOC {soc} is outside [0, 1]"));
        }
        Ok(Battery {
            params,
            maps,
            soc,
            v_polarization: 0.0,
            v_incipient: 0.0,
        })
    }

    fn n(&self) -> f64 {
        self.params.modules as f64
    }

    /// The same pack at rest at another SOC, for quasi-static evaluations.
    pub fn with_soc(&self, soc: f64) -> Battery {
        Battery {
            soc: soc.clamp(0.0, 1.0),
            v_polarization: 0.0,
            v_incipient: 0.0,
            ..self.clone()
        }
    }

    /// The pack's mass: modules × module mass [kg].
    pub fn mass(&self) -> f64 {
        f64::from(self.params.modules) * self.params.module_mass
    }

    /// Whether the pack's state is one its step can go on from: an SOC within 0–1 and finite
    /// branch voltages.
    pub fn check_state(&self) -> Result<(), String> {
        fmi_export::finite_state(&[
            ("polarization voltage [V]", self.v_polarization),
            ("incipient voltage [V]", self.v_incipient),
        ])?;
        if !(0.0..=1.0).contains(&self.soc) {
            return Err(format!("its SOC {} is outside 0-1", self.soc));
        }
        Ok(())
    }

    /// State of charge (fraction).
    pub fn soc(&self) -> f64 {
        self.soc
    }

    /// Polarization and incipient branch voltages [V].
    pub fn branch_voltages(&self) -> (f64, f64) {
        (self.v_polarization, self.v_incipient)
    }

    /// The parameters the pack was built with.
    pub fn params(&self) -> &BatteryParams {
        &self.params
    }

    /// Pack open-circuit voltage at the present SOC [V].
    pub fn open_circuit_voltage(&self) -> f64 {
        self.n() * self.maps.open_circuit_voltage.eval(self.soc)
    }

    /// Pack DC resistance for a current of this sign at the present SOC [Ω].
    pub fn resistance(&self, current: f64) -> f64 {
        let table = if current >= 0.0 {
            &self.maps.discharge_resistance
        } else {
            &self.maps.charge_resistance
        };
        self.n() * table.eval(self.soc)
    }

    /// The mean resistance a constant current of this sign sees over `dt` [s] from relaxed
    /// branches [Ω]: Rb, plus each branch's R·(1 − τ/dt·(1 − e^(−dt/τ))), the mean of its
    /// voltage as it charges towards R·i with time constant τ = R·C. For a quasi-static model
    /// whose stages are short beside the polarization's τ (the DP's 1 s stages against its
    /// ~60 s): the DC resistance [`Self::resistance`] is what the pack shows once the branches
    /// settle, which a current that changes every few seconds never lets them do.
    pub fn stage_resistance(&self, discharging: bool, dt: f64) -> f64 {
        let mean = |(r, c): (f64, f64)| {
            let tau = r * c;
            if tau <= 0.0 {
                return r;
            }
            let x = dt / tau;
            r * (1.0 - (-x).exp_m1().abs() / x)
        };
        let [polarization, incipient] = self.branches(discharging);
        self.ohmic_resistance() + mean(polarization) + mean(incipient)
    }

    /// Pack terminal ohmic resistance Rb [Ω].
    pub fn ohmic_resistance(&self) -> f64 {
        self.n() * self.params.ohmic_resistance
    }

    /// (R, C) of the polarization and incipient branches for a process of this direction.
    pub fn branches(&self, discharging: bool) -> [(f64, f64); 2] {
        let r_tilde =
            self.resistance(if discharging { 1.0 } else { -1.0 }) - self.ohmic_resistance();
        let share = self.params.polarization_share;
        [
            (
                share * r_tilde,
                self.params.polarization_capacitance / self.n(),
            ),
            (
                (1.0 - share) * r_tilde,
                self.params.incipient_capacitance / self.n(),
            ),
        ]
    }

    /// Terminal voltage while `current` flows [V].
    pub fn terminal_voltage(&self, current: f64) -> f64 {
        self.open_circuit_voltage()
            - self.ohmic_resistance() * current
            - self.v_polarization
            - self.v_incipient
    }

    /// Power dissipated inside the pack while `current` flows [W].
    pub fn loss_power(&self, current: f64) -> f64 {
        let [(rp, _), (ri, _)] = self.branches(self.direction(current));
        let branch = |v: f64, r: f64| if r > 0.0 { v * v / r } else { 0.0 };
        self.ohmic_resistance() * current * current
            + branch(self.v_polarization, rp)
            + branch(self.v_incipient, ri)
    }

    /// The direction a branch relaxes in: that of the current, or at rest that of its charge.
    fn direction(&self, current: f64) -> bool {
        if current != 0.0 {
            current > 0.0
        } else {
            self.v_polarization + self.v_incipient >= 0.0
        }
    }

    /// Power drawn from the chemistry, Voc times the current that changes the SOC [W]
    /// (on charge only the coulombic share is stored).
    pub fn chemical_power(&self, current: f64) -> f64 {
        let stored = if current < 0.0 {
            self.params.coulombic_efficiency * current
        } else {
            current
        };
        self.open_circuit_voltage() * stored
    }

    /// Power lost to the coulombic inefficiency of charging (side reactions) [W], ≥ 0.
    pub fn coulombic_loss_power(&self, current: f64) -> f64 {
        if current < 0.0 {
            self.open_circuit_voltage() * (1.0 - self.params.coulombic_efficiency) * -current
        } else {
            0.0
        }
    }

    /// dSOC/dt for this current [1/s]: charge is stored at the coulombic efficiency.
    pub fn soc_rate(&self, current: f64) -> f64 {
        let stored = if current < 0.0 {
            self.params.coulombic_efficiency * current
        } else {
            current
        };
        -stored / (3600.0 * self.params.capacity_ah)
    }

    /// Advances `dt` seconds with `current` held. Each RC branch is integrated exactly for
    /// the held current; the resistances follow SOC in sub-steps of at most 0.001 SOC.
    /// Returns true if SOC had to be held at 0 or 1 (the pack was driven past empty or full).
    pub fn step(&mut self, current: f64, dt: f64) -> bool {
        let rate = self.soc_rate(current);
        // A step that sweeps the SOC range twice saturates whatever the sub-steps; more would
        // change nothing but the time (and a huge rate or step would never finish).
        let substeps = ((rate * dt).abs() / MAX_SOC_PER_SUBSTEP)
            .ceil()
            .clamp(1.0, 2.0 / MAX_SOC_PER_SUBSTEP);
        let h = dt / substeps;
        let mut saturated = false;
        for _ in 0..substeps as usize {
            let [(rp, cp), (ri, ci)] = self.branches(self.direction(current));
            let relax = |v: f64, r: f64, c: f64| {
                let target = current * r;
                target + (v - target) * (-h / (r * c)).exp()
            };
            self.v_polarization = relax(self.v_polarization, rp, cp);
            self.v_incipient = relax(self.v_incipient, ri, ci);
            let soc = self.soc + rate * h;
            saturated |= !(0.0..=1.0).contains(&soc);
            self.soc = soc.clamp(0.0, 1.0);
        }
        saturated
    }

    /// Sustained power the pack can deliver and accept at its terminals [W], within the
    /// module voltage limits and tapering to zero at the SOC limits. Uses the DC resistance:
    /// what the pack holds once the branches settle, conservative for the instant.
    pub fn power_limits(&self) -> PowerLimits {
        let p = &self.params;
        let limits = RintLimits {
            v_min: self.n() * p.min_module_voltage,
            v_max: self.n() * p.max_module_voltage,
            soc_min: p.soc_min,
            soc_max: p.soc_max,
            soc_taper: p.soc_taper,
        };
        limits.power(
            self.open_circuit_voltage(),
            self.resistance(1.0),
            self.resistance(-1.0),
            self.soc,
        )
    }

    /// The current that draws terminal power `power` in steady state (branches settled),
    /// `None` if the pack cannot deliver it [A]. For quasi-static use (dynamic programming).
    pub fn current_for_power(&self, power: f64) -> Option<f64> {
        rint_current(self.open_circuit_voltage(), self.resistance(power), power)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn maps() -> ModuleMaps {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/battery_module_pb25.csv");
        ModuleMaps::read(&path).unwrap()
    }

    fn pack(soc: f64) -> Battery {
        Battery::new(BatteryParams::default(), maps(), soc).unwrap()
    }

    #[test]
    fn a_pack_state_outside_its_range_is_refused() {
        let mut b = pack(0.6);
        assert_eq!(b.check_state(), Ok(()));
        b.soc = 1.2;
        assert!(b
            .check_state()
            .unwrap_err()
            .contains("SOC 1.2 is outside 0-1"));
        b.soc = 0.6;
        b.v_incipient = f64::NAN;
        assert!(b
            .check_state()
            .unwrap_err()
            .contains("incipient voltage [V] is NaN"));
    }

    #[test]
    fn pack_values_scale_the_module_by_25() {
        let b = pack(0.6);
        assert_relative_eq!(b.open_circuit_voltage(), 25.0 * 12.48, epsilon = 1e-9);
        assert_relative_eq!(b.resistance(10.0), 25.0 * 0.0131, epsilon = 1e-12);
        assert_relative_eq!(b.resistance(-10.0), 25.0 * 0.0231, epsilon = 1e-12);
    }

    /// The PB25 open-circuit voltage with constant resistances, so the settled voltage is exact.
    fn flat_maps() -> ModuleMaps {
        let m = maps();
        let soc = m.open_circuit_voltage.x().to_vec();
        let flat = |r: f64| Table1D::new(soc.clone(), vec![r; soc.len()]).unwrap();
        ModuleMaps {
            discharge_resistance: flat(0.0131),
            charge_resistance: flat(0.0231),
            ..m
        }
    }

    #[test]
    fn constant_current_drains_soc_linearly_and_settles_to_the_rint_voltage() {
        let mut b = Battery::new(BatteryParams::default(), flat_maps(), 0.7).unwrap();
        let i = 10.0;
        for _ in 0..1200 {
            b.step(i, 1.0);
        }
        assert_relative_eq!(b.soc(), 0.7 - i * 1200.0 / (3600.0 * 25.0), epsilon = 1e-12);
        // After 20 polarization time constants the branches carry i·R̃ exactly.
        let rint = b.open_circuit_voltage() - b.resistance(i) * i;
        assert_relative_eq!(b.terminal_voltage(i), rint, epsilon = 1e-6);
    }

    #[test]
    fn on_the_measured_map_the_branches_lag_a_rising_resistance() {
        let mut b = pack(0.7);
        let i = 10.0;
        for _ in 0..1200 {
            b.step(i, 1.0);
        }
        let rint = b.open_circuit_voltage() - b.resistance(i) * i;
        // R(SOC) rises as SOC falls; the polarization branch trails it by about τ_p·i·dR_p/dt.
        let [(rp, cp), _] = b.branches(true);
        let drp_dt = 0.7 * 25.0 * (0.0151 - 0.0131) / 0.1 * i / (3600.0 * 25.0);
        let lag = rp * cp * i * drp_dt;
        let v = b.terminal_voltage(i);
        assert!(
            v > rint && v - rint < 1.2 * lag,
            "v - rint = {}, lag bound {lag}",
            v - rint
        );
    }

    #[test]
    fn a_stage_sees_the_mean_drop_of_a_pulse_from_relaxed_branches() {
        let b = Battery::new(BatteryParams::default(), flat_maps(), 0.7).unwrap();
        for (i, dt) in [(60.0, 1.0), (-60.0, 1.0), (60.0, 10.0)] {
            // The pulse itself, in fine steps: the mean drop below the open-circuit voltage
            // over i.
            let mut pulse = b.clone();
            let n = 10_000;
            let drop: f64 = (0..n)
                .map(|_| {
                    pulse.step(i, dt / n as f64);
                    pulse.open_circuit_voltage() - pulse.terminal_voltage(i)
                })
                .sum::<f64>()
                / n as f64;
            let r = b.stage_resistance(i > 0.0, dt);
            assert_relative_eq!(drop / i, r, max_relative = 2e-4);
            assert!(b.ohmic_resistance() < r && r < b.resistance(i), "{r}");
        }
        // A stage long beside the polarization settles to the DC resistance; a short one
        // sees Rb.
        assert_relative_eq!(
            b.stage_resistance(true, 1e7),
            b.resistance(1.0),
            max_relative = 1e-4
        );
        assert_relative_eq!(
            b.stage_resistance(true, 1e-7),
            b.ohmic_resistance(),
            max_relative = 1e-4
        );
    }

    #[test]
    fn charge_is_stored_at_the_coulombic_efficiency() {
        let mut b = pack(0.5);
        b.step(-90.0, 100.0);
        assert_relative_eq!(
            b.soc(),
            0.5 + 0.9 * 90.0 * 100.0 / (3600.0 * 25.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn one_big_step_equals_many_small_ones() {
        let (mut a, mut b) = (pack(0.7), pack(0.7));
        a.step(80.0, 30.0);
        for _ in 0..3000 {
            b.step(80.0, 0.01);
        }
        assert_relative_eq!(a.soc(), b.soc(), epsilon = 1e-12);
        assert_relative_eq!(
            a.terminal_voltage(80.0),
            b.terminal_voltage(80.0),
            max_relative = 2e-5
        );
    }

    #[test]
    fn relaxation_follows_the_two_time_constants() {
        let mut b = pack(0.6);
        b.step(-60.0, 5.0);
        let (vp0, vi0) = b.branch_voltages();
        assert!(
            vp0 < 0.0 && vi0 < 0.0,
            "charging builds negative branch voltages"
        );
        let [(rp, cp), (ri, ci)] = b.branches(false);
        b.step(0.0, 3.0);
        let (vp, vi) = b.branch_voltages();
        assert_relative_eq!(vp, vp0 * (-3.0 / (rp * cp)).exp(), max_relative = 1e-12);
        assert_relative_eq!(vi, vi0 * (-3.0 / (ri * ci)).exp(), max_relative = 1e-12);
    }

    #[test]
    fn power_limits_respect_voltage_and_soc_bounds() {
        let b = pack(0.6);
        let lim = b.power_limits();
        let voc = b.open_circuit_voltage();
        let v_min = 25.0 * 9.5;
        assert_relative_eq!(
            lim.discharge,
            v_min * (voc - v_min) / b.resistance(1.0),
            max_relative = 1e-12
        );
        let i = b.current_for_power(lim.discharge).unwrap();
        assert_relative_eq!(voc - b.resistance(i) * i, v_min, epsilon = 1e-6);
        assert!(
            b.current_for_power(lim.discharge * 1.2).is_some(),
            "past v_min is still physical"
        );
        assert!(b
            .current_for_power(voc * voc / (4.0 * b.resistance(1.0)) * 1.01)
            .is_none());
        assert_eq!(pack(0.3).power_limits().discharge, 0.0);
        assert_eq!(pack(0.9).power_limits().charge, 0.0);
        assert_relative_eq!(
            pack(0.31).power_limits().discharge,
            0.5 * pack(0.31).power_limits_untapered().0,
            max_relative = 1e-9
        );
    }

    impl Battery {
        fn power_limits_untapered(&self) -> (f64, f64) {
            let mut p = self.clone();
            p.params.soc_taper = 1e-12;
            let l = p.power_limits();
            (l.discharge, l.charge)
        }
    }

    #[test]
    fn refuses_unphysical_parameters() {
        let bad = BatteryParams {
            ohmic_resistance: 0.02,
            ..Default::default()
        };
        let e = Battery::new(bad, maps(), 0.5).unwrap_err();
        assert!(e.contains("ohmic_resistance"), "{e}");
        let bad = BatteryParams {
            modules: 0,
            ..Default::default()
        };
        assert!(Battery::new(bad, maps(), 0.5).is_err());
        assert!(Battery::new(BatteryParams::default(), maps(), 1.5).is_err());
    }
}
