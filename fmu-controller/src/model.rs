//! The controller, free of FMI: the drive cycle, the driver, the shift schedule and the power
//! management strategy, turning measured speeds and limits into actuator commands.
//!
//! Pedal meaning depends on the strategy. Conventional: the engine's brake torque between closed
//! throttle (pedal 0, fuel cut) and full load (pedal 1), i.e. pedal × the torque available above
//! closed throttle. Rule-based: a power request `P_req = pedal × (P_e_max + P_m_max)`, split by
//! the paper's rules; the brake pedal asks a wheel torque `brake × F_brake,max × r`, taken as the
//! negative power request `P_req = −T_brake·ω_wheel` of braking mode. Power commands become torque
//! commands through the present shaft speeds and are clipped to the engine and motor envelopes
//! (which include the battery's limits); the outputs say which limit was active.

use crate::cycle::DriveCycle;
use crate::driver::{Driver, DriverCommand, DriverParams, RoadLoad};
use crate::ecms::{Ecms, EcmsParams};
use crate::learned::LearnedRules;
use crate::plant::PlantModel;
use crate::replay::{Replay, ReplayRules};
use crate::rule_based::{split, ChargeFlag, Mode, Row, Split, Thresholds};
use crate::shift::{ShiftSchedule, Shifter};
use serde::{Deserialize, Serialize};

/// The power management strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Strategy {
    Conventional = 1,
    RuleBased = 2,
    /// A dynamic-programming policy table (from `hevesim dp`), replayed in closed loop.
    DpPolicy = 3,
    /// Adaptive ECMS ([`crate::ecms`]): the split of least equivalent fuel power, causal.
    Ecms = 4,
    /// Rules fitted to the DP's decisions ([`crate::learned`]).
    Learned = 5,
}

/// The controller's own settings: the strategy and its parameters, nothing of the plant (that
/// is the [`PlantModel`], from the controller's copies of the plant's parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerParams {
    pub strategy: Strategy,
    pub thresholds: Thresholds,
    /// Once started, the hybrid's engine runs at least this long [s].
    pub engine_min_on_time: f64,
    /// Speed below which power commands are converted at this speed instead [rad/s].
    pub min_conversion_speed: f64,
    /// Pedal and brake come from [`Measurements`] instead of the driver following the cycle.
    pub external_driver: bool,
    /// The policy the dp_policy strategy replays.
    pub dp_policy: Option<fmi_export::Shared<crate::policy::DpPolicy>>,
    /// Engine power added per unit of SOC below the DP's planned SOC while the engine runs
    /// [W]: pulls the full model back onto the plan its simplified model could not foresee.
    pub dp_soc_gain: f64,
    /// Replay the DP's own trajectory stage by stage, whatever the SOC, without the SOC
    /// correction: the plan's decisions fed open loop into the truck, which separates what the
    /// simplified model gets wrong from what the closed loop corrects.
    pub dp_open_loop: bool,
    /// How far from the plan's SOC the replay still follows the plan's own decisions; beyond
    /// it the policy table's [1].
    pub dp_plan_band: f64,
    /// The ECMS strategy's settings.
    pub ecms: EcmsParams,
    /// The learned rules' thresholds and power law.
    pub learned: LearnedRules,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            strategy: Strategy::Conventional,
            thresholds: Thresholds::default(),
            engine_min_on_time: 3.0,
            min_conversion_speed: 10.0,
            external_driver: false,
            dp_policy: None,
            dp_soc_gain: 1.0e7,
            dp_open_loop: false,
            dp_plan_band: 0.02,
            ecms: EcmsParams::default(),
            learned: LearnedRules::default(),
        }
    }
}

/// A started engine is asked for torque once it turns at this share of its idle speed (and its
/// gear is in): the governor has it, and torque will not stall it [1].
pub const READY_SHARE_OF_IDLE: f64 = 0.9;

