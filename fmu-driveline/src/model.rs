//! Driveline physics, free of FMI.
//!
//! States `x = [ω_t, ω_o, θ_p, ω_d, θ_s]`: turbine speed, transmission-output node speed (with
//! the motor rotor reflected through its coupling), propshaft twist, pinion speed, driveshaft
//! twist (both driveshafts as one axle). In gear the turbine turns with the output
//! (`ω_t = i_g·ω_o`); in neutral or during a shift it is free and no torque crosses the gearbox.
//! A shift ends by locking the turbine to the new ratio, conserving angular momentum; the
//! kinetic energy that costs is the clutch loss of the shift.
//!
//! Every torque flow is evaluated once per state in [`Driveline::flows`], and the power lost in
//! each element comes from the same torques and speeds, so the power balance closes exactly in
//! steady state. Mesh efficiencies (gearbox, motor coupling, differential) apply in the
//! direction the torque drives, not the direction power flows: both branches meet at zero
//! torque, so the torque stays continuous through zero speed under load (a stalled truck), where
//! a power-direction rule would chatter. The two differ only while a shaft turns backwards.

use crate::gearbox::GearboxParams;
use crate::torque_converter::TorqueConverter;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

type State = SVector<f64, 5>;

/// Speed below which constant (Coulomb-like) losses fade out linearly in tanh [rad/s].
const COULOMB_SPEED: f64 = 1.0;

/// Driveline parameters (paper Table 2 where it gives them; the rest are assumptions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrivelineParams {
    pub gearbox: GearboxParams,
    /// Transmission fluid charging pump, driven with the converter pump at engine speed [N·m].
    pub charging_pump_torque: f64,
    /// Turbine and transmission input inertia [kg·m²].
    pub turbine_inertia: f64,
    /// Transmission output and front half of the propshaft [kg·m²].
    pub output_inertia: f64,
    /// Motor rotor inertia; 0 without a motor [kg·m²].
    pub motor_inertia: f64,
    /// Motor speed over transmission output speed.
    pub motor_ratio: f64,
    /// Efficiency of the motor coupling, in the direction power flows.
    pub motor_coupling_efficiency: f64,
    /// Propshaft torsional stiffness [N·m/rad].
    pub propshaft_stiffness: f64,
    /// Propshaft torsional damping [N·m·s/rad].
    pub propshaft_damping: f64,
    /// Pinion, rear half of the propshaft and differential reflected to the pinion [kg·m²].
    pub pinion_inertia: f64,
    pub differential_ratio: f64,
    /// Differential efficiency, in the direction power flows.
    pub differential_efficiency: f64,
    /// Axle churning R0, a constant drag at the axle [N·m].
    pub axle_churn_constant: f64,
    /// Axle churning R1, viscous at the axle [N·m·s/rad].
    pub axle_churn_linear: f64,
    /// Both driveshafts together, torsional stiffness at the axle [N·m/rad].
    pub driveshaft_stiffness: f64,
    /// Both driveshafts together, torsional damping at the axle [N·m·s/rad].
    pub driveshaft_damping: f64,
}

impl Default for DrivelineParams {
    fn default() -> Self {
        DrivelineParams {
            gearbox: GearboxParams::default(),
            charging_pump_torque: 6.12,
            turbine_inertia: 0.068,
            output_inertia: 0.05,
            motor_inertia: 0.0507,
            motor_ratio: 3.5,
            motor_coupling_efficiency: 0.98,
            propshaft_stiffness: 15_000.0,
            propshaft_damping: 20.0,
            pinion_inertia: 0.1,
            differential_ratio: 3.21,
            differential_efficiency: 0.96,
            axle_churn_constant: 8.34,
            axle_churn_linear: 0.04087,
            driveshaft_stiffness: 30_000.0,
            driveshaft_damping: 300.0,
        }
    }
}

