//! The driveline as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Driveline`] model.

use crate::gearbox::RatioSet;
use crate::model::{Driveline, DrivelineInputs, DrivelineParams, Flows, Phase, Shift, ShiftRecord};
use crate::torque_converter::TorqueConverter;
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The medium-duty converter's drive and coast tables (data/SOURCES.md).
pub const CONVERTER_DRIVE_TABLE: &str = "torque_converter_medium_duty.csv";
pub const CONVERTER_COAST_TABLE: &str = "torque_converter_medium_duty_coast.csv";
const DEFAULT_DRIVE: &str = CONVERTER_DRIVE_TABLE;
const DEFAULT_COAST: &str = CONVERTER_COAST_TABLE;

/// The converter capacity scale: the tables are already the truck's converter (stall K
/// 7.28 rad/s/√(N·m), full-load stall of the 7.3 L at 1800 rpm; docs/assumptions.md).
pub const CONVERTER_K_SCALE: f64 = 1.0;
const K_SCALE: f64 = CONVERTER_K_SCALE;

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    flows: Flows,
    engine_load_slope: f64,
    motor_speed: f64,
    output_speed: f64,
    gear: i32,
    shifting: bool,
    shift_phase: i32,
    last_shift: ShiftRecord,
    shift_time_total: f64,
    speed_ratio: f64,
    torque_ratio: f64,
    shift_loss_energy: f64,
    stored_energy: f64,
    propshaft_twist: f64,
    driveshaft_twist: f64,
}

/// FMU state: parameters, inputs, the driveline once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DrivelineFmu {
    resources: PathBuf,
    params: DrivelineParams,
    ratio_set: i32,
    converter_k_scale: f64,
    converter_drive_table: String,
    converter_coast_table: String,
    u: DrivelineInputs,
    gear_command: i32,
    driveline: Option<Driveline>,
    out: Outputs,
}

impl DrivelineFmu {
    /// The driveline as built at initialization from the parameters, for Rust code that uses
    /// the model directly (the DP); `None` before initialization.
    pub fn driveline(&self) -> Option<&Driveline> {
        self.driveline.as_ref()
    }

    fn inputs(&self) -> DrivelineInputs {
        DrivelineInputs {
            gear_command: self.gear_command.clamp(0, 4) as u8,
            ..self.u
        }
    }

    fn update_outputs(&mut self) {
        let Some(d) = &self.driveline else { return };
        let flows = d.flows(&self.inputs());
        let sr = TorqueConverter::speed_ratio(self.u.engine_speed, flows.turbine_speed);
        self.out = Outputs {
            flows,
            engine_load_slope: d.engine_load_slope(&self.inputs()),
            motor_speed: d.motor_speed(),
            output_speed: d.output_speed(),
            gear: d.gear() as i32,
            shifting: matches!(d.shift(), Shift::Shifting(_)),
            shift_phase: match d.shift() {
                Shift::Shifting(s) => match s.phase {
                    Phase::Torque { .. } => 1,
                    Phase::Inertia { .. } => 2,
                },
                _ => 0,
            },
            last_shift: d.last_shift().unwrap_or_default(),
            shift_time_total: d.shift_time_total(),
            speed_ratio: sr,
            torque_ratio: d.torque_converter().torque_ratio(sr),
            shift_loss_energy: d.shift_loss_energy(),
            stored_energy: d.stored_energy(),
            propshaft_twist: d.twists().0,
            driveshaft_twist: d.twists().1,
        };
    }
}

