//! A power split turned into actuator commands: the engine's torque (idling until it is ready),
//! the motor's torque from its power through the shaft speed, and the friction brakes' share,
//! each clipped to its envelope with the limit that was active said.

use super::*;

fn clip(value: f64, lower: f64, upper: f64) -> (f64, Clip) {
    if value > upper {
        (upper, Clip::Upper)
    } else if value < lower {
        (lower, Clip::Lower)
    } else {
        (value, Clip::None)
    }
}

impl Controller {
    /// Turns a power split into actuator commands: the engine's torque, the motor's torque from
    /// its power through the shaft speed, the friction brake's share, all within the limits.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn actuate(
        &self,
        m: &Measurements,
        driver: DriverCommand,
        s: Split,
        engine_on: bool,
        engine_torque: f64,
        gear: u8,
        p_m_max: f64,
        wheel_brake: f64,
    ) -> Commands {
        let w_min = self.params.min_conversion_speed;
        // A started engine delivers only once it runs at idle and its gear is engaged from neutral
        // (during a gear-to-gear power shift the gear it leaves holds, so both trucks' engines are
        // fuelled through shifts); until then the motor covers the request within its limit (the
        // paper's launch: motor first, engine soon).
        let engine_ready =
            m.engine_speed >= READY_SHARE_OF_IDLE * self.plant.idle_speed && m.gear > 0;
        let s = if engine_on && !engine_ready && s.p_req > 0.0 {
            Split {
                p_m: s.p_req.min(p_m_max),
                ..s
            }
        } else {
            s
        };
        // Until then the engine idles: torque in neutral would only race it and be lost in
        // the clutch that engages the gear.
        let (engine_torque, engine_clip) = if engine_on && !engine_ready {
            (0.0, Clip::None)
        } else if engine_on {
            clip(
                engine_torque,
                m.engine_closed_throttle_torque,
                m.engine_max_torque,
            )
        } else {
            (m.engine_closed_throttle_torque, Clip::None)
        };
        let w_m = m.motor_speed.max(w_min);
        let (motor_torque, motor_clip) = clip(s.p_m / w_m, m.motor_min_torque, m.motor_max_torque);
        let brake_torque = -s.p_b / self.wheel_speed(m).max(w_min / 10.0);
        let brake_torque = if s.row == Row::C2 || s.row == Row::C1 {
            brake_torque.min(wheel_brake)
        } else {
            0.0
        };
        // At standstill the driver's holding brake stays on.
        let brake_torque = if m.vehicle_speed < 0.2 && driver.brake > 0.0 {
            wheel_brake
        } else {
            brake_torque
        };
        Commands {
            engine_torque_demand: engine_torque,
            engine_on,
            gear_command: if engine_on { gear } else { 0 },
            motor_torque_request: motor_torque,
            brake_torque,
            road_grade: 0.0,
            split: s,
            driver,
            charge_flag: false,
            engine_clip,
            motor_clip,
        }
    }
}