/// Inputs held over a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DrivelineInputs {
    /// Engine (converter pump) speed [rad/s].
    pub engine_speed: f64,
    /// Motor shaft torque, positive propelling [N·m].
    pub motor_torque: f64,
    /// Driven-wheel speed [rad/s].
    pub wheel_speed: f64,
    /// Gear asked for: 0 neutral, 1–4.
    pub gear_command: u8,
}

/// The gearbox's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shift {
    Engaged(u8),
    Neutral,
    /// Torque interrupted while shifting into `to`, for `remaining` more seconds.
    Shifting {
        to: u8,
        remaining: f64,
    },
}

/// Power lost in each element [W], all ≥ 0 in normal operation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Losses {
    pub torque_converter: f64,
    /// Gear mesh (efficiency) losses.
    pub gearbox: f64,
    /// Transmission churning (R1x, R2x).
    pub churning: f64,
    pub charging_pump: f64,
    pub coupling: f64,
    pub differential: f64,
    /// Axle churning (R0, R1).
    pub axle_churning: f64,
    /// Shaft damping.
    pub damping: f64,
}

impl Losses {
    /// Sum of all losses [W].
    pub fn total(&self) -> f64 {
        self.torque_converter
            + self.gearbox
            + self.churning
            + self.charging_pump
            + self.coupling
            + self.differential
            + self.axle_churning
            + self.damping
    }
}

/// Torques and powers at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Flows {
    /// Converter pump torque on the engine [N·m].
    pub pump_torque: f64,
    /// Whole load on the engine: pump torque plus charging pump [N·m].
    pub engine_load: f64,
    pub turbine_torque: f64,
    pub propshaft_torque: f64,
    /// Torque of both driveshafts on the wheels [N·m].
    pub axle_torque: f64,
    pub turbine_speed: f64,
    pub losses: Losses,
    /// Power from the engine into the driveline [W].
    pub engine_power: f64,
    /// Power from the motor shaft into the driveline [W].
    pub motor_power: f64,
    /// Power out to the wheels [W].
    pub axle_power: f64,
}

/// The driveline and its states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Driveline {
    params: DrivelineParams,
    tc: TorqueConverter,
    x: State,
    shift: Shift,
    shift_loss_energy: f64,
    /// The factorized step, kept while the gear state holds (see [`JACOBIAN_AGE`]).
    #[serde(default)]
    stepper: ode::CachedStepper<5>,
    /// The gear state the stepper was built for.
    #[serde(default)]
    stepper_gear: Option<u8>,
}

/// Longest use of one Jacobian [s]: the shafts' stiff part is linear and constant per gear;
/// the converter and losses change slowly.
const JACOBIAN_AGE: f64 = 0.1;

/// Internal step: resolves the shaft modes (≈ 150–200 rad/s, ω·h ≤ 0.4) and the shift timing
/// to 2 ms; 1 ms changes the hybrid's FUDS fuel by 0.03 %.
const MAX_SUBSTEP: f64 = 2e-3;

impl Driveline {
    /// A driveline at rest relative to the wheels (no twist), in `gear` (0 = neutral).
    pub fn new(
        params: DrivelineParams,
        tc: TorqueConverter,
        wheel_speed: f64,
        gear: u8,
    ) -> Result<Self, String> {
        let p = &params;
        let positive = [
            ("turbine_inertia", p.turbine_inertia),
            ("output_inertia", p.output_inertia),
            ("pinion_inertia", p.pinion_inertia),
            ("motor_ratio", p.motor_ratio),
            ("propshaft_stiffness", p.propshaft_stiffness),
            ("driveshaft_stiffness", p.driveshaft_stiffness),
            ("differential_ratio", p.differential_ratio),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| v.is_nan() || *v <= 0.0) {
            return Err(format!("{name} = {v} must be positive"));
        }
        let efficiencies = [
            p.gearbox.efficiency.as_slice(),
            &[p.motor_coupling_efficiency, p.differential_efficiency],
        ]
        .concat();
        if efficiencies.iter().any(|&e| !(e > 0.0 && e <= 1.0)) {
            return Err("efficiencies must lie in (0, 1]".into());
        }
        if p.gearbox.ratios.iter().any(|&r| r.is_nan() || r <= 0.0) {
            return Err("gear ratios must be positive".into());
        }
        if gear > 4 {
            return Err(format!("gear {gear} does not exist (0 neutral, 1-4)"));
        }
        let w_d = p.differential_ratio * wheel_speed;
        let shift = if gear == 0 {
            Shift::Neutral
        } else {
            Shift::Engaged(gear)
        };
        let w_t = if gear == 0 {
            0.0
        } else {
            p.gearbox.ratio(gear) * w_d
        };
        let x = State::from([w_t, w_d, 0.0, w_d, 0.0]);
        Ok(Driveline {
            params,
            tc,
            x,
            shift,
            shift_loss_energy: 0.0,
            stepper: Default::default(),
            stepper_gear: None,
        })
    }

