//! The controller as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Controller`] model. The drive cycle is one of its parameters, so the six-FMU truck is a
//! closed system with no external inputs.

use crate::cycle::{DriveCycle, BUILT_IN};
use crate::driver::DriverParams;
use crate::model::{Commands, Controller, ControllerParams, Measurements, Strategy};
use crate::plant::{PlantCopies, PlantModel};
use crate::rule_based::Thresholds;
use crate::shift::ShiftSchedule;
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// FMU state: parameters, inputs, the controller once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerFmu {
    resources: PathBuf,
    params: ControllerParams,
    driver: DriverParams,
    upshift_full_load_speed: f64,
    shift_min_interval: f64,
    strategy: i32,
    driver_mode: i32,
    cycle: String,
    end_at_cycle_end: bool,
    dp_policy_file: String,
    pub(crate) copies: PlantCopies,
    m: Measurements,
    controller: Option<Controller>,
    /// The cycle and the DP policy as loaded, by the name or path they were loaded from (not
    /// part of a state: the controller it built holds them).
    #[serde(skip)]
    loaded_cycle: fmi_export::Kept<DriveCycle>,
    #[serde(skip)]
    loaded_policy: fmi_export::Kept<crate::policy::DpPolicy>,
    cycle_duration: f64,
    /// The cycle's route: total climb and descent [m].
    route_climb: (f64, f64),
    out: Commands,
}

impl ControllerFmu {
    /// The power management's parameters as set: the DP plans with the truck's own minimum on
    /// time, and compares with its own thresholds.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The plant as the controller knows it, from its copies of the plant's parameters;
    /// `None` before initialization.
    pub fn plant(&self) -> Option<&PlantModel> {
        self.controller.as_ref().map(|c| &c.plant)
    }

    /// The driver's own settings as set: a strategy on the DP's model reckons its request as
    /// this driver would.
    pub fn driver(&self) -> &DriverParams {
        &self.driver
    }

    /// The shift schedule the controller shifts by, once initialized: the DP's causal runner
    /// shifts by the very schedule the truck does.
    pub fn schedule(&self) -> Result<ShiftSchedule, String> {
        let plant = self
            .plant()
            .ok_or("the controller's shift schedule: not initialized")?;
        self.schedule_of(plant)
    }

    /// ADVISOR's schedule over `plant`'s engine map, with the full-load upshift speed and the
    /// shortest interval as set.
    fn schedule_of(&self, plant: &PlantModel) -> Result<ShiftSchedule, String> {
        ShiftSchedule::advisor(
            plant.engine_map_speeds,
            self.upshift_full_load_speed,
            self.shift_min_interval,
        )
    }
}

impl crate::plant::HoldsCopies for ControllerFmu {
    fn copies(&self) -> &PlantCopies {
        &self.copies
    }

    fn copies_mut(&mut self) -> &mut PlantCopies {
        &mut self.copies
    }
}

