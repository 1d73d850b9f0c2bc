//! How each strategy splits the driver's request between the engine, the motor and the
//! friction brakes: the conventional truck's pedal, the paper's rules, the DP policy's replay,
//! adaptive ECMS and the rules learned from the DP.

use super::*;

impl Controller {
    pub(super) fn conventional(
        &self,
        m: &Measurements,
        driver: DriverCommand,
        gear: u8,
        wheel_brake: f64,
    ) -> Commands {
        let (closed, full) = (m.engine_closed_throttle_torque, m.engine_max_torque);
        let demand = closed + driver.pedal * (full - closed);
        let mode = if driver.brake > 0.0 {
            Mode::Braking
        } else {
            Mode::Conventional
        };
        let p_req = if driver.brake > 0.0 {
            -wheel_brake * self.wheel_speed(m)
        } else {
            demand.max(0.0) * m.engine_speed
        };
        Commands {
            engine_torque_demand: demand,
            engine_on: true,
            gear_command: gear,
            motor_torque_request: 0.0,
            brake_torque: wheel_brake,
            road_grade: 0.0,
            split: Split {
                p_req,
                p_tot: p_req,
                p_e: demand * m.engine_speed,
                p_m: 0.0,
                p_b: p_req.min(0.0),
                mode,
                row: Row::Coast,
            },
            driver,
            charge_flag: false,
            engine_clip: if driver.pedal >= 1.0 {
                Clip::Upper
            } else {
                Clip::None
            },
            motor_clip: Clip::None,
        }
    }

    /// The power request from the driver: pedal × (P_e_max + P_m_max), or the brake's wheel
    /// torque as a negative power; and the motor's power window now.
    pub(super) fn request(
        &self,
        m: &Measurements,
        driver: DriverCommand,
        wheel_brake: f64,
    ) -> (f64, f64, f64) {
        let p_req = if driver.brake > 0.0 {
            -wheel_brake * self.wheel_speed(m)
        } else {
            driver.pedal * self.full_pedal_power()
        };
        let w_m = m.motor_speed.max(self.params.min_conversion_speed);
        let p_m_max = self.plant.motor_max_power.min(m.motor_max_torque * w_m);
        let p_m_min = self
            .plant
            .motor_min_power
            .max(m.motor_min_torque * m.motor_speed.max(0.0));
        (p_req, p_m_max, p_m_min)
    }

    /// Keeps the engine on while it is `wanted` and at least engine_min_on_time once started;
    /// whether it is on now.
    pub(super) fn engine_state(&mut self, t: f64, wanted: bool) -> bool {
        self.engine_on_since = held_on(
            self.engine_on_since,
            t,
            wanted,
            self.params.engine_min_on_time,
        );
        self.engine_on_since.is_some()
    }

    /// Adaptive ECMS: the equivalence factor from the SOC error, then the split of the request
    /// of least fuel power + factor × motor electrical power at the engine's speed in `gear`;
    /// braking as in the rule table.
    pub(super) fn ecms(
        &mut self,
        t: f64,
        h: f64,
        m: &Measurements,
        driver: DriverCommand,
        gear: u8,
        wheel_brake: f64,
    ) -> Commands {
        let factor = self.ecms.factor(&self.params.ecms, m.soc, h);
        let factor = self.finite("the ECMS equivalence factor", factor);
        let running = self.engine_on_since.is_some();
        self.traction_split(
            t,
            m,
            driver,
            gear,
            wheel_brake,
            |p, plant, p_req, p_m_max, p_m_min| {
                // The gear's input speed: the converter's turbine if the engine drives.
                let w_t = m.output_speed * plant.ratios[usize::from(gear.clamp(1, 4)) - 1];
                let w_m = m.motor_speed.max(p.min_conversion_speed);
                let c = Ecms::choose(
                    &plant.maps,
                    plant.idle_speed,
                    &p.ecms,
                    running,
                    factor,
                    p_req,
                    w_t,
                    w_m,
                    p_m_max,
                    p_m_min,
                    plant.engine_max_power,
                );
                (c.p_e, c.p_m)
            },
        )
    }

    /// The rules learned from the DP: the engine on above a power line that moves with SOC
    /// (and above a speed), its power a linear law of the request and the SOC error, the motor
    /// the rest within its limits; braking as in the rule table.
    pub(super) fn learned(
        &mut self,
        t: f64,
        m: &Measurements,
        driver: DriverCommand,
        gear: u8,
        wheel_brake: f64,
    ) -> Commands {
        self.traction_split(
            t,
            m,
            driver,
            gear,
            wheel_brake,
            |p, plant, p_req, p_m_max, p_m_min| {
                let p_e = p.learned.engine_share(
                    p_req,
                    m.vehicle_speed,
                    m.soc,
                    (p_m_min, p_m_max),
                    plant.engine_max_power,
                );
                (p_e, p_req - p_e)
            },
        )
    }