    /// The gear that transmits torque now (0 in neutral and during a shift).
    pub fn gear(&self) -> u8 {
        match self.shift {
            Shift::Engaged(g) => g,
            _ => 0,
        }
    }

    /// The gearbox state.
    pub fn shift(&self) -> Shift {
        self.shift
    }

    /// The parameters.
    pub fn params(&self) -> &DrivelineParams {
        &self.params
    }

    /// The torque converter.
    pub fn torque_converter(&self) -> &TorqueConverter {
        &self.tc
    }

    /// Transmission output speed [rad/s].
    pub fn output_speed(&self) -> f64 {
        self.x[1]
    }

    /// Motor shaft speed [rad/s].
    pub fn motor_speed(&self) -> f64 {
        self.params.motor_ratio * self.x[1]
    }

    /// Propshaft and driveshaft twists [rad].
    pub fn twists(&self) -> (f64, f64) {
        (self.x[2], self.x[4])
    }

    /// Kinetic energy dissipated by shift clutches since the start [J].
    pub fn shift_loss_energy(&self) -> f64 {
        self.shift_loss_energy
    }

    fn output_node_inertia(&self) -> f64 {
        let p = &self.params;
        p.output_inertia + p.motor_inertia * p.motor_ratio * p.motor_ratio
    }

    /// Kinetic energy of the rotating parts and strain energy of the shafts [J].
    pub fn stored_energy(&self) -> f64 {
        let p = &self.params;
        let x = &self.x;
        0.5 * (p.turbine_inertia * x[0] * x[0]
            + self.output_node_inertia() * x[1] * x[1]
            + p.pinion_inertia * x[3] * x[3]
            + p.propshaft_stiffness * x[2] * x[2]
            + p.driveshaft_stiffness * x[4] * x[4])
    }

