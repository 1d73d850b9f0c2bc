//! The gearbox, its clutches and their shifts: which clutch holds the input ([`Coupling`]),
//! the torques the clutches pass and what they lose, and how a gear command becomes a
//! clutch-to-clutch power shift and moves through its torque and inertia phases.

use super::{Driveline, DrivelineInputs, State};
use serde::{Deserialize, Serialize};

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

/// How the gearbox joins the turbine to the output during one sub-step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Coupling {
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
    pub(super) fn key(&self) -> (u8, u8, u8) {
        match *self {
            Coupling::Locked {
                locked, ramping, ..
            } => (1, locked, ramping),
            Coupling::Free { from, to, .. } => (2, from, to),
        }
    }
}

/// What drives the input shaft in a [`GearTorques`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Input {
    /// It turns with the output through this ratio: its inertia is reflected to the output.
    Geared(f64),
    /// It is free, driven by this net torque (turbine less churning and clutches) [N·m].
    Free(f64),
}

/// The gearbox's torques and losses at one state.
#[derive(Debug, Clone, Copy)]
pub(super) struct GearTorques {
    /// Torque of the clutches' gears on the output node [N·m].
    pub output: f64,
    pub input: Input,
    /// Gear mesh (efficiency) loss [W].
    pub mesh_loss: f64,
    /// Churning loss on the input shaft [W].
    pub churning_loss: f64,
    /// Slip power of the shift clutches [W].
    pub clutch_power: f64,
    /// Torque the offgoing clutch carries [N·m at the input].
    pub offgoing: f64,
}

/// Time constant of the shift controller's slip loop [s].
const SLIP_LOOP: f64 = 0.05;

/// Slip at which a closing clutch locks [rad/s]: locking then costs ≈ ½·J·(slip)² < 0.1 J.
pub(super) const SYNC_SLIP: f64 = 0.5;

/// An inertia phase that has not synchronized after this many times its nominal duration
/// (the clutch at its capacity) locks anyway, the lock's loss counted.
const INERTIA_TIMEOUT: f64 = 4.0;

impl Driveline {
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

    /// Energy dissipated by the shift clutches since the start [J].
    pub fn shift_loss_energy(&self) -> f64 {
        self.shift_loss_energy
    }

    /// The turbine speed at state `x`: the locked gear's, or its own state when free [rad/s].
    pub(super) fn turbine_speed(&self, x: &State, c: &Coupling) -> f64 {
        match *c {
            Coupling::Locked { locked, .. } => self.params.gearbox.ratio(locked) * x[1],
            Coupling::Free { .. } => x[0],
        }
    }

    /// The gearbox at state `x` coupled as `c`, the input at `w_t` driven by the turbine
    /// torque `t_turb`: what the clutches pass to the output, what drives the input shaft, and
    /// what the mesh, the churning and the slipping clutches lose.
    #[inline(always)]
    pub(super) fn gear_torques(
        &self,
        x: &State,
        c: &Coupling,
        w_t: f64,
        t_turb: f64,
    ) -> GearTorques {
        let gb = &self.params.gearbox;
        let w_o = x[1];
        let j_t = self.params.turbine_inertia;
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
        match *c {
            Coupling::Locked {
                locked,
                ramping,
                f,
                from_torque,
                takes_over,
            } => {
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
                GearTorques {
                    output: out_l + out_r,
                    input: Input::Geared(gb.ratio(locked)),
                    mesh_loss: mesh_l + mesh_r,
                    churning_loss: t_churn * w_t,
                    clutch_power: slip_r,
                    offgoing: if takes_over { t_in - t_r } else { t_r },
                }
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
                GearTorques {
                    output: out_on + out_off,
                    input: Input::Free(t_in - t_on - t_off),
                    mesh_loss: mesh_on + mesh_off,
                    churning_loss: t_churn * w_t,
                    clutch_power: slip_on + slip_off,
                    offgoing: t_off,
                }
            }
        }
    }

    /// The coupling of the gearbox now; `h` is the sub-step the ramps are evaluated over
    /// (their value at its middle).
    pub(super) fn coupling(&self, h: f64) -> Coupling {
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
    pub(super) fn slip(&self, g: u8) -> f64 {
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
    pub(super) fn command(&mut self, gear: u8, u: &DrivelineInputs) {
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
    pub(super) fn advance_shift(&mut self, h: f64, clutch_energy: f64, offgoing_torque: f64) {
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
}