impl FmuModel for ControllerFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Controller",
            model_identifier: "hevesim_controller",
            description: "Driver (IVS speed follower with feed-forward and anti-windup PI), drive cycles (UDDS/FUDS, \
                          heavy-duty UDDS, HWFET, the long-haul route with grade, 0-60 and 30-50 mph launches, or a user CSV, \
                          with the road's grade given to the vehicle at the distance it has travelled), the ADVISOR speed/load shift \
                          schedule, and the power management: conventional, the paper's rule-based strategy, a DP policy's \
                          replay, or adaptive ECMS (with its own copies of the engine and motor maps)",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[
                "cycle_udds_1hz.csv",
                "cycle_udds_hdv_1hz.csv",
                "cycle_hwfet_1hz.csv",
                "cycle_long_haul_grade_1hz.csv",
                fmu_engine::DEFAULT_FUEL_MAP,
                fmu_engine::DEFAULT_TORQUE_CURVES,
                fmu_motor::DEFAULT_EFFICIENCY,
                fmu_motor::DEFAULT_LIMITS,
                fmu_driveline::CONVERTER_DRIVE_TABLE,
                fmu_driveline::CONVERTER_COAST_TABLE,
            ],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        signals(&d)
            .into_iter()
            .chain(strategy_parameters(&d))
            .chain(rule_and_driver_parameters(&d))
            .chain(crate::plant::declare::<Self>())
            .collect()
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        Ok(ControllerFmu {
            resources: resources.to_owned(),
            params: ControllerParams::default(),
            driver: DriverParams::default(),
            upshift_full_load_speed: crate::shift::FULL_LOAD_UPSHIFT,
            shift_min_interval: crate::shift::MIN_INTERVAL,
            strategy: 1,
            driver_mode: 1,
            cycle: String::new(),
            end_at_cycle_end: false,
            dp_policy_file: String::new(),
            copies: PlantCopies::default(),
            m: Measurements::default(),
            controller: None,
            loaded_cycle: fmi_export::Kept::default(),
            loaded_policy: fmi_export::Kept::default(),
            cycle_duration: 0.0,
            route_climb: (0.0, 0.0),
            out: Commands::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.controller
            .as_ref()
            .map_or(Ok(()), Controller::check_state)
    }

    fn initialize(&mut self, start_time: f64, log: &LogSink) -> Result<(), String> {
        // The controller of an earlier initialization goes first, so that it and the new one
        // never hold their tables at once.
        self.controller = None;
        let cycle = self
            .loaded_cycle
            .get(&self.cycle, || {
                DriveCycle::load(&self.cycle, &self.resources)
            })?
            .0;
        self.cycle_duration = cycle.duration;
        self.route_climb = cycle
            .route
            .as_ref()
            .map_or((0.0, 0.0), |r| r.climb_and_descent());
        log.event(|| {
            format!(
                "cycle {} ({} s); built-ins: {:?}",
                cycle.name,
                cycle.duration,
                BUILT_IN.iter().map(|b| b.0).collect::<Vec<_>>()
            )
        });
        self.params.strategy = match self.strategy {
            2 => Strategy::RuleBased,
            3 => Strategy::DpPolicy,
            4 => Strategy::Ecms,
            5 => Strategy::Learned,
            _ => Strategy::Conventional,
        };
        self.params.external_driver = self.driver_mode == 2;
        self.params.dp_policy = if self.strategy == 3 && !self.dp_policy_file.is_empty() {
            let file = std::path::Path::new(&self.dp_policy_file);
            Some(
                self.loaded_policy
                    .get(&self.dp_policy_file, || crate::policy::DpPolicy::read(file))?
                    .0,
            )
        } else {
            None
        };
        if let Some(p) = &self.params.dp_policy {
            let ours = cycle.fingerprint();
            if p.provenance.cycle != ours {
                return Err(format!(
                    "dp_policy_file {} was solved for the cycle {} (fingerprint {}), not for {} ({ours}): solve it again with `hevesim dp --cycle {} --policy FILE`",
                    self.dp_policy_file, p.provenance.cycle_name, p.provenance.cycle, cycle.name, self.cycle
                ));
            }
        }
        let plant = self
            .copies
            .model(&self.resources)
            .map_err(|e| format!("the controller's model of the plant: {e}"))?;
        let schedule = self.schedule_of(&plant)?;
        let mut c = Controller::new(
            self.params.clone(),
            plant,
            self.driver.clone(),
            schedule,
            cycle,
        )?;
        self.out = c.step(start_time, 0.0, &self.m);
        self.controller = Some(c);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &LogSink) -> Result<(), StepError> {
        let c = self
            .controller
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        if self.end_at_cycle_end && t + h > self.cycle_duration * (1.0 + 1e-12) {
            return Err(StepError::Terminate(format!(
                "the drive cycle ends at {} s",
                self.cycle_duration
            )));
        }
        let before = (
            self.out.split.mode,
            self.out.engine_on,
            self.out.gear_command,
        );
        let dynamics = c.dynamics();
        let out = c.step(t + h, h, &self.m);
        if let Some(fault) = c.take_fault() {
            c.restore(dynamics);
            return Err(StepError::Error(format!(
                "at t = {} s {fault} (vehicle speed {} m/s, engine speed {} rad/s, SOC {}); the controller is left as it was before the step",
                t + h,
                self.m.vehicle_speed,
                self.m.engine_speed,
                self.m.soc
            )));
        }
        self.out = out;
        let after = (
            self.out.split.mode,
            self.out.engine_on,
            self.out.gear_command,
        );
        if after != before {
            log.event(|| {
                format!(
                    "t={:.2} s: mode {:?} engine_on {} gear {}",
                    t + h,
                    after.0,
                    after.1,
                    after.2
                )
            });
        }
        Ok(())
    }
}