    /// Torques, powers and losses at state `x` with gear `engaged` (None = free turbine),
    /// and the state derivative.
    fn evaluate(&self, x: &State, engaged: Option<u8>, u: &DrivelineInputs) -> (State, Flows) {
        let p = &self.params;
        let gb = &p.gearbox;
        let w_e = u.engine_speed.max(0.0);
        let w_o = x[1];
        let w_t = engaged.map_or(x[0], |g| gb.ratio(g) * w_o);
        let (t_pump, t_turb) = self.tc.torques(w_e, w_t);
        let t_charging = p.charging_pump_torque * (w_e / COULOMB_SPEED).tanh();

        let w_m = p.motor_ratio * w_o;
        let t_m = u.motor_torque;
        let eta_c = p.motor_coupling_efficiency;
        let t_mo = p.motor_ratio * if t_m >= 0.0 { eta_c * t_m } else { t_m / eta_c };

        let t_prop = p.propshaft_stiffness * x[2] + p.propshaft_damping * (w_o - x[3]);
        let i_d = p.differential_ratio;
        let w_a = x[3] / i_d;
        let t_ds = p.driveshaft_stiffness * x[4] + p.driveshaft_damping * (w_a - u.wheel_speed);
        let t_ac = p.axle_churn_constant * (w_a / COULOMB_SPEED).tanh() + p.axle_churn_linear * w_a;
        let t_a = t_ds + t_ac;
        let eta_d = p.differential_efficiency;
        let t_pin = if t_a >= 0.0 {
            t_a / (i_d * eta_d)
        } else {
            t_a * eta_d / i_d
        };

        let mut dx = State::zeros();
        dx[2] = w_o - x[3];
        dx[3] = (t_prop - t_pin) / p.pinion_inertia;
        dx[4] = w_a - u.wheel_speed;
        let j_o = self.output_node_inertia();
        let (gearbox_loss, churning_loss);
        match engaged {
            Some(g) => {
                let i = gb.ratio(g);
                let t_churn = gb.churn(g, w_t);
                let t_in = t_turb - t_churn;
                let t_go = gb.output_torque(g, t_in);
                dx[1] = (t_go + t_mo - t_prop) / (j_o + p.turbine_inertia * i * i);
                dx[0] = i * dx[1];
                gearbox_loss = t_in * w_t - t_go * w_o;
                churning_loss = t_churn * w_t;
            }
            None => {
                // A free input shaft spins against the first gear's viscous churning only.
                let t_drag = gb.churn_linear[0] * w_t;
                dx[0] = (t_turb - t_drag) / p.turbine_inertia;
                dx[1] = (t_mo - t_prop) / j_o;
                gearbox_loss = 0.0;
                churning_loss = t_drag * w_t;
            }
        }
        let dw_p = w_o - x[3];
        let dw_s = w_a - u.wheel_speed;
        let losses = Losses {
            torque_converter: t_pump * w_e - t_turb * w_t,
            gearbox: gearbox_loss,
            churning: churning_loss,
            charging_pump: t_charging * w_e,
            coupling: t_m * w_m - t_mo * w_o,
            differential: t_pin * x[3] - t_a * w_a,
            axle_churning: t_ac * w_a,
            damping: p.propshaft_damping * dw_p * dw_p + p.driveshaft_damping * dw_s * dw_s,
        };
        let flows = Flows {
            pump_torque: t_pump,
            engine_load: t_pump + t_charging,
            turbine_torque: t_turb,
            propshaft_torque: t_prop,
            axle_torque: t_ds,
            turbine_speed: w_t,
            losses,
            engine_power: (t_pump + t_charging) * w_e,
            motor_power: t_m * w_m,
            axle_power: t_ds * u.wheel_speed,
        };
        (dx, flows)
    }

    /// Torques, powers and losses now, for inputs `u`.
    pub fn flows(&self, u: &DrivelineInputs) -> Flows {
        self.evaluate(&self.x, self.engaged(), u).1
    }

    fn engaged(&self) -> Option<u8> {
        match self.shift {
            Shift::Engaged(g) => Some(g),
            _ => None,
        }
    }

    /// Locks the free turbine to gear `g`, conserving angular momentum about the output.
    fn engage(&mut self, g: u8) {
        let i = self.params.gearbox.ratio(g);
        let (j_t, j_o) = (self.params.turbine_inertia, self.output_node_inertia());
        let before = self.stored_energy();
        let w_o = (j_o * self.x[1] + j_t * i * self.x[0]) / (j_o + j_t * i * i);
        self.x[1] = w_o;
        self.x[0] = i * w_o;
        self.shift_loss_energy += before - self.stored_energy();
        self.shift = Shift::Engaged(g);
    }

    /// Follows a new gear command: neutral at once; any gear after the shift time without torque.
    fn command(&mut self, gear: u8) {
        let target = match self.shift {
            Shift::Engaged(g) => g,
            Shift::Neutral => 0,
            Shift::Shifting { to, .. } => to,
        };
        if gear == target {
            return;
        }
        self.shift = if gear == 0 {
            Shift::Neutral
        } else {
            Shift::Shifting {
                to: gear,
                remaining: self.params.gearbox.shift_time,
            }
        };
    }

