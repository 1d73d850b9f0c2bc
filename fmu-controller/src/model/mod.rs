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

//!
//! [`strategies`] holds how each strategy splits the driver's request; [`actuate`] how a split
//! becomes torque commands within the limits; this file the controller's state and its step.

mod actuate;
mod strategies;
#[cfg(test)]
mod tests;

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
