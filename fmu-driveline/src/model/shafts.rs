//! The shafts and the axle: the motor's coupling onto the transmission output, the compliant
//! propshaft, the pinion and differential with the axle's churning, and both driveshafts as one
//! compliant axle. The differential's efficiency applies in the direction the torque drives
//! (see the model's doc).

use super::{Driveline, DrivelineInputs, State, COULOMB_SPEED};

/// The shafts' torques, rates and losses at one state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Shafts {
    /// Motor torque on the output node, through its coupling [N·m].
    pub motor_on_output: f64,
    /// Motor shaft speed [rad/s].
    pub motor_speed: f64,
    pub propshaft_torque: f64,
    /// Torque of both driveshafts on the wheels [N·m].
    pub driveshaft_torque: f64,
    /// Rates of the propshaft twist, the pinion speed and the driveshaft twist.
    pub rates: [f64; 3],
    /// Losses of the motor coupling, the differential, the axle's churning and the shafts'
    /// damping [W].
    pub coupling_loss: f64,
    pub differential_loss: f64,
    pub axle_churning_loss: f64,
    pub damping_loss: f64,
}

impl Driveline {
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

    /// The output node's inertia with the motor rotor reflected through its coupling [kg·m²].
    pub(super) fn output_node_inertia(&self) -> f64 {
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

    /// The shafts at state `x` for inputs `u`.
    #[inline(always)]
    pub(super) fn shafts(&self, x: &State, u: &DrivelineInputs) -> Shafts {
        let p = &self.params;
        let w_o = x[1];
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
        let dw_p = w_o - x[3];
        let dw_s = w_a - u.wheel_speed;
        Shafts {
            motor_on_output: t_mo,
            motor_speed: w_m,
            propshaft_torque: t_prop,
            driveshaft_torque: t_ds,
            rates: [dw_p, (t_prop - t_pin) / p.pinion_inertia, dw_s],
            coupling_loss: t_m * w_m - t_mo * w_o,
            differential_loss: t_pin * x[3] - t_a * w_a,
            axle_churning_loss: t_ac * w_a,
            damping_loss: p.propshaft_damping * dw_p * dw_p + p.driveshaft_damping * dw_s * dw_s,
        }
    }
}
