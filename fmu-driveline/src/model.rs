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

/// The phase of a [`PowerShift`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Phase {
    /// The input turns with gear `locked`; the clutch of gear `ramping` slips and carries a
    /// torque that ramps over the torque phase from `from_torque` to the input torque
    /// (`takes_over`, the oncoming clutch) or to zero (the offgoing clutch letting go) [N·m].
    Torque {
        locked: u8,
        ramping: u8,
        from_torque: f64,
        takes_over: bool,
    },
    /// The input shaft is free; the clutch that can brings its slip against the new gear from
    /// `slip0` to zero along a ramp [rad/s].
    Inertia { slip0: f64 },
}

/// A clutch-to-clutch shift from gear `from` (0: an engagement from neutral) to gear `to`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerShift {
    pub from: u8,
    pub to: u8,
    pub phase: Phase,
    /// Time in the present phase [s].
    pub elapsed: f64,
    /// Time since the shift began [s].
    pub duration: f64,
    /// Slip energy of both clutches in this shift so far [J].
    pub clutch_energy: f64,
}

impl PowerShift {
    /// A shift from `from` to `to` that begins in `phase`.
    fn start(from: u8, to: u8, phase: Phase) -> Shift {
        Shift::Shifting(PowerShift {
            from,
            to,
            phase,
            elapsed: 0.0,
            duration: 0.0,
            clutch_energy: 0.0,
        })
    }
}

/// The gearbox's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shift {
    Engaged(u8),
    Neutral,
    Shifting(PowerShift),
}

/// A finished shift.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ShiftRecord {
    pub from: u8,
    pub to: u8,
    /// From the command to the lock of the new gear [s].
    pub duration: f64,
    /// Slip energy of both clutches, and the lock's, if any [J].
    pub clutch_energy: f64,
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
    /// Slip power of the shift clutches [W]; counted in the shift's clutch energy, not in `losses`.
    pub clutch_power: f64,
    /// Torque the offgoing clutch carries during a shift [N·m at the input].
    pub offgoing_torque: f64,
    /// Power from the engine into the driveline [W].
    pub engine_power: f64,
    /// Power from the motor shaft into the driveline [W].
    pub motor_power: f64,
    /// Power out to the wheels [W].
    pub axle_power: f64,
}

/// How the gearbox joins the turbine to the output during one sub-step.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Coupling {
    /// The turbine turns with gear `locked`; the clutch of `ramping` (0: none) carries a torque
    /// `(1 − f)·from_torque + f·(input torque if takes_over, else 0)`.
    Locked {
        locked: u8,
        ramping: u8,
        f: f64,
        from_torque: f64,
        takes_over: bool,
    },
    /// The turbine is free; the clutches of `to` and of `from` (0: none) track the slip
    /// reference `slip_ref` falling at `rate` [rad/s, rad/s²]; `to = 0` is neutral.
    Free {
        from: u8,
        to: u8,
        slip_ref: f64,
        rate: f64,
    },
}

impl Coupling {
    const NEUTRAL: Coupling = Coupling::Free {
        from: 0,
        to: 0,
        slip_ref: 0.0,
        rate: 0.0,
    };

    fn engaged(g: u8) -> Coupling {
        Coupling::Locked {
            locked: g,
            ramping: 0,
            f: 0.0,
            from_torque: 0.0,
            takes_over: false,
        }
    }

    /// The part of the coupling that changes the Jacobian's structure.
    fn key(&self) -> (u8, u8, u8) {
        match *self {
            Coupling::Locked {
                locked, ramping, ..
            } => (1, locked, ramping),
            Coupling::Free { from, to, .. } => (2, from, to),
        }
    }
}

/// Time constant of the shift controller's slip loop [s].
const SLIP_LOOP: f64 = 0.05;

/// Slip at which a closing clutch locks [rad/s]: locking then costs ≈ ½·J·(slip)² < 0.1 J.
const SYNC_SLIP: f64 = 0.5;