/// What the controller measures.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurements {
    pub vehicle_speed: f64,
    /// Distance the vehicle has travelled [m]: where it is on the route.
    pub vehicle_distance: f64,
    pub engine_speed: f64,
    /// Engine's steady full-load torque at its speed [N·m].
    pub engine_max_torque: f64,
    /// Engine's closed-throttle torque at its speed, ≤ 0 [N·m].
    pub engine_closed_throttle_torque: f64,
    pub output_speed: f64,
    /// Gear the transmission has engaged (0 in neutral or while shifting).
    pub gear: u8,
    pub motor_speed: f64,
    pub soc: f64,
    pub motor_max_torque: f64,
    pub motor_min_torque: f64,
    /// Pedal of an external driver [0, 1] (used only with `external_driver`).
    pub pedal: f64,
    /// Brake pedal of an external driver [0, 1] (used only with `external_driver`).
    pub brake: f64,
    /// A supervisor's decision for the DP replay's present stage, coded as the policy codes
    /// its decisions (none: the replay decides).
    pub dp_command: Option<u16>,
}

/// Which limit clipped a torque command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Clip {
    #[default]
    None = 0,
    /// The upper limit (engine full load; motor envelope or battery discharge).
    Upper = 1,
    /// The lower limit (engine closed throttle; motor generating envelope or battery charge).
    Lower = 2,
}

/// The controller's commands and what it decided on.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Commands {
    pub engine_torque_demand: f64,
    pub engine_on: bool,
    pub gear_command: u8,
    pub motor_torque_request: f64,
    pub brake_torque: f64,
    /// Grade angle of the road where the vehicle is, positive uphill [rad].
    pub road_grade: f64,
    pub split: Split,
    pub driver: DriverCommand,
    pub charge_flag: bool,
    pub engine_clip: Clip,
    pub motor_clip: Clip,
}

/// The controller's memory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    pub params: ControllerParams,
    /// The plant as the controller knows it.
    pub plant: PlantModel,
    /// The cycle, shared (read-only) with snapshots and copies.
    cycle: fmi_export::Shared<DriveCycle>,
    driver: Driver,
    shifter: Shifter,
    charge_flag: ChargeFlag,
    engine_on_since: Option<f64>,
    launched: bool,
    /// The DP policy's replay: the present stage's decision and what the replay has done.
    replay: Replay,
    ecms: Ecms,
    /// The first number of this step's decision that was not finite, named (see
    /// [`Controller::take_fault`]).
    #[serde(skip)]
    fault: Option<String>,
}