/// The inputs the truck drives and the outputs it reads, in value-reference order.
fn signals(d: &Declare<ControllerFmu>) -> Vec<Variable<ControllerFmu>> {
    vec![
        d.real("vehicle_speed", "m/s", "Vehicle speed [m/s]").input(0.0).display("mph").rw(|m| m.m.vehicle_speed, |m, v| m.m.vehicle_speed = v),
        d.real("vehicle_distance", "m", "Distance the vehicle has travelled: where it is on the cycle's route [m]")
            .input(0.0)
            .display("mi")
            .rw(|m| m.m.vehicle_distance, |m, v| m.m.vehicle_distance = v),
        d.real("engine_speed", "rad/s", "Engine speed [rad/s]").input(83.8).display("rpm").rw(|m| m.m.engine_speed, |m, v| m.m.engine_speed = v),
        d.real("engine_max_torque", "N.m", "Engine's steady full-load torque at its present speed [N.m]")
            .input(500.0)
            .rw(|m| m.m.engine_max_torque, |m, v| m.m.engine_max_torque = v),
        d.real("engine_closed_throttle_torque", "N.m", "Engine's closed-throttle torque at its present speed, <= 0 [N.m]")
            .input(-60.0)
            .rw(|m| m.m.engine_closed_throttle_torque, |m, v| m.m.engine_closed_throttle_torque = v),
        d.real("output_speed", "rad/s", "Transmission output speed [rad/s]").input(0.0).rw(|m| m.m.output_speed, |m, v| m.m.output_speed = v),
        d.integer("gear", "Gear the transmission has engaged: 0 in neutral or while shifting")
            .input(1)
            .min(0.0)
            .max(4.0)
            .rw(|m| m.m.gear as i32, |m, v| m.m.gear = v.clamp(0, 4) as u8),
        d.real("motor_speed", "rad/s", "Motor shaft speed [rad/s]").input(0.0).display("rpm").rw(|m| m.m.motor_speed, |m, v| m.m.motor_speed = v),
        d.real("soc", "1", "Battery state of charge [1]").input(0.6).rw(|m| m.m.soc, |m, v| m.m.soc = v),
        d.real("motor_max_torque", "N.m", "Largest motor torque allowed now (envelope and battery discharge limit), >= 0 [N.m]")
            .input(0.0)
            .rw(|m| m.m.motor_max_torque, |m, v| m.m.motor_max_torque = v),
        d.real("motor_min_torque", "N.m", "Most negative motor torque allowed now (envelope and battery charge limit), <= 0 [N.m]")
            .input(0.0)
            .rw(|m| m.m.motor_min_torque, |m, v| m.m.motor_min_torque = v),
        d.real("pedal_input", "1", "Accelerator pedal of an external driver, used when driver = external [1]")
            .input(0.0)
            .min(0.0)
            .max(1.0)
            .rw(|m| m.m.pedal, |m, v| m.m.pedal = v),
        d.real("brake_input", "1", "Brake pedal of an external driver, used when driver = external [1]")
            .input(0.0)
            .min(0.0)
            .max(1.0)
            .rw(|m| m.m.brake, |m, v| m.m.brake = v),
        d.real("engine_torque_demand", "N.m", "Brake torque asked of the engine; at or below closed throttle = fuel cut [N.m]")
            .output()
            .ro(|m| m.out.engine_torque_demand),
        d.boolean("engine_on", "Engine fuelled (false = off, transmission in neutral)").output().ro(|m| m.out.engine_on),
        d.integer("gear_command", "Gear asked of the transmission: 0 neutral, 1-4").output().ro(|m| m.out.gear_command as i32),
        d.real("motor_torque_request", "N.m", "Torque asked of the motor, positive propelling [N.m]").output().ro(|m| m.out.motor_torque_request),
        d.real("brake_torque", "N.m", "Friction brake torque asked at the wheels, >= 0 [N.m]").output().ro(|m| m.out.brake_torque),
        d.real("road_grade", "rad", "Grade of the cycle's road at the distance the vehicle has travelled, positive uphill; 0 on a level road [rad]")
            .output()
            .ro(|m| m.out.road_grade),
        d.integer("mode", "Power manager mode: 1 normal, 2 charging, 3 braking, 4 conventional").output().ro(|m| m.out.split.mode as i32),
        d.integer("rule", "Row of the paper's rule table used: 11-14 = A1-A4, 21-23 = B1-B3, 31-32 = C1-C2, 0 none")
            .output()
            .ro(|m| m.out.split.row as i32),
        d.real("power_request", "W", "Power request P_req: from the pedal, negative when braking [W]").output().display("kW").ro(|m| m.out.split.p_req),
        d.real("total_power", "W", "P_tot: the request plus the recharge power when charging [W]").output().display("kW").ro(|m| m.out.split.p_tot),
        d.real("engine_power_command", "W", "Engine power command P_e [W]").output().display("kW").ro(|m| m.out.split.p_e),
        d.real("motor_power_command", "W", "Motor power command P_m, negative generating [W]").output().display("kW").ro(|m| m.out.split.p_m),
        d.real("brake_power_command", "W", "Friction brake power command P_b, <= 0 [W]").output().display("kW").ro(|m| m.out.split.p_b),
        d.real("cycle_speed", "m/s", "Speed the drive cycle asks for now [m/s]").output().display("mph").ro(|m| m.out.driver.cycle_speed),
        d.real("speed_error", "m/s", "Cycle speed minus vehicle speed [m/s]").output().display("mph").ro(|m| m.out.driver.speed_error),
        d.real("pedal", "1", "Driver's accelerator pedal [1]").output().ro(|m| m.out.driver.pedal),
        d.real("brake_pedal", "1", "Driver's brake pedal [1]").output().ro(|m| m.out.driver.brake),
        d.boolean("tracking_saturated", "Full pedal is not enough to follow the cycle").output().ro(|m| m.out.driver.saturated),
        d.boolean("charge_flag", "Rule-based recharge mode flag (set below soc_min, cleared above soc_max)").output().ro(|m| m.out.charge_flag),
        d.integer("engine_limit", "Engine torque command clipped: 0 no, 1 full load, 2 closed throttle").output().ro(|m| m.out.engine_clip as i32),
        d.integer("motor_limit", "Motor torque command clipped: 0 no, 1 upper (envelope or battery), 2 lower").output().ro(|m| m.out.motor_clip as i32),
        d.real("cycle_duration", "s", "End time of the drive cycle [s]").output().ro(|m| m.cycle_duration),
        d.real("route_climb", "m", "Total climb of the cycle's road over the trace's distance; 0 on a level road [m]")
            .output()
            .ro(|m| m.route_climb.0),
        d.real("route_descent", "m", "Total descent of the cycle's road over the trace's distance, >= 0 [m]")
            .output()
            .ro(|m| m.route_climb.1),
        d.real("plant_engine_max_power", "W", "The engine's peak power as the controller's model of the plant has it (from its copies of the engine's parameters): the rules' P_e,max, the full pedal's engine share [W]")
            .output()
            .display("kW")
            .ro(|m| m.controller.as_ref().map_or(0.0, |c| c.plant.engine_max_power)),
        d.real("plant_motor_max_power", "W", "The motor's peak motoring power as the controller's model of the plant has it: the rules' P_m,max [W]")
            .output()
            .display("kW")
            .ro(|m| m.controller.as_ref().map_or(0.0, |c| c.plant.motor_max_power)),
        d.real("plant_motor_min_power", "W", "The motor's peak generating power as the controller's model of the plant has it, <= 0: the rules' P_m,min [W]")
            .output()
            .display("kW")
            .ro(|m| m.controller.as_ref().map_or(0.0, |c| c.plant.motor_min_power)),
        d.integer("dp_off_plan_stages", "dp_policy: stages decided from a SOC the DP found no feasible decision for (the nearest SOC's decision was taken); 0 when the replay stays on its plan")
            .output()
            .ro(|m| m.controller.as_ref().map_or(0, |c| c.replay().off_plan_stages() as i32)),
        d.integer("dp_plan_stages", "dp_policy: stages decided by the plan's own decision (the replay on the plan: its mode the plan's and its SOC within dp_plan_band of the plan's)")
            .output()
            .ro(|m| m.controller.as_ref().map_or(0, |c| c.replay().followed_stages() as i32)),
        d.integer("dp_parted_at", "dp_policy: the first stage the replay left its plan (SOC beyond dp_plan_band of the plan's, or another mode); -1 while it has not")
            .output()
            .ro(|m| m.controller.as_ref().and_then(|c| c.replay().parted_at()).map_or(-1, |k| k as i32)),
        d.integer("dp_command", "dp_policy: a supervisor's decision for the present stage, coded as the policy codes its decisions (next DP mode x torque levels + level); -1: the replay decides")
            .input(-1)
            .min(-1.0)
            .max(65535.0)
            .rw(|m| m.m.dp_command.map_or(-1, i32::from), |m, v| m.m.dp_command = u16::try_from(v).ok()),
    ]
}