impl FmuModel for DrivelineFmu {
    /// Ten minutes of 2 ms sub-steps bound the work of one call.
    const MAX_COMMUNICATION_STEP: f64 = 600.0;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Driveline",
            model_identifier: "hevesim_driveline",
            description: "Medium-duty torque converter (stall torque ratio 1.96, fluid coupling above SR 0.85), 4-speed \
                          automatic with the paper's ratio sets, efficiencies and churning losses and clutch-to-clutch power shifts, \
                          post-transmission motor coupling, compliant propshaft, differential 3.21 with axle \
                          churning, compliant driveshafts (paper Table 2)",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[DEFAULT_DRIVE, DEFAULT_COAST],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        signals(&d).into_iter().chain(parameters(&d)).collect()
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        for f in [DEFAULT_DRIVE, DEFAULT_COAST] {
            if !resources.join(f).is_file() {
                return Err(format!("cannot read {}", resources.join(f).display()));
            }
        }
        Ok(DrivelineFmu {
            resources: resources.to_owned(),
            params: DrivelineParams::default(),
            ratio_set: 1,
            converter_k_scale: K_SCALE,
            converter_drive_table: String::new(),
            converter_coast_table: String::new(),
            u: DrivelineInputs::default(),
            gear_command: 0,
            driveline: None,
            out: Outputs::default(),
        })
    }

    fn initialize(&mut self, _start_time: f64, _log: &LogSink) -> Result<(), String> {
        let tc = TorqueConverter::read(
            &fmi_export::resource_path(&self.resources, &self.converter_drive_table),
            &fmi_export::resource_path(&self.resources, &self.converter_coast_table),
            self.converter_k_scale,
        )
        .map_err(|e| e.to_string())?;
        self.params.gearbox.ratios = RatioSet::of_parameter(self.ratio_set).ratios();
        let u = self.inputs();
        self.driveline = Some(Driveline::new(
            self.params.clone(),
            tc,
            u.wheel_speed,
            u.gear_command,
        )?);
        self.update_outputs();
        Ok(())
    }

    fn check_state(&self) -> Result<(), String> {
        self.driveline
            .as_ref()
            .map_or(Ok(()), Driveline::check_state)
    }

    fn do_step(&mut self, t: f64, h: f64, log: &LogSink) -> Result<(), StepError> {
        let u = self.inputs();
        let d = self
            .driveline
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        let before = d.gear();
        d.step(&u, h)
            .map_err(|e| StepError::Error(format!("driveline at t = {} s: {e}", t + h)))?;
        let after = d.gear();
        if after != before {
            log.event(|| format!("t={:.3} s: gear {before} -> {after}", t + h));
        }
        self.update_outputs();
        Ok(())
    }
}

