//! The motor as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Motor`] model.

use crate::model::{Motor, MotorMaps, MotorParams, TorqueLimits};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The FMU's default efficiency map and torque limits (the 49 kW motor), in resources/.
pub const DEFAULT_EFFICIENCY: &str = "motor_pm49_efficiency_map.csv";
pub const DEFAULT_LIMITS: &str = "motor_pm49_torque_limits.csv";

/// Inputs, held over a step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Inputs {
    torque_request: f64,
    speed: f64,
    bus_voltage: f64,
    max_discharge_power: f64,
    max_charge_power: f64,
}

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    torque: f64,
    current: f64,
    electrical_power: f64,
    mechanical_power: f64,
    efficiency: f64,
    limits: TorqueLimits,
}

/// FMU state: parameters, inputs, the motor once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MotorFmu {
    resources: PathBuf,
    maps: fmi_export::Kept<MotorMaps>,
    params: MotorParams,
    efficiency_table: String,
    limits_table: String,
    u: Inputs,
    motor: Option<Motor>,
    out: Outputs,
}

impl MotorFmu {
    /// The motor as built at initialization from the parameters, for Rust code that uses the
    /// model directly (the DP); `None` before initialization.
    pub fn motor(&self) -> Option<&Motor> {
        self.motor.as_ref()
    }

    /// A file in the resources folder, or a path.
    fn update_outputs(&mut self, limits: TorqueLimits) {
        let Some(m) = &self.motor else { return };
        let (t, w) = (m.torque(), self.u.speed);
        let electrical = if self.u.bus_voltage < m.params().min_voltage {
            0.0
        } else {
            m.electrical_power(t, w)
        };
        self.out = Outputs {
            torque: t,
            current: m.current(t, w, self.u.bus_voltage),
            electrical_power: electrical,
            mechanical_power: t * w,
            efficiency: m.efficiency(t, w),
            limits,
        };
    }

    fn limits_now(&self) -> TorqueLimits {
        let u = &self.u;
        self.motor
            .as_ref()
            .map(|m| {
                m.limits(
                    u.speed,
                    u.bus_voltage,
                    u.max_discharge_power,
                    u.max_charge_power,
                )
            })
            .unwrap_or_default()
    }
}

impl MotorFmu {
    /// The efficiency map and torque envelope named by `efficiency` and `limits`: files in the
    /// resources folder, or paths.
    fn read_maps(resources: &Path, efficiency: &str, limits: &str) -> Result<MotorMaps, String> {
        MotorMaps::read(
            &fmi_export::resource_path(resources, efficiency),
            &fmi_export::resource_path(resources, limits),
        )
        .map_err(|e| e.to_string())
    }

    /// What the two tables' names key the kept maps by.
    fn maps_key(efficiency: &str, limits: &str) -> String {
        format!("{efficiency}\n{limits}")
    }
}