/// Which strategy manages the power and how: the cycle, the DP's replay, ECMS and the learned
/// rules.
fn strategy_parameters(d: &Declare<ControllerFmu>) -> Vec<Variable<ControllerFmu>> {
    let l = crate::learned::LearnedRules::default();
    let e = crate::ecms::EcmsParams::default();
    vec![
        d.integer("strategy", "Power management: 1 conventional (pedal = engine torque between closed throttle and full load), 2 rule_based (the paper's rules: normal, charging, braking modes), 3 dp_policy (a DP policy table from dp_policy_file, replayed in closed loop), 4 ecms (adaptive equivalent consumption minimisation), 5 learned (rules fitted to the DP by `hevesim learn`)")
            .parameter(1)
            .min(1.0)
            .max(5.0)
            .rw(|m| m.strategy, |m, v| m.strategy = v),
        d.integer("driver", "Who drives: 1 cycle (the IVS follows the drive cycle), 2 external (pedal_input and brake_input: another driver model, a human, a test)")
            .parameter(1)
            .min(1.0)
            .max(2.0)
            .rw(|m| m.driver_mode, |m, v| m.driver_mode = v),
        d.string("cycle", "Drive cycle: udds (= fuds), udds_hdv, hwfet, long_haul, accel_0_60, accel_30_50, or a CSV path with time_s, speed_m_s (or speed_mph) and optionally the road as grade, grade_percent, grade_rad or elevation_m")
            .parameter("udds")
            .rw(|m| &m.cycle, |m, v| m.cycle = v.to_owned()),
        d.boolean("end_at_cycle_end", "End the simulation when the drive cycle ends: a step past its end returns fmi2Discard with fmi2Terminated = true, so a master stops there")
            .parameter(false)
            .rw(|m| m.end_at_cycle_end, |m, v| m.end_at_cycle_end = v),
        d.string("dp_policy_file", "Policy file written by `hevesim dp --policy`, for strategy dp_policy")
            .parameter("")
            .rw(|m| &m.dp_policy_file, |m, v| m.dp_policy_file = v.to_owned()),
        d.real("dp_soc_gain", "W", "dp_policy: engine power added per unit SOC below the DP's planned SOC [W]")
            .parameter(ControllerParams::default().dp_soc_gain)
            .min(0.0)
            .rw(|m| m.params.dp_soc_gain, |m, v| m.params.dp_soc_gain = v),
        d.real("dp_plan_band", "1", "dp_policy: how far from the plan's SOC the replay still follows the plan's own decisions; beyond it the policy table's [1]")
            .parameter(ControllerParams::default().dp_plan_band)
            .min(0.0)
            .max(1.0)
            .rw(|m| m.params.dp_plan_band, |m, v| m.params.dp_plan_band = v),
        d.boolean("dp_open_loop", "dp_policy: follow the DP's own trajectory stage by stage whatever the SOC, without dp_soc_gain (the plan fed open loop, to measure the simplified model against the truck)")
            .parameter(false)
            .rw(|m| m.params.dp_open_loop, |m, v| m.params.dp_open_loop = v),
        d.real("ecms_s0", "1", "ecms: equivalence factor at the SOC target, fuel power per electrical power [1]")
            .parameter(e.s0)
            .min(0.0)
            .max(10.0)
            .rw(|m| m.params.ecms.s0, |m, v| m.params.ecms.s0 = v),
        d.real("ecms_kp", "1", "ecms: rise of the equivalence factor per unit SOC below the target [1]")
            .parameter(e.kp)
            .min(0.0)
            .max(1000.0)
            .rw(|m| m.params.ecms.kp, |m, v| m.params.ecms.kp = v),
        d.real("ecms_ki", "1/s", "ecms: rise of the equivalence factor per unit SOC x second below the target [1/s]")
            .parameter(e.ki)
            .min(0.0)
            .max(100.0)
            .rw(|m| m.params.ecms.ki, |m, v| m.params.ecms.ki = v),
        d.real("ecms_soc_target", "1", "ecms: the SOC the equivalence factor steers to [1]")
            .parameter(e.soc_target)
            .min(0.3)
            .max(0.9)
            .rw(|m| m.params.ecms.soc_target, |m, v| m.params.ecms.soc_target = v),
        d.real("ecms_start_penalty", "W", "ecms: cost added to running the engine while it is off, for its start [W]")
            .parameter(e.start_penalty)
            .min(0.0)
            .rw(|m| m.params.ecms.start_penalty, |m, v| m.params.ecms.start_penalty = v),
        d.real("ecms_charge_efficiency", "1", "ecms: energy stored over electrical energy when charging (the pack's coulombic efficiency and resistance) [1]")
            .parameter(e.charge_efficiency)
            .min(0.01)
            .max(1.0)
            .rw(|m| m.params.ecms.charge_efficiency, |m, v| m.params.ecms.charge_efficiency = v),
        d.real("learned_p_on", "W", "learned: the engine runs above this request at the SOC target [W]")
            .parameter(l.p_on)
            .min(0.0)
            .rw(|m| m.params.learned.p_on, |m, v| m.params.learned.p_on = v),
        d.real("learned_p_on_soc", "W", "learned: change of the engine-on request per unit SOC above the target [W]")
            .parameter(l.p_on_soc)
            .min(-1e8)
            .max(1e8)
            .rw(|m| m.params.learned.p_on_soc, |m, v| m.params.learned.p_on_soc = v),
        d.real("learned_v_on", "m/s", "learned: below this speed the engine stays off unless the motor cannot deliver [m/s]")
            .parameter(l.v_on)
            .min(0.0)
            .max(50.0)
            .rw(|m| m.params.learned.v_on, |m, v| m.params.learned.v_on = v),
        d.real("learned_gain", "1", "learned: engine power per watt of request while it runs [1]")
            .parameter(l.gain)
            .min(0.0)
            .max(5.0)
            .rw(|m| m.params.learned.gain, |m, v| m.params.learned.gain = v),
        d.real("learned_offset", "W", "learned: engine power at zero request while it runs [W]")
            .parameter(l.offset)
            .min(-2e5)
            .max(2e5)
            .rw(|m| m.params.learned.offset, |m, v| m.params.learned.offset = v),
        d.real("learned_soc_gain", "W", "learned: engine power added per unit SOC below the target [W]")
            .parameter(l.soc_gain)
            .min(-1e8)
            .max(1e8)
            .rw(|m| m.params.learned.soc_gain, |m, v| m.params.learned.soc_gain = v),
    ]
}

