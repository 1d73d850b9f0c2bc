//! Driveline physics, free of FMI.
//!
//! States `x = [ω_t, ω_o, θ_p, ω_d, θ_s]`: turbine speed, transmission-output node speed (with
//! the motor rotor reflected through its coupling), propshaft twist, pinion speed, driveshaft
//! twist (both driveshafts as one axle). In gear the turbine turns with the output
//! (`ω_t = i_g·ω_o`); in neutral it is free and no torque crosses the gearbox.
//!
//! Shifts are power shifts, clutch to clutch, as in the AT-545's planetary gearbox ([`PowerShift`]):
//! a **torque phase**, in which the turbine still turns with one gear while the other gear's
//! clutch, slipping, takes over (or hands back) the input torque along a ramp, and an **inertia
//! phase**, in which the input shaft is free and the slipping clutch brings it to the new gear's
//! synchronous speed along a speed ramp (closed-loop, as a shift controller does with the clutch
//! pressure). An upshift under power (and a downshift in coast) is torque phase then inertia
//! phase; a downshift under power (and an upshift in coast) is inertia phase — the offgoing clutch
//! slips and lets the engine torque speed the input up — then torque phase. Torque reaches the
//! output through one clutch or the other at every instant: it is never interrupted. The slip
//! power of the clutches is the shift's loss, integrated over each sub-step.
//!
//! Every torque flow is evaluated once per state in [`Driveline::flows`], and the power lost in
//! each element comes from the same torques and speeds, so the power balance closes exactly in
//! steady state. Mesh efficiencies (gearbox, motor coupling, differential) apply in the
//! direction the torque drives, not the direction power flows: both branches meet at zero
//! torque, so the torque stays continuous through zero speed under load (a stalled truck), where
//! a power-direction rule would chatter. The two differ only while a shaft turns backwards.
//!
//! The model is split by what it models, each file an `impl Driveline` of its part:
//! [`converter`] the torque converter and the charging pump on the engine, [`shifts`] the
//! gearbox, its clutches and their shifts, [`shafts`] the motor coupling, propshaft,
//! differential and axle, and [`flows`] the torques, powers and losses the three give at one
//! state; this file holds the states, the parameters and the step.

mod converter;
mod flows;
mod shafts;
mod shifts;
#[cfg(test)]
pub(crate) mod tests;

pub use flows::{Flows, Losses};
pub use shifts::{Phase, PowerShift, Shift, ShiftRecord};

use crate::gearbox::GearboxParams;
use crate::torque_converter::TorqueConverter;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use shifts::Coupling;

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

/// Speed-ratio band within which one converter Jacobian is kept: near coupling the converter's
/// stiffness changes steeply with the speed ratio.
const SR_BAND: f64 = 0.01;

/// The driveline and its states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Driveline {
    params: DrivelineParams,
    /// The converter's tables, shared (read-only) with snapshots and copies.
    tc: fmi_export::Shared<TorqueConverter>,
    x: State,
    shift: Shift,
    shift_loss_energy: f64,
    /// Time spent shifting since the start [s].
    shift_time_total: f64,
    /// The last shift that finished.
    last_shift: Option<ShiftRecord>,
    /// Shifts whose inertia phase ran out of time before the new gear's clutch synchronised
    /// (it then locked against its slip), and shifts a neutral command dropped unfinished.
    #[serde(default)]
    shifts_timed_out: u32,
    #[serde(default)]
    shifts_dropped: u32,
    /// Internal steps taken explicitly because `I − h·J` was singular (0 in a sound run).
    #[serde(default)]
    explicit_steps: u32,
    /// The factorized step, kept while the coupling holds (see [`JACOBIAN_AGE`]).
    #[serde(default)]
    stepper: ode::CachedStepper<5>,
    /// The coupling and converter speed ratio the stepper was built for.
    #[serde(default)]
    stepper_key: Option<(u8, u8, u8)>,
    #[serde(default)]
    stepper_sr: f64,
}

/// The part of the driveline a step changes ([`Driveline::step`] puts it back on a failure).
struct DrivelineDynamics {
    x: State,
    shift: Shift,
    shift_loss_energy: f64,
    shift_time_total: f64,
    last_shift: Option<ShiftRecord>,
    shifts_timed_out: u32,
    shifts_dropped: u32,
    explicit_steps: u32,
    stepper: ode::CachedStepper<5>,
    stepper_key: Option<(u8, u8, u8)>,
    stepper_sr: f64,
}

/// Longest use of one Jacobian [s]: the shafts' stiff part is linear and constant per gear;
/// the converter and losses change slowly.
const JACOBIAN_AGE: f64 = 0.1;

/// Internal step: resolves the shaft modes (≈ 150–200 rad/s, ω·h ≤ 0.4) and the shift phases
/// to 2 ms; 1 ms changes the hybrid's FUDS fuel by 0.03 %.
const MAX_SUBSTEP: f64 = 2e-3;