impl FmuModel for MotorFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Motor",
            model_identifier: "hevesim_motor",
            description: "49 kW permanent-magnet motor/controller (ADVISOR MC_PM49): efficiency map, \
                          motoring/generating envelopes, battery-limited torque, first-order torque lag \
                          and bus current as in the paper's eq. (1)-(3)",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[DEFAULT_EFFICIENCY, DEFAULT_LIMITS],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = MotorParams::default();
        vec![
            d.real("torque_request", "N.m", "Requested shaft torque, positive propelling, negative generating [N.m]")
                .input(0.0)
                .rw(|m| m.u.torque_request, |m, v| m.u.torque_request = v),
            d.real("speed", "rad/s", "Motor shaft speed [rad/s]")
                .input(0.0)
                .display("rpm")
                .rw(|m| m.u.speed, |m, v| m.u.speed = v),
            d.real("bus_voltage", "V", "DC bus (battery terminal) voltage e_tb [V]")
                .input(300.0)
                .rw(|m| m.u.bus_voltage, |m, v| m.u.bus_voltage = v),
            d.real("max_discharge_power", "W", "Power the battery can deliver, >= 0; 1 MW when unconnected [W]")
                .input(1e6)
                .display("kW")
                .rw(|m| m.u.max_discharge_power, |m, v| m.u.max_discharge_power = v),
            d.real("max_charge_power", "W", "Power the battery can accept, >= 0; 1 MW when unconnected [W]")
                .input(1e6)
                .display("kW")
                .rw(|m| m.u.max_charge_power, |m, v| m.u.max_charge_power = v),
            d.real("torque", "N.m", "Shaft torque delivered, positive propelling, negative generating [N.m]")
                .output()
                .ro(|m| m.out.torque),
            d.real("current", "A", "Bus current drawn from the battery, eq. (3); positive motoring [A]")
                .output()
                .ro(|m| m.out.current),
            d.real("electrical_power", "W", "Electrical power drawn from the bus, negative when generating [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.electrical_power),
            d.real("mechanical_power", "W", "Shaft power torque * speed, negative when generating [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.mechanical_power),
            d.real("efficiency", "1", "Shaft-to-bus efficiency at the present operating point [1]")
                .output()
                .ro(|m| m.out.efficiency),
            d.real("max_torque", "N.m", "Largest torque allowed now: min(envelope, battery limit), >= 0 [N.m]")
                .output()
                .ro(|m| m.out.limits.max),
            d.real("min_torque", "N.m", "Most negative torque allowed now: max(envelope, battery limit), <= 0 [N.m]")
                .output()
                .ro(|m| m.out.limits.min),
            d.integer("max_torque_limit", "What bounds max_torque: 0 none, 1 envelope, 2 battery, 3 undervoltage, 4 overspeed")
                .output()
                .ro(|m| m.out.limits.max_by as i32),
            d.integer("min_torque_limit", "What bounds min_torque: 0 none, 1 envelope, 2 battery, 3 undervoltage, 4 overspeed")
                .output()
                .ro(|m| m.out.limits.min_by as i32),
            d.real("scale", "1", "Torque scale of the motor: 1 is the 49 kW MC_PM49 [1]")
                .parameter(p.scale)
                .min(1e-3)
                .rw(|m| m.params.scale, |m, v| m.params.scale = v),
            d.real("time_constant", "s", "Time constant 1/lambda_m of the torque response [s]")
                .parameter(p.time_constant)
                .min(1e-6)
                .rw(|m| m.params.time_constant, |m, v| m.params.time_constant = v),
            d.real("max_speed", "rad/s", "Highest speed the drive runs at [rad/s]")
                .parameter(p.max_speed)
                .min(1e-3)
                .display("rpm")
                .rw(|m| m.params.max_speed, |m, v| m.params.max_speed = v),
            d.real("min_voltage", "V", "Lowest bus voltage the controller works at [V]")
                .parameter(p.min_voltage)
                .min(1e-3)
                .rw(|m| m.params.min_voltage, |m, v| m.params.min_voltage = v),
            d.string("efficiency_table", "Efficiency map CSV (speed_rad_s, torque_Nm, efficiency): a file in resources/ or a path")
                .parameter(DEFAULT_EFFICIENCY)
                .rw(|m| &m.efficiency_table, |m, v| m.efficiency_table = v.to_owned()),
            d.string("limits_table", "Torque envelope CSV (speed_rad_s, max_motoring_torque_Nm, max_generating_torque_Nm): a file in resources/ or a path")
                .parameter(DEFAULT_LIMITS)
                .rw(|m| &m.limits_table, |m, v| m.limits_table = v.to_owned()),
        ]
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        let mut maps = fmi_export::Kept::default();
        maps.get(&Self::maps_key(DEFAULT_EFFICIENCY, DEFAULT_LIMITS), || {
            Self::read_maps(resources, DEFAULT_EFFICIENCY, DEFAULT_LIMITS)
        })?;
        Ok(MotorFmu {
            resources: resources.to_owned(),
            maps,
            params: MotorParams::default(),
            efficiency_table: String::new(),
            limits_table: String::new(),
            u: Inputs::default(),
            motor: None,
            out: Outputs::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.motor.as_ref().map_or(Ok(()), Motor::check_state)
    }

    fn initialize(&mut self, _start_time: f64, log: &LogSink) -> Result<(), String> {
        let key = Self::maps_key(&self.efficiency_table, &self.limits_table);
        let (maps, loaded) = self.maps.get(&key, || {
            Self::read_maps(&self.resources, &self.efficiency_table, &self.limits_table)
        })?;
        if loaded {
            log.event(|| {
                format!(
                    "motor maps loaded from {} and {}",
                    self.efficiency_table, self.limits_table
                )
            });
        }
        self.motor = Some(Motor::new(self.params.clone(), maps)?);
        let limits = self.limits_now();
        self.update_outputs(limits);
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &LogSink) -> Result<(), StepError> {
        let motor = self
            .motor
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        let u = &self.u;
        let before = self.out.limits.max_by;
        let limits = motor.step(
            u.torque_request,
            u.speed,
            u.bus_voltage,
            u.max_discharge_power,
            u.max_charge_power,
            h,
        );
        if limits.max_by != before {
            log.event(|| {
                format!(
                    "torque limit now {:?} ({:.1} N.m)",
                    limits.max_by, limits.max
                )
            });
        }
        self.update_outputs(limits);
        Ok(())
    }
}
