//! The torque converter and the transmission's charging pump, both on the engine: the torques
//! they put on the engine and the turbine, and how the engine's load changes with its speed.

use super::{Driveline, DrivelineInputs, COULOMB_SPEED};
use crate::torque_converter::TorqueConverter;

/// The converter's and the charging pump's torques at one pair of speeds [N·m].
#[derive(Debug, Clone, Copy)]
pub(super) struct EngineSide {
    /// Converter pump torque on the engine.
    pub pump: f64,
    /// Converter turbine torque on the transmission input.
    pub turbine: f64,
    /// Charging pump torque on the engine.
    pub charging: f64,
}

impl Driveline {
    /// The torque converter.
    pub fn torque_converter(&self) -> &TorqueConverter {
        &self.tc
    }

    /// The converter and the charging pump at engine speed `w_e` (≥ 0) and turbine speed `w_t`.
    #[inline(always)]
    pub(super) fn engine_side(&self, w_e: f64, w_t: f64) -> EngineSide {
        let (pump, turbine) = self.tc.torques(w_e, w_t);
        EngineSide {
            pump,
            turbine,
            charging: self.params.charging_pump_torque * (w_e / COULOMB_SPEED).tanh(),
        }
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
}