    /// Advances `dt` with the inputs held.
    pub fn step(&mut self, u: &DrivelineInputs, dt: f64) {
        self.command(u.gear_command.min(4));
        let substeps = (dt / MAX_SUBSTEP).ceil().max(1.0);
        let h = dt / substeps;
        let scale = State::from([100.0, 100.0, 1e-3, 100.0, 1e-3]);
        for _ in 0..substeps as usize {
            if let Shift::Shifting { to, remaining } = self.shift {
                if remaining <= 0.5 * h {
                    self.engage(to);
                } else {
                    self.shift = Shift::Shifting {
                        to,
                        remaining: remaining - h,
                    };
                }
            }
            let engaged = self.engaged();
            let changed = engaged != self.stepper_gear;
            let mut cache = std::mem::take(&mut self.stepper);
            let f = |x: &State| self.evaluate(x, engaged, u).0;
            let mut x = cache
                .get(&f, &self.x, h, &scale, JACOBIAN_AGE, changed)
                .step(&f, &self.x);
            self.stepper = cache;
            self.stepper_gear = engaged;
            if let Some(g) = engaged {
                x[0] = self.params.gearbox.ratio(g) * x[1];
            }
            self.x = x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::path::Path;

    pub(crate) fn converter() -> TorqueConverter {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        TorqueConverter::read(
            &data.join("torque_converter_jdm_auto4.csv"),
            &data.join("torque_converter_jdm_coast.csv"),
            0.535,
        )
        .unwrap()
    }

    fn settle(d: &mut Driveline, u: &DrivelineInputs, seconds: f64) {
        for _ in 0..(seconds / 0.01) as usize {
            d.step(u, 0.01);
        }
    }

    #[test]
    fn stall_torque_ratio_and_capacity() {
        let tc = converter();
        assert_relative_eq!(tc.stall_k(), 0.535 * 15.1215, max_relative = 1e-9);
        assert_relative_eq!(tc.stall_torque_ratio(), 2.0);
        let (tp, tt) = tc.torques(200.0, 0.0);
        assert_relative_eq!(tp, (200.0 / tc.stall_k()).powi(2), max_relative = 1e-12);
        assert_relative_eq!(tt, 2.0 * tp, max_relative = 1e-12);
        assert_eq!(
            tc.torques(150.0, 150.0),
            (0.0, 0.0),
            "no torque at coupling"
        );
        let (coast_p, coast_t) = tc.torques(150.0, 160.0);
        assert!(
            coast_p < 0.0 && coast_t < coast_p,
            "coast: the turbine drives the pump"
        );
        let mut d = Driveline::new(DrivelineParams::default(), converter(), 0.0, 1).unwrap();
        let u = DrivelineInputs {
            engine_speed: 200.0,
            wheel_speed: 0.0,
            gear_command: 1,
            ..Default::default()
        };
        settle(&mut d, &u, 2.0);
        let f = d.flows(&u);
        assert_relative_eq!(f.pump_torque, tp, max_relative = 1e-9);
        let expected = 2.0 * tp * 3.45 * 0.9893 * 3.21 * 0.96;
        assert_relative_eq!(f.axle_torque, expected, max_relative = 1e-4);
    }

    #[test]
    fn steady_power_balance_in_every_gear_to_a_tenth_of_a_percent() {
        for gear in 1..=4u8 {
            for motor_torque in [0.0, 80.0, -60.0] {
                let p = DrivelineParams::default();
                let i = p.gearbox.ratio(gear) * p.differential_ratio;
                let engine_speed = 200.0;
                let wheel_speed = 0.8 * engine_speed / i;
                let mut d = Driveline::new(p, converter(), wheel_speed, gear).unwrap();
                let u = DrivelineInputs {
                    engine_speed,
                    motor_torque,
                    wheel_speed,
                    gear_command: gear,
                };
                settle(&mut d, &u, 3.0);
                let f = d.flows(&u);
                let input = f.engine_power + f.motor_power;
                let balance = input - f.axle_power - f.losses.total();
                assert!(
                    balance.abs() < 1e-3 * input.abs(),
                    "gear {gear}, motor {motor_torque}: {balance} W of {input} W"
                );
                assert!(
                    f.losses.torque_converter > 0.0
                        && f.losses.churning > 0.0
                        && f.losses.differential > 0.0
                );
            }
        }
    }

    #[test]
    fn shaft_twist_at_steady_torque_is_torque_over_stiffness() {
        let p = DrivelineParams::default();
        let (kp, ks) = (p.propshaft_stiffness, p.driveshaft_stiffness);
        let mut d = Driveline::new(p, converter(), 5.0, 2).unwrap();
        let u = DrivelineInputs {
            engine_speed: 180.0,
            motor_torque: 100.0,
            wheel_speed: 5.0,
            gear_command: 2,
        };
        settle(&mut d, &u, 3.0);
        let f = d.flows(&u);
        let (tp, ts) = d.twists();
        assert_relative_eq!(tp, f.propshaft_torque / kp, max_relative = 1e-6);
        assert_relative_eq!(ts, f.axle_torque / ks, max_relative = 1e-6);
    }

    #[test]
    fn neutral_passes_no_engine_torque() {
        let axle = |engine_speed: f64| {
            let mut d = Driveline::new(DrivelineParams::default(), converter(), 10.0, 0).unwrap();
            let u = DrivelineInputs {
                engine_speed,
                wheel_speed: 10.0,
                gear_command: 0,
                ..Default::default()
            };
            settle(&mut d, &u, 3.0);
            d.flows(&u).axle_torque
        };
        let (slow, fast) = (axle(80.0), axle(250.0));
        assert_relative_eq!(slow, fast, epsilon = 1e-6);
        assert!(
            slow < 0.0 && slow > -30.0,
            "only the axle's own drag: {slow} N.m"
        );
    }

    #[test]
    fn a_shift_interrupts_torque_for_the_shift_time_and_locks_conserving_momentum() {
        let p = DrivelineParams::default();
        let shift_time = p.gearbox.shift_time;
        let mut d = Driveline::new(p, converter(), 8.0, 1).unwrap();
        let mut u = DrivelineInputs {
            engine_speed: 220.0,
            wheel_speed: 8.0,
            gear_command: 1,
            ..Default::default()
        };
        settle(&mut d, &u, 1.0);
        u.gear_command = 2;
        let mut without_gear = 0.0;
        for _ in 0..100 {
            d.step(&u, 0.01);
            if d.gear() == 0 {
                without_gear += 0.01;
            }
        }
        assert_relative_eq!(without_gear, shift_time, epsilon = 0.011);
        assert_eq!(d.gear(), 2);
        assert!(d.shift_loss_energy() > 0.0);
    }

    #[test]
    fn a_20_ms_communication_step_is_stable_and_matches_1_ms() {
        // A launch in first gear with the motor assisting and the wheel speed rising, stepped at
        // 20 ms and at 1 ms communication steps: same trajectory, no blow-up.
        let run = |h: f64| {
            let mut d = Driveline::new(DrivelineParams::default(), converter(), 0.0, 1).unwrap();
            let mut axle = Vec::new();
            let every = (0.2 / h).round() as usize;
            for k in 0..(4.0 / h).round() as usize {
                let t = k as f64 * h;
                let u = DrivelineInputs {
                    engine_speed: 150.0 + 20.0 * t,
                    motor_torque: 150.0,
                    wheel_speed: 1.5 * t,
                    gear_command: 1,
                };
                d.step(&u, h);
                if (k + 1) % every == 0 {
                    axle.push(d.flows(&u).axle_torque);
                }
            }
            axle
        };
        let (coarse, fine) = (run(0.02), run(0.001));
        assert_eq!(coarse.len(), fine.len());
        for (c, f) in coarse.iter().zip(&fine).skip(2) {
            assert!(
                (c - f).abs() < 0.01 * f.abs().max(100.0),
                "20 ms {c} vs 1 ms {f}"
            );
        }
    }
}