    /// A strategy that decides only traction: `traction` gives the engine and motor powers for
    /// a request above 0 (with the motor's window), braking and coasting follow the rule table;
    /// the engine keeps its minimum on time; the split becomes actuator commands.
    pub(super) fn traction_split(
        &mut self,
        t: f64,
        m: &Measurements,
        driver: DriverCommand,
        gear: u8,
        wheel_brake: f64,
        traction: impl FnOnce(&ControllerParams, &PlantModel, f64, f64, f64) -> (f64, f64),
    ) -> Commands {
        let (p_req, p_m_max, p_m_min) = self.request(m, driver, wheel_brake);
        let s = if p_req <= 0.0 {
            self.split(p_req, false, p_m_max, p_m_min)
        } else {
            let (p_e, p_m) = traction(&self.params, &self.plant, p_req, p_m_max, p_m_min);
            let what = match self.params.strategy {
                Strategy::Ecms => "ECMS's engine power",
                _ => "the learned rules' engine power",
            };
            let p_e = self.finite(what, p_e);
            Split {
                p_req,
                p_tot: p_req,
                p_e,
                p_m,
                p_b: 0.0,
                mode: if p_m < 0.0 {
                    Mode::Charging
                } else {
                    Mode::Normal
                },
                row: Row::Coast,
            }
        };
        self.actuate_split(t, m, driver, s, gear, p_m_max, wheel_brake)
    }

    /// A split as actuator commands, the engine on while the split gives it power and at least
    /// engine_min_on_time once started, at the torque of its power at its present speed.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn actuate_split(
        &mut self,
        t: f64,
        m: &Measurements,
        driver: DriverCommand,
        s: Split,
        gear: u8,
        p_m_max: f64,
        wheel_brake: f64,
    ) -> Commands {
        let engine_on = self.engine_state(t, s.p_e > 0.0);
        let w_e = m.engine_speed.max(self.params.min_conversion_speed);
        self.actuate(
            m,
            driver,
            s,
            engine_on,
            s.p_e / w_e,
            gear,
            p_m_max,
            wheel_brake,
        )
    }

    /// The paper's rule table on this truck's engine rating and the motor's window now.
    pub(super) fn split(&self, p_req: f64, charging: bool, p_m_max: f64, p_m_min: f64) -> Split {
        let t = &self.params.thresholds;
        split(
            p_req,
            charging,
            t,
            self.plant.engine_max_power,
            p_m_max,
            p_m_min,
        )
    }

    pub(super) fn rule_based(
        &mut self,
        t: f64,
        m: &Measurements,
        driver: DriverCommand,
        gear: u8,
        wheel_brake: f64,
    ) -> Commands {
        let (p_req, p_m_max, p_m_min) = self.request(m, driver, wheel_brake);
        let charging = self.charge_flag.update(m.soc, &self.params.thresholds);
        let s = self.split(p_req, charging, p_m_max, p_m_min);
        let mut c = self.actuate_split(t, m, driver, s, gear, p_m_max, wheel_brake);
        c.charge_flag = charging;
        c
    }

    /// The dynamic-programming policy in closed loop: engine torque, on/off and gear decided
    /// once a stage ([`Replay::decide`]: the plan's decision while the replay is on the plan,
    /// the policy table's from the SOC at the stage's start and the DP mode of the stage
    /// before off it), the engine's power corrected for the SOC the stage began behind the
    /// plan; the motor supplies the rest of the driver's request; braking as in the rule
    /// table (the paper: both strategies brake alike).
    pub(super) fn dp_policy(
        &mut self,
        t: f64,
        m: &Measurements,
        driver: DriverCommand,
        wheel_brake: f64,
    ) -> Commands {
        let (p_req, p_m_max, p_m_min) = self.request(m, driver, wheel_brake);
        let policy = self
            .params
            .dp_policy
            .clone()
            .expect("checked when the controller was built");
        let rules = ReplayRules {
            open_loop: self.params.dp_open_loop,
            plan_band: self.params.dp_plan_band,
        };
        let decided = self.replay.decide(&policy, t, m.soc, m.dp_command, rules);
        let cmd = decided.command;
        let s = if p_req < 0.0 {
            self.split(p_req, false, p_m_max, p_m_min)
        } else {
            let p_e = match cmd.engine_torque {
                Some(torque) if cmd.engine_on => {
                    let p_e = torque * m.engine_speed + self.params.dp_soc_gain * decided.behind;
                    self.finite("the DP replay's engine power", p_e).max(0.0)
                }
                _ => 0.0,
            };
            Split {
                p_req,
                p_tot: p_req,
                p_e,
                p_m: p_req - p_e,
                p_b: 0.0,
                mode: Mode::Normal,
                row: Row::Coast,
            }
        };
        // Braking with the engine on (the driver's brake may come a moment before or after the
        // DP's braking stage), or the policy's closed throttle: the engine stays on at closed
        // throttle and the policy alone decides when it stops.
        let w_e = m.engine_speed.max(self.params.min_conversion_speed);
        let engine_torque = if p_req < 0.0 || cmd.engine_torque.is_none() {
            m.engine_closed_throttle_torque
        } else {
            s.p_e / w_e
        };
        self.actuate(
            m,
            driver,
            s,
            cmd.engine_on,
            engine_torque,
            cmd.gear,
            p_m_max,
            wheel_brake,
        )
    }
}