impl Driveline {
    /// A driveline at rest relative to the wheels (no twist), in `gear` (0 = neutral).
    pub fn new(
        params: DrivelineParams,
        tc: impl Into<fmi_export::Shared<TorqueConverter>>,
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
            ("shift_torque_phase", p.gearbox.torque_phase),
            ("shift_inertia_phase", p.gearbox.inertia_phase),
            ("clutch_capacity", p.gearbox.clutch_capacity),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(*v > 0.0 && v.is_finite())) {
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
            tc: tc.into(),
            x,
            shift,
            shift_loss_energy: 0.0,
            shift_time_total: 0.0,
            last_shift: None,
            shifts_timed_out: 0,
            shifts_dropped: 0,
            explicit_steps: 0,
            stepper: Default::default(),
            stepper_key: None,
            stepper_sr: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &DrivelineParams {
        &self.params
    }

    /// Internal steps taken explicitly because `I − h·J` was singular since the start.
    pub fn explicit_steps(&self) -> u32 {
        self.explicit_steps
    }

    /// Advances `dt` with the inputs held. A state that leaves the finite numbers is an error
    /// naming the state, never a panic, and leaves the driveline as it was before the step.
    pub fn step(&mut self, u: &DrivelineInputs, dt: f64) -> Result<(), String> {
        let before = self.clone_dynamics();
        let stepped = self.advance(u, dt);
        if stepped.is_err() {
            self.restore(before);
        }
        stepped
    }

    /// What a step changes: everything but the parameters and the converter's tables.
    fn clone_dynamics(&self) -> DrivelineDynamics {
        DrivelineDynamics {
            x: self.x,
            shift: self.shift,
            shift_loss_energy: self.shift_loss_energy,
            shift_time_total: self.shift_time_total,
            last_shift: self.last_shift,
            shifts_timed_out: self.shifts_timed_out,
            shifts_dropped: self.shifts_dropped,
            explicit_steps: self.explicit_steps,
            stepper: self.stepper.clone(),
            stepper_key: self.stepper_key,
            stepper_sr: self.stepper_sr,
        }
    }

    fn restore(&mut self, d: DrivelineDynamics) {
        self.x = d.x;
        self.shift = d.shift;
        self.shift_loss_energy = d.shift_loss_energy;
        self.shift_time_total = d.shift_time_total;
        self.last_shift = d.last_shift;
        self.shifts_timed_out = d.shifts_timed_out;
        self.shifts_dropped = d.shifts_dropped;
        self.explicit_steps = d.explicit_steps;
        self.stepper = d.stepper;
        self.stepper_key = d.stepper_key;
        self.stepper_sr = d.stepper_sr;
    }

    fn advance(&mut self, u: &DrivelineInputs, dt: f64) -> Result<(), String> {
        self.command(u.gear_command.min(4), u);
        let substeps = (dt / MAX_SUBSTEP).ceil().max(1.0);
        let h = dt / substeps;
        let scale = State::from([100.0, 100.0, 1e-3, 100.0, 1e-3]);
        for _ in 0..substeps as usize {
            let c = self.coupling(h);
            let shifting = matches!(self.shift, Shift::Shifting(_));
            let sr = TorqueConverter::speed_ratio(u.engine_speed, self.x[0]);
            let changed = shifting
                || Some(c.key()) != self.stepper_key
                || (sr - self.stepper_sr).abs() > SR_BAND;
            if changed {
                self.stepper_key = Some(c.key());
                self.stepper_sr = sr;
            }
            let before = if shifting {
                self.evaluate(&self.x, &c, u).1.clutch_power
            } else {
                0.0
            };
            let mut cache = std::mem::take(&mut self.stepper);
            let f = |x: &State| self.evaluate(x, &c, u).0;
            let stepper = cache.get(&f, &self.x, h, &scale, JACOBIAN_AGE, changed);
            let explicit = stepper.is_explicit();
            let mut x = stepper.step(&f, &self.x);
            self.stepper = cache;
            self.explicit_steps += u32::from(explicit);
            if let Coupling::Locked { locked, .. } = c {
                x[0] = self.params.gearbox.ratio(locked) * x[1];
            }
            if let Some(k) = x.iter().position(|v| !v.is_finite()) {
                let names = [
                    "turbine speed",
                    "output speed",
                    "propshaft twist",
                    "pinion speed",
                    "driveshaft twist",
                ];
                return Err(format!(
                    "the {} became {} (engine speed {} rad/s, wheel speed {} rad/s, {:?})",
                    names[k], x[k], u.engine_speed, u.wheel_speed, self.shift
                ));
            }
            self.x = x;
            if shifting {
                let after = self.evaluate(&self.x, &c, u).1;
                let energy = 0.5 * h * (before + after.clutch_power);
                self.advance_shift(h, energy, after.offgoing_torque);
            }
        }
        Ok(())
    }
}