/// The part of the controller a step changes ([`Controller::dynamics`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerDynamics {
    driver: f64,
    shifter: (u8, f64),
    charge_flag: ChargeFlag,
    engine_on_since: Option<f64>,
    launched: bool,
    replay: Replay,
    ecms: Ecms,
}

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
    /// A controller of `plant` for `cycle`; refuses the DP strategy until its policy exists.
    pub fn new(
        params: ControllerParams,
        plant: PlantModel,
        driver: DriverParams,
        schedule: ShiftSchedule,
        cycle: impl Into<fmi_export::Shared<DriveCycle>>,
    ) -> Result<Self, String> {
        if params.strategy == Strategy::DpPolicy && params.dp_policy.is_none() {
            return Err("strategy dp_policy needs a policy: set dp_policy_file to a file written by `hevesim dp --policy`".into());
        }
        let t = &params.thresholds;
        if !(t.soc_min < t.soc_max && t.p_e_on < t.p_m_a) {
            return Err(format!(
                "need soc_min < soc_max and p_e_on < p_m_a: soc {} to {}, p_e_on {} W, p_m_a {} W",
                t.soc_min, t.soc_max, t.p_e_on, t.p_m_a
            ));
        }
        let road = RoadLoad {
            mass: plant.mass,
            effective_mass: plant.effective_mass,
            aero_coefficient: plant.aero_coefficient,
            rolling_resistance: plant.rolling_resistance,
        };
        Ok(Controller {
            params,
            plant,
            cycle: cycle.into(),
            driver: Driver::new(driver, road),
            shifter: Shifter::new(schedule, 1),
            charge_flag: ChargeFlag(false),
            engine_on_since: None,
            launched: false,
            replay: Replay::default(),
            ecms: Ecms::default(),
            fault: None,
        })
    }

    /// The cycle followed.
    pub fn cycle(&self) -> &DriveCycle {
        &self.cycle
    }

    /// What a step changes: the driver's integrator, the schedule's and the strategies' memory.
    pub fn dynamics(&self) -> ControllerDynamics {
        ControllerDynamics {
            driver: self.driver.integral(),
            shifter: self.shifter.memory(),
            charge_flag: self.charge_flag,
            engine_on_since: self.engine_on_since,
            launched: self.launched,
            replay: self.replay.clone(),
            ecms: self.ecms.clone(),
        }
    }

    /// Whether the controller's memory is one its step can go on from ([`fmi_export::FmuModel::check_state`]):
    /// the schedule's gear 1–4, finite integrators and times, a replayed decision of the
    /// policy it replays.
    pub fn check_state(&self) -> Result<(), String> {
        self.shifter.check()?;
        fmi_export::finite_state(&[
            ("driver's integrator", self.driver.integral()),
            ("engine's start time", self.engine_on_since.unwrap_or(0.0)),
        ])?;
        self.ecms.check()?;
        self.replay.check(self.params.dp_policy.as_deref())
    }

    /// Puts the controller back where [`Self::dynamics`] found it.
    pub fn restore(&mut self, d: ControllerDynamics) {
        self.driver.restore(d.driver);
        self.shifter.restore(d.shifter);
        self.charge_flag = d.charge_flag;
        self.engine_on_since = d.engine_on_since;
        self.launched = d.launched;
        self.replay = d.replay;
        self.ecms = d.ecms;
        self.fault = None;
    }

    /// The first number of the last step's decision that was not finite (the ECMS factor, an
    /// engine power a strategy computed, a torque command), named with its value; the step
    /// then commanded 0 for it. The FMU turns it into an error.
    pub fn take_fault(&mut self) -> Option<String> {
        self.fault.take()
    }

    /// `x` where it is finite; 0 otherwise, with the fault recorded under `what`.
    fn finite(&mut self, what: &str, x: f64) -> f64 {
        if x.is_finite() {
            return x;
        }
        if self.fault.is_none() {
            self.fault = Some(format!("{what} is {x}"));
        }
        0.0
    }

    /// The DP policy's replay: the stages it decided on and off the plan (all 0 under the
    /// other strategies).
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    fn wheel_speed(&self, m: &Measurements) -> f64 {
        m.vehicle_speed / self.plant.wheel_radius
    }

    /// Power of full pedal [W]: the engine's rating in the conventional truck; the engine's
    /// and the motor's in the hybrid, whatever its strategy (the paper's P_e,max + P_m,max).
    pub fn full_pedal_power(&self) -> f64 {
        match self.params.strategy {
            Strategy::Conventional => self.plant.engine_max_power,
            _ => self.plant.engine_max_power + self.plant.motor_max_power,
        }
    }

    /// Wheel force of full pedal now, as the driver expects it [N].
    fn full_force(&self, m: &Measurements) -> f64 {
        crate::driver::full_pedal_force(
            self.full_pedal_power(),
            self.driver.params.driveline_efficiency,
            self.plant.traction_limit,
            m.vehicle_speed,
        )
    }

    /// The driver's pedal and brake at time `t` on a road of `grade` [rad], advancing its
    /// integrator by `h`.
    fn drive(&mut self, t: f64, h: f64, m: &Measurements, grade: f64) -> DriverCommand {
        if self.params.external_driver {
            let cycle_speed = self.cycle.speed(t);
            return DriverCommand {
                pedal: m.pedal.clamp(0.0, 1.0),
                brake: m.brake.clamp(0.0, 1.0),
                cycle_speed,
                speed_error: cycle_speed - m.vehicle_speed,
                saturated: false,
            };
        }
        let full = self.full_force(m);
        if let Some(l) = self.cycle.launch().copied() {
            if t >= l.start {
                self.launched |= m.vehicle_speed >= l.target;
                return if self.launched {
                    self.driver.release(l.target, m.vehicle_speed)
                } else {
                    self.driver.full_pedal(l.target, m.vehicle_speed)
                };
            }
        }
        let preview = self.driver.params.preview;
        self.driver.follow(
            self.cycle.speed(t),
            self.cycle.speed(t + preview),
            m.vehicle_speed,
            grade,
            full,
            h,
        )
    }

    /// Commands for the interval starting at `t` of length `h`.
    pub fn step(&mut self, t: f64, h: f64, m: &Measurements) -> Commands {
        let grade = self.cycle.grade_at(m.vehicle_distance);
        let driver = self.drive(t, h, m, grade);
        let gear = self.shifter.update(
            t,
            m.output_speed,
            &self.plant.ratios,
            driver.pedal,
            m.vehicle_speed,
        );
        let brake_force = self.driver.max_brake_force() * driver.brake;
        let wheel_brake = brake_force * self.plant.wheel_radius;
        let mut c = match self.params.strategy {
            Strategy::RuleBased => self.rule_based(t, m, driver, gear, wheel_brake),
            Strategy::DpPolicy => self.dp_policy(t, m, driver, wheel_brake),
            Strategy::Ecms => self.ecms(t, h, m, driver, gear, wheel_brake),
            Strategy::Learned => self.learned(t, m, driver, gear, wheel_brake),
            _ => self.conventional(m, driver, gear, wheel_brake),
        };
        c.engine_torque_demand = self.finite("the engine torque command", c.engine_torque_demand);
        c.motor_torque_request = self.finite("the motor torque command", c.motor_torque_request);
        c.brake_torque = self.finite("the brake torque command", c.brake_torque);
        // The strategies decide on the demand; the road is the step's, whatever they chose.
        c.road_grade = grade;
        c
    }

    fn conventional(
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
    fn request(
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
    fn engine_state(&mut self, t: f64, wanted: bool) -> bool {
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
    fn ecms(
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
    fn learned(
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
    fn traction_split(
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
    fn actuate_split(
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
    fn split(&self, p_req: f64, charging: bool, p_m_max: f64, p_m_min: f64) -> Split {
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

    fn rule_based(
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
    fn dp_policy(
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

    /// Turns a power split into actuator commands: the engine's torque, the motor's torque from
    /// its power through the shaft speed, the friction brake's share, all within the limits.
    #[allow(clippy::too_many_arguments)]
    fn actuate(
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

/// The minimum on time: when an engine started at `since` (none: it is off) is running at `t`,
/// given whether the strategy `wanted` it on: it starts when wanted and stops only when no
/// longer wanted after running at least `min_on_time` [s]. The controller and the DP's causal
/// runs of the same strategies both hold the engine by it.
pub fn held_on(since: Option<f64>, t: f64, wanted: bool, min_on_time: f64) -> Option<f64> {
    match since {
        Some(since) if !wanted && t - since >= min_on_time => None,
        Some(since) => Some(since),
        None if wanted => Some(t),
        None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_engine_starts_when_wanted_and_runs_its_minimum_on_time() {
        let min = 3.0;
        assert_eq!(held_on(None, 1.0, false, min), None);
        assert_eq!(held_on(None, 1.0, true, min), Some(1.0));
        // No longer wanted: held until 3 s have passed, then off.
        assert_eq!(held_on(Some(1.0), 3.9, false, min), Some(1.0));
        assert_eq!(held_on(Some(1.0), 4.0, false, min), None);
        // Still wanted: runs on, whatever the time.
        assert_eq!(held_on(Some(1.0), 100.0, true, min), Some(1.0));
    }
    use crate::policy::DpPolicy;

    /// A controller driven by external pedals, with the engine at idle and the motor free.
    fn controller(strategy: Strategy, policy: Option<DpPolicy>) -> (Controller, Measurements) {
        let params = ControllerParams {
            strategy,
            external_driver: true,
            dp_policy: policy.map(fmi_export::Shared::new),
            ..Default::default()
        };
        let cycle = DriveCycle::load("udds", std::path::Path::new("../data")).unwrap();
        let c = Controller::new(
            params,
            crate::plant::tests::hybrid(),
            DriverParams::default(),
            ShiftSchedule::default(),
            cycle,
        )
        .unwrap();
        let m = Measurements {
            vehicle_speed: 10.0,
            engine_speed: 150.0,
            engine_max_torque: 500.0,
            engine_closed_throttle_torque: -40.0,
            output_speed: 100.0,
            gear: 2,
            motor_speed: 300.0,
            soc: 0.6,
            motor_max_torque: 200.0,
            motor_min_torque: -200.0,
            ..Default::default()
        };
        (c, m)
    }

    /// Engine on in gear 2 at 100 N·m in every stage, mode and SOC; the plan's SOC is 0.6
    /// throughout.
    fn always_on() -> DpPolicy {
        let (stages, n) = (2, 3);
        DpPolicy {
            provenance: Default::default(),
            dt: 1.0,
            soc_min: 0.4,
            soc_max: 0.8,
            soc_points: n,
            stages,
            torque_levels: vec![0.0, 100.0],
            mode_gears: vec![0, 2],
            decision: vec![3; stages * 2 * n],
            planned_soc: vec![0.6; stages + 1],
            planned: vec![3; stages],
        }
    }

    #[test]
    fn a_started_engine_idles_until_its_gear_is_in_while_the_motor_covers() {
        let (mut c, mut m) = controller(Strategy::RuleBased, None);
        m.pedal = 0.5;
        m.gear = 0;
        let shifting = c.step(0.0, 0.01, &m);
        assert!(shifting.engine_on);
        assert_eq!(shifting.engine_torque_demand, 0.0);
        let p_m_max = c.plant.motor_max_power;
        assert_eq!(shifting.split.p_m, shifting.split.p_req.min(p_m_max));
        m.gear = 2;
        let engaged = c.step(0.01, 0.01, &m);
        assert!(engaged.engine_torque_demand > 100.0);
        assert!(engaged.split.p_m < shifting.split.p_m);
    }

    #[test]
    fn the_dp_replay_keeps_a_running_engine_on_through_a_brake_touch() {
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
        m.brake = 0.05;
        let cmd = c.step(0.5, 0.01, &m);
        assert!(cmd.engine_on, "the policy, not the brake, stops the engine");
        assert_eq!(cmd.engine_torque_demand, m.engine_closed_throttle_torque);
        assert!(cmd.motor_torque_request < 0.0, "the motor regenerates");
    }

    #[test]
    fn the_dp_replay_steps_through_the_plans_modes_once_a_stage() {
        // Modes: 0 off, 1 starting in gear 2, 2 running in gear 2. From off the policy starts the
        // engine at level 1, a start runs on at closed throttle (level 0), running it stops.
        let (stages, n, levels) = (4, 3, 2);
        let next = [levels + 1, 2 * levels, 0];
        let mut p = always_on();
        p.stages = stages;
        p.mode_gears = vec![0, 2, 2];
        p.decision = (0..stages * 3 * n)
            .map(|i| next[(i / n) % 3] as u16)
            .collect();
        // A plan no SOC is near: the table decides (and no correction toward that plan).
        p.planned_soc = vec![0.0; stages + 1];
        p.planned = vec![3; stages];
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
        c.params.dp_soc_gain = 0.0;
        m.pedal = 0.3;
        let mut seen = Vec::new();
        for step in 0..400 {
            let cmd = c.step(step as f64 * 0.01, 0.01, &m);
            if step % 100 == 50 {
                seen.push((cmd.engine_on, cmd.gear_command, cmd.engine_torque_demand));
            }
        }
        let closed = m.engine_closed_throttle_torque;
        assert!(seen[0].0, "stage 0 starts the engine");
        assert!(seen[0].2 > 50.0, "{seen:?}");
        assert_eq!(seen[1], (true, 2, closed), "then closed throttle, in gear");
        assert_eq!((seen[2].0, seen[2].1), (false, 0), "then it stops: neutral");
        assert!(seen[3].0, "and starts again");
    }

    #[test]
    fn the_dp_replay_decides_once_a_stage_at_the_soc_it_starts_at() {
        // Stage 0 from off: at SOC 0.4 start in gear 2 (level 1), at 0.6 and 0.8 stay off.
        let mut p = always_on();
        let (n, levels) = (3, 2);
        p.decision = vec![0; p.stages * 2 * n];
        p.decision[0] = (levels + 1) as u16;
        // Stage 1 from off: the same, at index (1 · 2 modes + 0) · 3 SOC points + 0.
        p.decision[2 * n] = (levels + 1) as u16;
        // A plan no SOC is near: the table decides.
        p.planned_soc = vec![0.0; p.stages + 1];
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
        m.pedal = 0.3;
        m.soc = 0.6;
        assert!(
            !c.step(0.1, 0.01, &m).engine_on,
            "decided off at the stage's start"
        );
        m.soc = 0.4;
        assert!(
            !c.step(0.5, 0.01, &m).engine_on,
            "a SOC change inside the stage does not move its decision"
        );
        // The next stage decides anew, at the SOC it starts at (0.4), from the mode the stage
        // before ended in (off).
        assert!(c.step(1.0, 0.01, &m).engine_on);
        assert_eq!(c.replay().off_plan_stages(), 0);
    }

    /// A memory the step cannot go on from (a gear the gearbox lacks, which the shift schedule
    /// would index past its lines with; a NaN integrator; a replayed mode the policy lacks) is
    /// refused by the check fmi2DeSerializeFMUstate and every step make (issue 41, item 9).
    #[test]
    fn a_controller_memory_the_step_cannot_go_on_from_is_refused() {
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
        m.pedal = 0.3;
        c.step(0.1, 0.01, &m);
        assert_eq!(c.check_state(), Ok(()));
        let sound = c.dynamics();
        for gear in [0, 5] {
            c.shifter.restore((gear, 0.0));
            let e = c.check_state().unwrap_err();
            assert!(e.contains(&format!("gear {gear} is not one of 1-4")), "{e}");
        }
        c.restore(sound.clone());
        c.driver.restore(f64::NAN);
        let e = c.check_state().unwrap_err();
        assert!(e.contains("driver's integrator is NaN"), "{e}");
        c.restore(sound.clone());
        let decided = c.replay.decided.as_mut().unwrap();
        decided.command.mode = 99;
        let e = c.check_state().unwrap_err();
        assert!(
            e.contains("mode 99") && e.contains("outside the policy"),
            "{e}"
        );
        c.restore(sound);
        assert_eq!(c.check_state(), Ok(()));
    }

    #[test]
    fn every_hybrid_strategy_asks_the_engines_and_the_motors_power_at_full_pedal() {
        for strategy in [
            Strategy::RuleBased,
            Strategy::DpPolicy,
            Strategy::Ecms,
            Strategy::Learned,
        ] {
            let (c, _) = controller(strategy, Some(always_on()));
            let p = &c.plant;
            assert_eq!(
                c.full_pedal_power(),
                p.engine_max_power + p.motor_max_power,
                "{strategy:?}"
            );
        }
        let (c, _) = controller(Strategy::Conventional, None);
        assert_eq!(c.full_pedal_power(), c.plant.engine_max_power);
    }

    #[test]
    fn a_number_that_overflows_in_a_decision_is_named_and_commands_nothing() {
        let (mut c, mut m) = controller(Strategy::Ecms, None);
        m.pedal = 0.5;
        assert!(c.take_fault().is_none());
        let before = c.dynamics();
        // A SOC no FMU input takes (fmi2SetReal bounds it), as a corrupt state might hold it.
        m.soc = -1e308;
        let cmd = c.step(0.0, 0.01, &m);
        let fault = c.take_fault().expect("a fault");
        assert_eq!(fault, "the ECMS equivalence factor is inf");
        assert!(cmd.motor_torque_request.is_finite() && cmd.engine_torque_demand.is_finite());
        c.restore(before.clone());
        assert_eq!(c.dynamics(), before, "put back as it was");
    }

    #[test]
    fn on_its_plan_the_replay_takes_the_plans_decision_off_it_the_tables_and_says_where() {
        // The table: the engine off everywhere; the plan: on in gear 2 at 100 N·m.
        let mut p = always_on();
        p.decision = vec![0; p.decision.len()];
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
        m.pedal = 0.3;
        assert!(c.step(0.0, 0.01, &m).engine_on, "on the plan: its decision");
        assert_eq!(c.replay().followed_stages(), 1);
        // The next stage begins 0.03 below the plan's SOC, beyond the 0.02 band.
        m.soc = 0.57;
        assert!(
            !c.step(1.0, 0.01, &m).engine_on,
            "off the plan: the table's"
        );
        assert_eq!(c.replay().parted_at(), Some(1));
        // A supervisor's decision wins over both, without the SOC correction.
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
        m.pedal = 0.3;
        m.soc = 0.5;
        m.dp_command = Some(0);
        assert!(
            !c.step(0.0, 0.01, &m).engine_on,
            "the supervisor's engine off"
        );
        m.dp_command = Some(3);
        let cmd = c.step(1.0, 0.01, &m);
        assert!(cmd.engine_on && (cmd.engine_torque_demand - 100.0).abs() < 1e-9);
        assert_eq!(c.replay().parted_at(), None);
    }

    #[test]
    fn a_replay_past_the_policys_last_stage_has_left_its_plan_and_says_where() {
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
        m.pedal = 0.3;
        for t in [0.0, 1.0] {
            c.step(t, 0.01, &m);
        }
        assert_eq!(c.replay().parted_at(), None);
        // The policy has two stages, ending at 2 s (still its last); the cycle goes on.
        c.step(2.0, 0.01, &m);
        assert_eq!(c.replay().parted_at(), None);
        let cmd = c.step(2.01, 0.01, &m);
        assert!(cmd.engine_on, "the last stage's table decision");
        assert_eq!(c.replay().parted_at(), Some(2));
        assert_eq!(c.replay().off_plan_stages(), 1);
        c.step(3.0, 0.01, &m);
        assert_eq!(
            c.replay().off_plan_stages(),
            2,
            "every stage past the end counts"
        );
    }

    #[test]
    fn the_dp_replay_adds_engine_power_in_proportion_to_the_soc_behind_plan() {
        let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
        m.pedal = 0.3;
        let on_plan = c.step(0.5, 0.01, &m);
        assert_eq!(on_plan.engine_torque_demand, 100.0);
        // The SOC behind the plan at a stage's start is held over the stage.
        m.soc = 0.599;
        let behind = c.step(1.0, 0.01, &m);
        let extra = (behind.engine_torque_demand - 100.0) * m.engine_speed;
        assert!((extra - 1e7 * 0.001).abs() < 1e-6, "{extra} W");
        assert!(behind.split.p_m < on_plan.split.p_m, "the motor takes less");
        m.soc = 0.6;
        let held = c.step(1.5, 0.01, &m);
        assert_eq!(held.engine_torque_demand, behind.engine_torque_demand);
    }
}