/// The inputs the truck drives and the outputs it reads, in value-reference order.
fn signals(d: &Declare<DrivelineFmu>) -> Vec<Variable<DrivelineFmu>> {
    vec![
        d.real("engine_speed", "rad/s", "Engine (converter pump) speed [rad/s]")
            .input(0.0)
            .display("rpm")
            .rw(|m| m.u.engine_speed, |m, v| m.u.engine_speed = v),
        d.real("motor_torque", "N.m", "Motor shaft torque, positive propelling [N.m]")
            .input(0.0)
            .rw(|m| m.u.motor_torque, |m, v| m.u.motor_torque = v),
        d.real("wheel_speed", "rad/s", "Driven-wheel speed [rad/s]")
            .input(0.0)
            .rw(|m| m.u.wheel_speed, |m, v| m.u.wheel_speed = v),
        d.integer("gear_command", "Gear asked for: 0 neutral, 1-4; a change of gear is a clutch-to-clutch power shift (torque phase, inertia phase), from neutral an engagement")
            .input(1)
            .min(0.0)
            .max(4.0)
            .rw(|m| m.gear_command, |m, v| m.gear_command = v),
        d.real("pump_torque", "N.m", "Load on the engine: converter pump torque plus the transmission charging pump [N.m]")
            .output()
            .ro(|m| m.out.flows.engine_load),
        d.real("axle_torque", "N.m", "Torque of both driveshafts on the driven wheels [N.m]").output().ro(|m| m.out.flows.axle_torque),
        d.real("propshaft_torque", "N.m", "Torque in the propshaft [N.m]").output().ro(|m| m.out.flows.propshaft_torque),
        d.real("propshaft_twist", "rad", "Propshaft twist [rad]").output().ro(|m| m.out.propshaft_twist),
        d.real("driveshaft_twist", "rad", "Driveshaft twist (both shafts, at the axle) [rad]").output().ro(|m| m.out.driveshaft_twist),
        d.real("motor_speed", "rad/s", "Motor shaft speed [rad/s]").output().display("rpm").ro(|m| m.out.motor_speed),
        d.real("output_speed", "rad/s", "Transmission output speed [rad/s]").output().display("rpm").ro(|m| m.out.output_speed),
        d.real("turbine_speed", "rad/s", "Converter turbine (transmission input) speed [rad/s]")
            .output()
            .display("rpm")
            .ro(|m| m.out.flows.turbine_speed),
        d.real("pump_torque_slope", "N.m.s/rad", "Derivative of pump_torque with respect to engine_speed at the present state: lets the engine integrate its speed implicitly against the converter [N.m.s/rad]")
            .output()
            .ro(|m| m.out.engine_load_slope),
        d.integer("gear", "Gear whose clutch holds the input: the engaged gear, during a shift the gear it leaves; 0 in neutral and while engaging from neutral").output().ro(|m| m.out.gear),
        d.boolean("shifting", "A shift (or an engagement from neutral) is in progress").output().ro(|m| m.out.shifting),
        d.integer("shift_phase", "Phase of the shift in progress: 0 none, 1 torque phase, 2 inertia phase").output().ro(|m| m.out.shift_phase),
        d.real("clutch_loss_power", "W", "Slip power of the shift clutches (included in shift_loss_energy, not in the other losses) [W]")
            .output()
            .ro(|m| m.out.flows.clutch_power),
        d.real("last_shift_duration", "s", "Duration of the last finished shift, from the command to the lock of the new gear [s]")
            .output()
            .ro(|m| m.out.last_shift.duration),
        d.real("last_shift_clutch_energy", "J", "Clutch slip energy of the last finished shift [J]")
            .output()
            .ro(|m| m.out.last_shift.clutch_energy),
        d.real("shift_time_total", "s", "Time spent shifting since the start [s]").output().ro(|m| m.out.shift_time_total),
        d.integer("shifts_timed_out", "Shifts since the start whose inertia phase ran out of time before the new gear synchronised: the clutch then locked against its slip")
            .output()
            .ro(|m| m.driveline.as_ref().map_or(0, |d| d.irregular_shifts().0 as i32)),
        d.integer("shifts_dropped", "Shifts since the start that a neutral command ended before they finished")
            .output()
            .ro(|m| m.driveline.as_ref().map_or(0, |d| d.irregular_shifts().1 as i32)),
        d.integer("explicit_steps", "Internal steps since the start taken explicitly because the implicit step's matrix I - h.J was singular: 0 in a sound run, and a run with any is not to be trusted [1]")
            .output()
            .ro(|m| m.driveline.as_ref().map_or(0, |d| d.explicit_steps() as i32)),
        d.real("speed_ratio", "1", "Converter speed ratio turbine/pump [1]").output().ro(|m| m.out.speed_ratio),
        d.real("torque_ratio", "1", "Converter torque ratio turbine/pump [1]").output().ro(|m| m.out.torque_ratio),
        d.real("converter_loss_power", "W", "Power lost in the torque converter [W]")
            .output()
            .ro(|m| m.out.flows.losses.torque_converter),
        d.real("gear_loss_power", "W", "Power lost in the gear mesh (gear efficiency) [W]").output().ro(|m| m.out.flows.losses.gearbox),
        d.real("churning_loss_power", "W", "Power lost to transmission churning (R1x, R2x) [W]")
            .output()
            .ro(|m| m.out.flows.losses.churning),
        d.real("charging_pump_loss_power", "W", "Power taken by the transmission charging pump [W]")
            .output()
            .ro(|m| m.out.flows.losses.charging_pump),
        d.real("coupling_loss_power", "W", "Power lost in the motor coupling [W]").output().ro(|m| m.out.flows.losses.coupling),
        d.real("differential_loss_power", "W", "Power lost in the differential mesh [W]")
            .output()
            .ro(|m| m.out.flows.losses.differential),
        d.real("axle_churning_loss_power", "W", "Power lost to axle churning (R0, R1) [W]")
            .output()
            .ro(|m| m.out.flows.losses.axle_churning),
        d.real("damping_loss_power", "W", "Power dissipated by propshaft and driveshaft damping [W]")
            .output()
            .ro(|m| m.out.flows.losses.damping),
        d.real("engine_power", "W", "Power taken from the engine: pump_torque * engine_speed [W]")
            .output()
            .display("kW")
            .ro(|m| m.out.flows.engine_power),
        d.real("motor_power", "W", "Power taken from the motor shaft [W]").output().display("kW").ro(|m| m.out.flows.motor_power),
        d.real("axle_power", "W", "Power delivered to the wheels: axle_torque * wheel_speed [W]")
            .output()
            .display("kW")
            .ro(|m| m.out.flows.axle_power),
        d.real("shift_loss_energy", "J", "Energy dissipated by shift clutches since the start [J]").output().ro(|m| m.out.shift_loss_energy),
        d.real("stored_energy", "J", "Kinetic energy of the rotating parts plus shaft strain energy [J]")
            .output()
            .ro(|m| m.out.stored_energy),
    ]
}

