//! The torques, powers and losses of the whole driveline at one state: the converter, the
//! gearbox and the shafts put together, and the state's derivative.

use super::shifts::{Coupling, Input};
use super::{Driveline, DrivelineInputs, State};
use serde::{Deserialize, Serialize};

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

impl Driveline {
    /// Torques, powers and losses at state `x` with the gearbox coupled as `c`, and the state
    /// derivative. Inlined, so that the integrator's calls, which keep only the derivative,
    /// compute none of the flows (the charging pump's tanh, the losses).
    #[inline(always)]
    pub(super) fn evaluate(&self, x: &State, c: &Coupling, u: &DrivelineInputs) -> (State, Flows) {
        let w_e = u.engine_speed.max(0.0);
        let w_t = self.turbine_speed(x, c);
        let e = self.engine_side(w_e, w_t);
        let s = self.shafts(x, u);
        let g = self.gear_torques(x, c, w_t, e.turbine);
        let j_o = self.output_node_inertia();
        let j_t = self.params.turbine_inertia;
        let on_output = g.output + s.motor_on_output - s.propshaft_torque;
        let mut dx = State::zeros();
        match g.input {
            Input::Geared(i) => {
                dx[1] = on_output / (j_o + j_t * i * i);
                dx[0] = i * dx[1];
            }
            Input::Free(net) => {
                dx[0] = net / j_t;
                dx[1] = on_output / j_o;
            }
        }
        dx[2] = s.rates[0];
        dx[3] = s.rates[1];
        dx[4] = s.rates[2];
        let losses = Losses {
            torque_converter: e.pump * w_e - e.turbine * w_t,
            gearbox: g.mesh_loss,
            churning: g.churning_loss,
            charging_pump: e.charging * w_e,
            coupling: s.coupling_loss,
            differential: s.differential_loss,
            axle_churning: s.axle_churning_loss,
            damping: s.damping_loss,
        };
        let flows = Flows {
            pump_torque: e.pump,
            engine_load: e.pump + e.charging,
            turbine_torque: e.turbine,
            propshaft_torque: s.propshaft_torque,
            axle_torque: s.driveshaft_torque,
            turbine_speed: w_t,
            losses,
            clutch_power: g.clutch_power,
            offgoing_torque: g.offgoing,
            engine_power: (e.pump + e.charging) * w_e,
            motor_power: u.motor_torque * s.motor_speed,
            axle_power: s.driveshaft_torque * u.wheel_speed,
        };
        (dx, flows)
    }

    /// Torques, powers and losses now, for inputs `u`.
    pub fn flows(&self, u: &DrivelineInputs) -> Flows {
        self.evaluate(&self.x, &self.coupling(0.0), u).1
    }
}