/// An inertia phase that has not synchronized after this many times its nominal duration
/// (the clutch at its capacity) locks anyway, the lock's loss counted.
const INERTIA_TIMEOUT: f64 = 4.0;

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

    /// The gear whose clutch holds the input: the engaged gear, during a shift the gear it
    /// leaves (both transmit torque), 0 in neutral and while engaging from neutral.
    pub fn gear(&self) -> u8 {
        match self.shift {
            Shift::Engaged(g) => g,
            Shift::Shifting(s) => s.from,
            Shift::Neutral => 0,
        }
    }

    /// The gearbox state.
    pub fn shift(&self) -> Shift {
        self.shift
    }

    /// The last shift that finished, if any.
    pub fn last_shift(&self) -> Option<ShiftRecord> {
        self.last_shift
    }

    /// Time spent shifting since the start [s].
    pub fn shift_time_total(&self) -> f64 {
        self.shift_time_total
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

    /// Energy dissipated by the shift clutches since the start [J].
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

    /// The turbine speed at state `x`: the locked gear's, or its own state when free [rad/s].
    fn turbine_speed(&self, x: &State, c: &Coupling) -> f64 {
        match *c {
            Coupling::Locked { locked, .. } => self.params.gearbox.ratio(locked) * x[1],
            Coupling::Free { .. } => x[0],
        }
    }

    /// Torques, powers and losses at state `x` with the gearbox coupled as `c`, and the state
    /// derivative. Inlined, so that the integrator's calls, which keep only the derivative,
    /// compute none of the flows (the charging pump's tanh, the losses).
    #[inline(always)]
    fn evaluate(&self, x: &State, c: &Coupling, u: &DrivelineInputs) -> (State, Flows) {
        let p = &self.params;
        let gb = &p.gearbox;
        let w_e = u.engine_speed.max(0.0);
        let w_o = x[1];
        let w_t = self.turbine_speed(x, c);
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
        let j_t = p.turbine_inertia;
        // Torque a clutch of gear g passes from the input at slip w_t − i_g·w_o: its output
        // torque, mesh loss and slip power.
        let through = |g: u8, t: f64| -> (f64, f64, f64) {
            if g == 0 || t == 0.0 {
                return (0.0, 0.0, 0.0);
            }
            let out = gb.output_torque(g, t);
            let w_gear = gb.ratio(g) * w_o;
            (out, t * w_gear - out * w_o, t * (w_t - w_gear))
        };
        let (t_go, gearbox_loss, churning_loss, clutch_power, offgoing);
        match *c {
            Coupling::Locked {
                locked,
                ramping,
                f,
                from_torque,
                takes_over,
            } => {
                let i = gb.ratio(locked);
                let t_churn = gb.churn(locked, w_t);
                let t_in = t_turb - t_churn;
                let target = if takes_over { t_in } else { 0.0 };
                let t_r = if ramping == 0 {
                    0.0
                } else {
                    (1.0 - f) * from_torque + f * target
                };
                let (out_l, mesh_l, _) = through(locked, t_in - t_r);
                let (out_r, mesh_r, slip_r) = through(ramping, t_r);
                t_go = out_l + out_r;
                dx[1] = (t_go + t_mo - t_prop) / (j_o + j_t * i * i);
                dx[0] = i * dx[1];
                gearbox_loss = mesh_l + mesh_r;
                churning_loss = t_churn * w_t;
                clutch_power = slip_r;
                offgoing = if takes_over { t_in - t_r } else { t_r };
            }
            Coupling::Free {
                from,
                to,
                slip_ref,
                rate,
            } => {
                let t_churn = if to == 0 {
                    // A free input shaft spins against the first gear's viscous churning only.
                    gb.churn_linear[0] * w_t
                } else {
                    gb.churn(to, w_t)
                };
                let t_in = t_turb - t_churn;
                let (mut t_on, mut t_off) = (0.0, 0.0);
                if to > 0 {
                    let slip_on = w_t - gb.ratio(to) * w_o;
                    let wanted_rate = -rate - (slip_on - slip_ref) / SLIP_LOOP;
                    let need = t_in - j_t * wanted_rate;
                    let cap = gb.clutch_capacity;
                    // A slipping clutch drives from its faster side to its slower: its torque has
                    // the sign of its slip (the offgoing clutch's, just released, that of the
                    // direction the shift takes the input).
                    let offgoing_can = from > 0 && {
                        let slip_off = w_t - gb.ratio(from) * w_o;
                        let sign = if slip_off.abs() > 1e-9 {
                            slip_off.signum()
                        } else {
                            (gb.ratio(to) - gb.ratio(from)).signum()
                        };
                        need * sign > 0.0
                    };
                    // max then min, not clamp: a capacity from a restored state may be NaN.
                    if need * slip_on > 0.0 {
                        t_on = need.max(-cap).min(cap);
                    } else if offgoing_can {
                        t_off = need.max(-cap).min(cap);
                    }
                }
                let (out_on, mesh_on, slip_on) = through(to, t_on);
                let (out_off, mesh_off, slip_off) = through(from, t_off);
                t_go = out_on + out_off;
                dx[0] = (t_in - t_on - t_off) / j_t;
                dx[1] = (t_go + t_mo - t_prop) / j_o;
                gearbox_loss = mesh_on + mesh_off;
                churning_loss = t_churn * w_t;
                clutch_power = slip_on + slip_off;
                offgoing = t_off;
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
            clutch_power,
            offgoing_torque: offgoing,
            engine_power: (t_pump + t_charging) * w_e,
            motor_power: t_m * w_m,
            axle_power: t_ds * u.wheel_speed,
        };
        (dx, flows)
    }

    /// Torques, powers and losses now, for inputs `u`.
    pub fn flows(&self, u: &DrivelineInputs) -> Flows {
        self.evaluate(&self.x, &self.coupling(0.0), u).1
    }

    /// ∂(engine load)/∂(engine speed) now, for inputs `u` [N·m·s/rad]: what the engine
    /// integrates its speed implicitly against. Read at communication points only, so it is not
    /// part of [`Flows`], which every derivative evaluation fills.
    pub fn engine_load_slope(&self, u: &DrivelineInputs) -> f64 {
        let p = &self.params;
        let w_e = u.engine_speed.max(0.0);
        let w_t = self.turbine_speed(&self.x, &self.coupling(0.0));
        let charging =
            p.charging_pump_torque / COULOMB_SPEED / (w_e / COULOMB_SPEED).cosh().powi(2);
        self.tc.pump_torque_slope(w_e, w_t) + charging
    }

    /// The coupling of the gearbox now; `h` is the sub-step the ramps are evaluated over
    /// (their value at its middle).
    fn coupling(&self, h: f64) -> Coupling {
        let gb = &self.params.gearbox;
        match self.shift {
            Shift::Engaged(g) => Coupling::engaged(g),
            Shift::Neutral => Coupling::NEUTRAL,
            Shift::Shifting(s) => {
                let tau = s.elapsed + 0.5 * h;
                match s.phase {
                    Phase::Torque {
                        locked,
                        ramping,
                        from_torque,
                        takes_over,
                    } => Coupling::Locked {
                        locked,
                        ramping,
                        f: (tau / gb.torque_phase).min(1.0),
                        from_torque,
                        takes_over,
                    },
                    Phase::Inertia { slip0 } => Coupling::Free {
                        from: s.from,
                        to: s.to,
                        slip_ref: slip0 * (1.0 - tau / gb.inertia_phase),
                        rate: slip0 / gb.inertia_phase,
                    },
                }
            }
        }
    }

    /// Slip of the input against gear `g`: `ω_t − i_g·ω_o` [rad/s].
    fn slip(&self, g: u8) -> f64 {
        self.x[0] - self.params.gearbox.ratio(g) * self.x[1]
    }

    /// Locks the turbine to gear `g`, conserving angular momentum about the output; returns the
    /// kinetic energy the lock dissipated [J].
    fn lock(&mut self, g: u8) -> f64 {
        let i = self.params.gearbox.ratio(g);
        let (j_t, j_o) = (self.params.turbine_inertia, self.output_node_inertia());
        let before = self.stored_energy();
        let w_o = (j_o * self.x[1] + j_t * i * self.x[0]) / (j_o + j_t * i * i);
        self.x[1] = w_o;
        self.x[0] = i * w_o;
        before - self.stored_energy()
    }

    /// Ends a shift in gear `to`, recording it.
    fn finish(&mut self, s: PowerShift) {
        self.last_shift = Some(ShiftRecord {
            from: s.from,
            to: s.to,
            duration: s.duration,
            clutch_energy: s.clutch_energy,
        });
        self.shift = Shift::Engaged(s.to);
    }

    /// Follows a new gear command: neutral at once; a gear through a power shift (or an
    /// engagement from neutral). A command given during a shift waits for it to end.
    fn command(&mut self, gear: u8, u: &DrivelineInputs) {
        let gb = &self.params.gearbox;
        match self.shift {
            _ if gear == 0 => {
                self.shifts_dropped += u32::from(matches!(self.shift, Shift::Shifting(_)));
                self.shift = Shift::Neutral;
            }
            Shift::Engaged(g) if g == gear => {}
            Shift::Shifting(_) => {}
            Shift::Engaged(from) => {
                let t_in = self.flows(u).turbine_torque - gb.churn(from, self.x[0]);
                let under_power = t_in * (gb.ratio(from) - gb.ratio(gear)) > 0.0;
                let phase = if under_power {
                    Phase::Torque {
                        locked: from,
                        ramping: gear,
                        from_torque: 0.0,
                        takes_over: true,
                    }
                } else {
                    Phase::Inertia {
                        slip0: self.slip(gear),
                    }
                };
                self.shift = PowerShift::start(from, gear, phase);
            }
            Shift::Neutral => {
                let slip0 = self.slip(gear);
                self.shift = PowerShift::start(0, gear, Phase::Inertia { slip0 });
            }
        }
    }

    /// Moves a shift on after a sub-step of `h` that dissipated `clutch_energy` in its clutches
    /// and left the offgoing clutch carrying `offgoing_torque` [N·m at the input].
    fn advance_shift(&mut self, h: f64, clutch_energy: f64, offgoing_torque: f64) {
        let Shift::Shifting(mut s) = self.shift else {
            return;
        };
        let (torque_phase, inertia_phase) = (
            self.params.gearbox.torque_phase,
            self.params.gearbox.inertia_phase,
        );
        s.elapsed += h;
        s.duration += h;
        s.clutch_energy += clutch_energy;
        self.shift_loss_energy += clutch_energy;
        self.shift_time_total += h;
        match s.phase {
            Phase::Torque { takes_over, .. } if s.elapsed >= torque_phase - 1e-12 => {
                if takes_over {
                    s.phase = Phase::Inertia {
                        slip0: self.slip(s.to),
                    };
                    s.elapsed = 0.0;
                    self.shift = Shift::Shifting(s);
                } else {
                    self.finish(s);
                }
            }
            Phase::Inertia { slip0 } => {
                let slip = self.slip(s.to);
                let synchronous = slip * slip0.signum() <= 0.0 || slip.abs() < SYNC_SLIP;
                if synchronous || s.elapsed >= INERTIA_TIMEOUT * inertia_phase {
                    self.shifts_timed_out += u32::from(!synchronous);
                    let lock_loss = self.lock(s.to);
                    self.shift_loss_energy += lock_loss;
                    s.clutch_energy += lock_loss;
                    if s.from > 0 && offgoing_torque != 0.0 {
                        // The offgoing clutch still carries torque: it hands it over.
                        s.phase = Phase::Torque {
                            locked: s.to,
                            ramping: s.from,
                            from_torque: offgoing_torque,
                            takes_over: false,
                        };
                        s.elapsed = 0.0;
                        self.shift = Shift::Shifting(s);
                    } else {
                        self.finish(s);
                    }
                } else {
                    self.shift = Shift::Shifting(s);
                }
            }
            Phase::Torque { .. } => self.shift = Shift::Shifting(s),
        }
    }

    /// Whether the gears the state names exist: a shift to or an engaged gear 1–4, from 0–4.
    pub fn check_state(&self) -> Result<(), String> {
        let gear = |g: u8, lowest: u8| (lowest..=4).contains(&g);
        let fine = match self.shift {
            Shift::Engaged(g) => gear(g, 1),
            Shift::Neutral => true,
            Shift::Shifting(s) => {
                gear(s.to, 1)
                    && gear(s.from, 0)
                    && match s.phase {
                        Phase::Torque {
                            locked, ramping, ..
                        } => gear(locked, 1) && gear(ramping, 0),
                        Phase::Inertia { .. } => true,
                    }
            }
        };
        if fine {
            Ok(())
        } else {
            Err(format!(
                "the gearbox state {:?} names a gear it does not have",
                self.shift
            ))
        }
    }

    /// Shifts ended by the inertia phase's timeout, and shifts a neutral command dropped.
    pub fn irregular_shifts(&self) -> (u32, u32) {
        (self.shifts_timed_out, self.shifts_dropped)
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::path::Path;

    pub(crate) fn converter() -> TorqueConverter {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        TorqueConverter::read(
            &data.join("torque_converter_medium_duty.csv"),
            &data.join("torque_converter_medium_duty_coast.csv"),
            1.0,
        )
        .unwrap()
    }

    fn settle(d: &mut Driveline, u: &DrivelineInputs, seconds: f64) {
        for _ in 0..(seconds / 0.01) as usize {
            d.step(u, 0.01).unwrap();
        }
    }

    #[test]
    fn stall_torque_ratio_and_capacity() {
        let tc = converter();
        assert_relative_eq!(tc.stall_k(), 7.2811, max_relative = 1e-9);
        assert_relative_eq!(tc.stall_torque_ratio(), 1.96);
        let (tp, tt) = tc.torques(200.0, 0.0);
        assert_relative_eq!(tp, (200.0 / tc.stall_k()).powi(2), max_relative = 1e-12);
        assert_relative_eq!(tt, 1.96 * tp, max_relative = 1e-12);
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
        let expected = 1.96 * tp * 3.45 * 0.9893 * 3.21 * 0.96;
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

    /// An engine as a flywheel at constant brake torque (constant pedal) and a truck as one
    /// inertia at the wheels, around the driveline, stepped Gauss–Seidel at 1 ms: what a shift
    /// at constant pedal sees.
    struct Bench {
        d: Driveline,
        engine_speed: f64,
        engine_torque: f64,
        wheel_speed: f64,
        gear: u8,
    }

    /// What a bench run measured from the shift command on.
    #[derive(Default)]
    struct ShiftRun {
        min_axle_torque: f64,
        input_energy: f64,
        output_energy: f64,
        loss_energy: f64,
        clutch_energy: f64,
        stored_change: f64,
        /// Time from the command to the lock of the new gear [s].
        shift_duration: f64,
        engine_speed_before: f64,
        engine_speed_at_lock: f64,
        turbine_slip_at_lock: f64,
    }

    const ENGINE_INERTIA: f64 = 1.809;
    /// 7257 kg at 0.4131 m plus the driven wheels [kg·m²].
    const WHEEL_INERTIA: f64 = 7257.0 * 0.4131 * 0.4131 + 18.755;
    const H: f64 = 1e-3;

    impl Bench {
        fn new(gear: u8, wheel_speed: f64, engine_torque: f64) -> Bench {
            let p = DrivelineParams::default();
            let turbine = p.gearbox.ratio(gear) * p.differential_ratio * wheel_speed;
            Bench {
                d: Driveline::new(p, converter(), wheel_speed, gear).unwrap(),
                engine_speed: turbine / 0.95,
                engine_torque,
                wheel_speed,
                gear,
            }
        }

        fn inputs(&self) -> DrivelineInputs {
            DrivelineInputs {
                engine_speed: self.engine_speed,
                motor_torque: 0.0,
                wheel_speed: self.wheel_speed,
                gear_command: self.gear,
            }
        }

        /// One 1 ms step of all three; returns the driveline's flows at its start and end, both
        /// with the inputs the step held.
        fn step(&mut self) -> (Flows, Flows) {
            let u = self.inputs();
            let start = self.d.flows(&u);
            self.d.step(&u, H).unwrap();
            let end = self.d.flows(&u);
            // The engine, implicit against the converter's stiffness as the engine FMU does.
            let net = self.engine_torque - end.engine_load;
            let slope = self.d.engine_load_slope(&u);
            self.engine_speed += H * net / (ENGINE_INERTIA + H * slope);
            self.wheel_speed += H * end.axle_torque / WHEEL_INERTIA;
            (start, end)
        }

        fn run(&mut self, seconds: f64) {
            for _ in 0..(seconds / H).round() as usize {
                self.step();
            }
        }

        /// Commands `gear` and runs `seconds`, integrating the driveline's energy flows.
        fn shift(&mut self, gear: u8, seconds: f64) -> ShiftRun {
            let mut r = ShiftRun {
                min_axle_torque: f64::INFINITY,
                engine_speed_before: self.engine_speed,
                ..Default::default()
            };
            let stored = self.d.stored_energy();
            let clutch = self.d.shift_loss_energy();
            self.gear = gear;
            let mut t = 0.0;
            for _ in 0..(seconds / H).round() as usize {
                let was_shifting = self.d.gear() != gear;
                let (a, b) = self.step();
                t += H;
                let trapezoid = |f: fn(&Flows) -> f64| 0.5 * H * (f(&a) + f(&b));
                r.input_energy += trapezoid(|f| f.engine_power + f.motor_power);
                r.output_energy += trapezoid(|f| f.axle_power);
                r.loss_energy += trapezoid(|f| f.losses.total());
                r.min_axle_torque = r.min_axle_torque.min(b.axle_torque);
                if was_shifting && matches!(self.d.shift(), Shift::Engaged(g) if g == gear) {
                    r.shift_duration = t;
                    r.engine_speed_at_lock = self.engine_speed;
                    r.turbine_slip_at_lock = self.d.slip(gear);
                }
            }
            r.clutch_energy = self.d.shift_loss_energy() - clutch;
            r.stored_change = self.d.stored_energy() - stored;
            r
        }
    }

    fn assert_energy_closes(r: &ShiftRun) {
        let out = r.output_energy + r.loss_energy + r.clutch_energy + r.stored_change;
        assert!(
            (r.input_energy - out).abs() < 1e-3 * r.input_energy,
            "in {:.0} J, out {:.0} J (axle {:.0}, losses {:.0}, clutches {:.0}, stored {:.0})",
            r.input_energy,
            out,
            r.output_energy,
            r.loss_energy,
            r.clutch_energy,
            r.stored_change
        );
    }

    #[test]
    fn a_2_3_power_upshift_keeps_torque_on_the_axle_and_pulls_the_engine_down() {
        let mut b = Bench::new(2, 33.0, 550.0);
        b.run(1.0);
        let r = b.shift(3, 1.5);
        let gb = GearboxParams::default();
        assert!(
            r.min_axle_torque > 0.0,
            "axle torque fell to {}",
            r.min_axle_torque
        );
        assert!(r.clutch_energy > 0.0);
        // Torque phase, then an inertia phase that synchronizes on its ramp.
        let nominal = gb.torque_phase + gb.inertia_phase;
        assert!(
            (r.shift_duration - nominal).abs() < 0.05,
            "the shift took {} s",
            r.shift_duration
        );
        assert!(r.turbine_slip_at_lock.abs() < SYNC_SLIP + 1e-9);
        // The engine follows the input through the converter (no lock-up on the AT-545): by the
        // lock it has made a good part of its fall to the new gear's operating point, and it
        // falls the rest of the way within a second, before the truck's acceleration lifts it.
        let mut lowest = f64::INFINITY;
        for _ in 0..3000 {
            b.step();
            lowest = lowest.min(b.engine_speed);
        }
        let (fall_at_lock, fall) = (
            r.engine_speed_before - r.engine_speed_at_lock,
            r.engine_speed_before - lowest,
        );
        assert!(
            fall_at_lock > 0.4 * fall && fall > 0.0,
            "the engine fell {fall_at_lock:.1} rad/s by the lock, {fall:.1} in all"
        );
        assert_energy_closes(&r);
    }

    #[test]
    fn a_kick_down_3_2_keeps_torque_on_the_axle_and_closes_its_energy() {
        let mut b = Bench::new(3, 25.0, 300.0);
        b.run(1.0);
        b.engine_torque = 650.0;
        let r = b.shift(2, 1.5);
        assert!(
            r.min_axle_torque > 0.0,
            "axle torque fell to {}",
            r.min_axle_torque
        );
        assert!(
            r.shift_duration > 0.0 && r.shift_duration < 1.2,
            "took {} s",
            r.shift_duration
        );
        assert!(r.clutch_energy > 0.0);
        assert!(
            r.engine_speed_at_lock > r.engine_speed_before,
            "the engine speeds up"
        );
        assert_energy_closes(&r);
    }

    #[test]
    fn a_shift_is_recorded_with_its_duration_and_clutch_energy() {
        let mut b = Bench::new(1, 15.0, 400.0);
        b.run(0.5);
        let r = b.shift(2, 1.5);
        let rec = b.d.last_shift().expect("a finished shift");
        assert_eq!((rec.from, rec.to), (1, 2));
        assert_relative_eq!(rec.duration, r.shift_duration, epsilon = 2.0 * H);
        assert_relative_eq!(rec.clutch_energy, r.clutch_energy, max_relative = 1e-9);
        assert_relative_eq!(b.d.shift_time_total(), rec.duration, epsilon = 2.0 * H);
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
                d.step(&u, h).unwrap();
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