/// The parameters: the gearbox's shifts, the converter, the shafts and the axle (paper Table 2
/// where it gives them).
fn parameters(d: &Declare<DrivelineFmu>) -> Vec<Variable<DrivelineFmu>> {
    let p = DrivelineParams::default();
    vec![
        d.integer("ratio_set", "Gear ratios (paper Table 2): 1 conventional (3.45 / 2.24 / 1.41 / 1.00, 7.3 L V8), 2 hybrid (2.59 / 1.68 / 1.06 / 0.75, hybrid V6)")
            .parameter(1)
            .min(1.0)
            .max(2.0)
            .rw(|m| m.ratio_set, |m, v| m.ratio_set = v),
        d.real("shift_torque_phase", "s", "Torque phase of a shift: the oncoming clutch takes over (or the offgoing lets go of) the input torque along a ramp [s]")
            .parameter(p.gearbox.torque_phase)
            .min(1e-3)
            .max(5.0)
            .rw(|m| m.params.gearbox.torque_phase, |m, v| m.params.gearbox.torque_phase = v),
        d.real("shift_inertia_phase", "s", "Inertia phase of a shift: the slipping clutch brings the input to the new gear's speed along a ramp [s]")
            .parameter(p.gearbox.inertia_phase)
            .min(1e-3)
            .max(5.0)
            .rw(|m| m.params.gearbox.inertia_phase, |m, v| m.params.gearbox.inertia_phase = v),
        d.real("clutch_capacity", "N.m", "Torque a shift clutch holds at most, at the transmission input [N.m]")
            .parameter(p.gearbox.clutch_capacity)
            .min(1.0)
            .rw(|m| m.params.gearbox.clutch_capacity, |m, v| m.params.gearbox.clutch_capacity = v),
        d.real("converter_k_scale", "1", "Multiplier on the converter tables' capacity factor K (1: the medium-duty converter as tabulated) [1]")
            .parameter(K_SCALE)
            .min(1e-3)
            .rw(|m| m.converter_k_scale, |m, v| m.converter_k_scale = v),
        d.real("charging_pump_torque", "N.m", "Transmission fluid charging pump torque at engine speed (paper: 6.12) [N.m]")
            .parameter(p.charging_pump_torque)
            .min(0.0)
            .rw(|m| m.params.charging_pump_torque, |m, v| m.params.charging_pump_torque = v),
        d.real("turbine_inertia", "kg.m2", "Turbine and transmission input inertia (paper: 0.068) [kg.m2]")
            .parameter(p.turbine_inertia)
            .min(1e-6)
            .rw(|m| m.params.turbine_inertia, |m, v| m.params.turbine_inertia = v),
        d.real("output_inertia", "kg.m2", "Transmission output and front propshaft inertia [kg.m2]")
            .parameter(p.output_inertia)
            .min(1e-6)
            .rw(|m| m.params.output_inertia, |m, v| m.params.output_inertia = v),
        d.real("motor_inertia", "kg.m2", "Motor rotor inertia; 0 for a truck without motor [kg.m2]")
            .parameter(p.motor_inertia)
            .min(0.0)
            .rw(|m| m.params.motor_inertia, |m, v| m.params.motor_inertia = v),
        d.real("motor_ratio", "1", "Motor speed over transmission output speed [1]")
            .parameter(p.motor_ratio)
            .min(1e-3)
            .rw(|m| m.params.motor_ratio, |m, v| m.params.motor_ratio = v),
        d.real("motor_coupling_efficiency", "1", "Efficiency of the motor coupling [1]")
            .parameter(p.motor_coupling_efficiency)
            .min(1e-3)
            .max(1.0)
            .rw(|m| m.params.motor_coupling_efficiency, |m, v| m.params.motor_coupling_efficiency = v),
        d.real("propshaft_stiffness", "N.m/rad", "Propshaft torsional stiffness [N.m/rad]")
            .parameter(p.propshaft_stiffness)
            .min(1.0)
            .rw(|m| m.params.propshaft_stiffness, |m, v| m.params.propshaft_stiffness = v),
        d.real("propshaft_damping", "N.m.s/rad", "Propshaft torsional damping [N.m.s/rad]")
            .parameter(p.propshaft_damping)
            .min(0.0)
            .rw(|m| m.params.propshaft_damping, |m, v| m.params.propshaft_damping = v),
        d.real("pinion_inertia", "kg.m2", "Pinion, rear propshaft and differential inertia at the pinion [kg.m2]")
            .parameter(p.pinion_inertia)
            .min(1e-6)
            .rw(|m| m.params.pinion_inertia, |m, v| m.params.pinion_inertia = v),
        d.real("differential_ratio", "1", "Differential drive ratio (paper: 3.21) [1]")
            .parameter(p.differential_ratio)
            .min(1e-3)
            .rw(|m| m.params.differential_ratio, |m, v| m.params.differential_ratio = v),
        d.real("differential_efficiency", "1", "Differential efficiency (paper: 0.96) [1]")
            .parameter(p.differential_efficiency)
            .min(1e-3)
            .max(1.0)
            .rw(|m| m.params.differential_efficiency, |m, v| m.params.differential_efficiency = v),
        d.real("axle_churn_constant", "N.m", "Axle churning R0 at the axle (paper: 8.34) [N.m]")
            .parameter(p.axle_churn_constant)
            .min(0.0)
            .rw(|m| m.params.axle_churn_constant, |m, v| m.params.axle_churn_constant = v),
        d.real("axle_churn_linear", "N.m.s/rad", "Axle churning R1 at the axle (paper: 0.04087) [N.m.s/rad]")
            .parameter(p.axle_churn_linear)
            .min(0.0)
            .rw(|m| m.params.axle_churn_linear, |m, v| m.params.axle_churn_linear = v),
        d.real("driveshaft_stiffness", "N.m/rad", "Both driveshafts together, torsional stiffness at the axle [N.m/rad]")
            .parameter(p.driveshaft_stiffness)
            .min(1.0)
            .rw(|m| m.params.driveshaft_stiffness, |m, v| m.params.driveshaft_stiffness = v),
        d.real("driveshaft_damping", "N.m.s/rad", "Both driveshafts together, torsional damping at the axle [N.m.s/rad]")
            .parameter(p.driveshaft_damping)
            .min(0.0)
            .rw(|m| m.params.driveshaft_damping, |m, v| m.params.driveshaft_damping = v),
        d.string("converter_drive_table", "Converter drive CSV (speed_ratio, torque_ratio, K_input_rad_s_per_sqrtNm): a file in resources/ or a path")
            .parameter(DEFAULT_DRIVE)
            .rw(|m| &m.converter_drive_table, |m, v| m.converter_drive_table = v.to_owned()),
        d.string("converter_coast_table", "Converter coast CSV (speed_ratio > 1, torque_ratio, K_input_rad_s_per_sqrtNm): a file in resources/ or a path")
            .parameter(DEFAULT_COAST)
            .rw(|m| &m.converter_coast_table, |m, v| m.converter_coast_table = v.to_owned()),
    ]
}