/// The paper's rules, the driver and the shift schedule.
fn rule_and_driver_parameters(d: &Declare<ControllerFmu>) -> Vec<Variable<ControllerFmu>> {
    let t = Thresholds::default();
    let p = ControllerParams::default();
    let dr = DriverParams::default();
    vec![
        d.real("p_e_on", "W", "Rule-based 'engine on' power line P_e_on [W]").parameter(t.p_e_on).min(0.0).rw(|m| m.params.thresholds.p_e_on, |m, v| m.params.thresholds.p_e_on = v),
        d.real("p_m_a", "W", "Rule-based 'motor assist' power line P_m_a [W]").parameter(t.p_m_a).min(0.0).rw(|m| m.params.thresholds.p_m_a, |m, v| m.params.thresholds.p_m_a = v),
        d.real("p_ch", "W", "Rule-based recharge power P_ch [W]").parameter(t.p_ch).min(0.0).rw(|m| m.params.thresholds.p_ch, |m, v| m.params.thresholds.p_ch = v),
        d.real("soc_min", "1", "Rule-based SOC_min: charging starts below it [1]").parameter(t.soc_min).min(0.0).max(1.0).rw(|m| m.params.thresholds.soc_min, |m, v| m.params.thresholds.soc_min = v),
        d.real("soc_max", "1", "Rule-based SOC_max: charging stops above it [1]").parameter(t.soc_max).min(0.0).max(1.0).rw(|m| m.params.thresholds.soc_max, |m, v| m.params.thresholds.soc_max = v),
        d.real("engine_min_on_time", "s", "Once started, the hybrid's engine runs at least this long [s]")
            .parameter(p.engine_min_on_time)
            .min(0.0)
            .rw(|m| m.params.engine_min_on_time, |m, v| m.params.engine_min_on_time = v),
        d.real("driver_kp", "s/m", "Driver proportional gain: pedal per m/s of speed error [s/m]").parameter(dr.kp).min(0.0).rw(|m| m.driver.kp, |m, v| m.driver.kp = v),
        d.real("driver_ki", "s2/m", "Driver integral gain: pedal per m of accumulated speed error [s2/m]")
            .parameter(dr.ki)
            .min(0.0)
            .rw(|m| m.driver.ki, |m, v| m.driver.ki = v),
        d.real("driver_preview", "s", "How far ahead the driver reads the cycle's acceleration [s]")
            .parameter(dr.preview)
            .min(1e-3)
            .rw(|m| m.driver.preview, |m, v| m.driver.preview = v),
        d.real("driver_driveline_efficiency", "1", "Share of the full-pedal power the driver expects at the wheels: converter slip, gear and axle losses in one number, the driver's estimate [1]")
            .parameter(dr.driveline_efficiency)
            .min(0.05)
            .max(1.0)
            .rw(|m| m.driver.driveline_efficiency, |m, v| m.driver.driveline_efficiency = v),
        d.real("driver_max_brake_deceleration", "m/s2", "Deceleration a full brake pedal gives: the brake force is this times the mass the driver expects [m/s2]")
            .parameter(dr.max_brake_deceleration)
            .min(0.1)
            .rw(|m| m.driver.max_brake_deceleration, |m, v| m.driver.max_brake_deceleration = v),
        d.real("upshift_full_load_speed", "rad/s", "Transmission input speed of the full-load upshifts (ADVISOR PTC_CONVAT: 98 % of the engine map's speed range, 278.5 for the 7.3 L; 2350 rpm keeps the engine inside its measured map); the schedule's other points are ADVISOR's fractions of the engine map's range [rad/s]")
            .parameter(crate::shift::FULL_LOAD_UPSHIFT)
            .min(1.0)
            .display("rpm")
            .rw(|m| m.upshift_full_load_speed, |m, v| m.upshift_full_load_speed = v),
        d.real("shift_min_interval", "s", "Shortest time between two shifts of the schedule [s]")
            .parameter(crate::shift::MIN_INTERVAL)
            .min(0.0)
            .rw(|m| m.shift_min_interval, |m, v| m.shift_min_interval = v),
    ]
}
