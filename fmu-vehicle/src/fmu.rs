//! The vehicle as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Vehicle`] model.

use crate::model::{Forces, Vehicle, VehicleInputs, VehicleParams};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    speed: f64,
    wheel_speed: f64,
    distance: f64,
    heave: f64,
    axle_heave: f64,
    kinetic_energy: f64,
    forces: Forces,
}

/// FMU state: parameters, inputs, the vehicle once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VehicleFmu {
    params: VehicleParams,
    initial_speed: f64,
    u: VehicleInputs,
    vehicle: Option<Vehicle>,
    out: Outputs,
}

impl VehicleFmu {
    /// The vehicle as built at initialization from the parameters, for Rust code that uses
    /// the model directly (the DP); `None` before initialization.
    pub fn vehicle(&self) -> Option<&Vehicle> {
        self.vehicle.as_ref()
    }

    fn update_outputs(&mut self) {
        let Some(v) = &self.vehicle else { return };
        let (heave, axle_heave) = v.heave();
        self.out = Outputs {
            speed: v.speed(),
            wheel_speed: v.wheel_speed(),
            distance: v.distance(),
            heave,
            axle_heave,
            kinetic_energy: v.kinetic_energy(),
            forces: v.forces(&self.u),
        };
    }
}

impl FmuModel for VehicleFmu {
    /// Ten minutes of 5 ms sub-steps bound the work of one call.
    const MAX_COMMUNICATION_STEP: f64 = 600.0;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Vehicle",
            model_identifier: "hevesim_vehicle",
            description: "Enhanced point mass of the International 4700 (paper Table 3): longitudinal body and driven \
                          wheels coupled to rear heave through the tyre's normal load, load transfer to the driven \
                          axle, tyre force from slip saturating at mu, aero drag, rolling resistance, grade, friction brake",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = VehicleParams::default();
        vec![
            d.real("axle_torque", "N.m", "Driveshaft torque on the driven wheels [N.m]")
                .input(0.0)
                .rw(|m| m.u.axle_torque, |m, v| m.u.axle_torque = v),
            d.real("brake_torque", "N.m", "Friction brake torque asked for at the wheels, >= 0; acts against rotation [N.m]")
                .input(0.0)
                .rw(|m| m.u.brake_torque, |m, v| m.u.brake_torque = v),
            d.real("grade", "rad", "Road grade angle, positive uphill [rad]").input(0.0).rw(|m| m.u.grade, |m, v| m.u.grade = v),
            d.real("speed", "m/s", "Vehicle speed [m/s]").output().display("mph").ro(|m| m.out.speed),
            d.real("wheel_speed", "rad/s", "Driven-wheel speed [rad/s]").output().ro(|m| m.out.wheel_speed),
            d.real("distance", "m", "Distance travelled since the start [m]").output().display("mi").ro(|m| m.out.distance),
            d.real("acceleration", "m/s2", "Longitudinal acceleration [m/s2]").output().ro(|m| m.out.forces.acceleration),
            d.real("heave", "m", "Rear sprung-mass height above its static position [m]").output().ro(|m| m.out.heave),
            d.real("axle_heave", "m", "Rear axle height above its static position [m]").output().ro(|m| m.out.axle_heave),
            d.real("tire_slip", "1", "Longitudinal slip of the driven tyres (w*r - v)/max(|v|, |w*r|, 0.5 m/s) [1]")
                .output()
                .ro(|m| m.out.forces.slip),
            d.real("tire_force", "N", "Longitudinal force of the driven tyres on the road [N]").output().ro(|m| m.out.forces.tire_force),
            d.real("normal_load", "N", "Normal load on the driven tyres [N]").output().ro(|m| m.out.forces.normal_load),
            d.real("applied_brake_torque", "N.m", "Friction brake torque acting on the wheels [N.m]")
                .output()
                .ro(|m| m.out.forces.brake_torque),
            d.real("axle_power", "W", "Power into the wheels from the driveshafts [W]").output().display("kW").ro(|m| m.out.forces.axle_power),
            d.real("tractive_power", "W", "Tyre force times vehicle speed [W]").output().display("kW").ro(|m| m.out.forces.tractive_power),
            d.real("aero_power", "W", "Power against aerodynamic drag [W]").output().ro(|m| m.out.forces.aero_power),
            d.real("rolling_power", "W", "Power against rolling resistance [W]").output().ro(|m| m.out.forces.rolling_power),
            d.real("grade_power", "W", "Power against grade (negative downhill) [W]").output().ro(|m| m.out.forces.grade_power),
            d.real("brake_power", "W", "Power dissipated by the friction brakes [W]").output().ro(|m| m.out.forces.brake_power),
            d.real("bearing_power", "W", "Power dissipated in the wheel bearings [W]").output().ro(|m| m.out.forces.bearing_power),
            d.real("slip_power", "W", "Power dissipated in tyre slip [W]").output().ro(|m| m.out.forces.slip_power),
            d.real("heave_damping_power", "W", "Power dissipated in suspension and tyre dampers [W]")
                .output()
                .ro(|m| m.out.forces.heave_damping_power),
            d.real("kinetic_energy", "J", "Kinetic energy of body and driven wheels [J]").output().ro(|m| m.out.kinetic_energy),
            d.real("initial_speed", "m/s", "Speed at the start time [m/s]")
                .parameter(0.0)
                .min(0.0)
                .display("mph")
                .rw(|m| m.initial_speed, |m, v| m.initial_speed = v),
            d.real("sprung_mass", "kg", "Sprung mass (paper: 6581.6) [kg]")
                .parameter(p.sprung_mass)
                .min(1.0)
                .rw(|m| m.params.sprung_mass, |m, v| m.params.sprung_mass = v),
            d.real("unsprung_mass_rear", "kg", "Rear unsprung mass (paper: 430.9) [kg]")
                .parameter(p.unsprung_mass_rear)
                .min(1.0)
                .rw(|m| m.params.unsprung_mass_rear, |m, v| m.params.unsprung_mass_rear = v),
            d.real("unsprung_mass_front", "kg", "Front unsprung mass (paper: 244.9) [kg]")
                .parameter(p.unsprung_mass_front)
                .min(0.0)
                .rw(|m| m.params.unsprung_mass_front, |m, v| m.params.unsprung_mass_front = v),
            d.real("cg_from_front", "1", "CG location from the front axle as a fraction of the wheelbase (paper: 0.61875) [1]")
                .parameter(p.cg_from_front)
                .min(0.0)
                .max(1.0)
                .rw(|m| m.params.cg_from_front, |m, v| m.params.cg_from_front = v),
            d.real("cg_height_over_wheelbase", "1", "CG height over wheelbase, for load transfer [1]")
                .parameter(p.cg_height_over_wheelbase)
                .min(0.0)
                .rw(|m| m.params.cg_height_over_wheelbase, |m, v| m.params.cg_height_over_wheelbase = v),
            d.real("wheel_inertia", "kg.m2", "Driven wheels and tyres (paper: 18.755) [kg.m2]")
                .parameter(p.wheel_inertia)
                .min(1e-3)
                .rw(|m| m.params.wheel_inertia, |m, v| m.params.wheel_inertia = v),
            d.real("wheel_radius", "m", "Rolling radius (paper: 0.4131) [m]")
                .parameter(p.wheel_radius)
                .min(1e-3)
                .rw(|m| m.params.wheel_radius, |m, v| m.params.wheel_radius = v),
            d.real("bearing_damping", "N.m.s/rad", "Wheel bearing damping of the driven axle as a whole (paper: 3.0) [N.m.s/rad]")
                .parameter(p.bearing_damping)
                .min(0.0)
                .rw(|m| m.params.bearing_damping, |m, v| m.params.bearing_damping = v),
            d.real("friction_coefficient", "1", "Road/tyre friction coefficient (paper: 0.7) [1]")
                .parameter(p.friction_coefficient)
                .min(1e-3)
                .rw(|m| m.params.friction_coefficient, |m, v| m.params.friction_coefficient = v),
            d.real("slip_stiffness", "1", "Longitudinal slip stiffness per unit normal load [1]")
                .parameter(p.slip_stiffness)
                .min(1e-3)
                .rw(|m| m.params.slip_stiffness, |m, v| m.params.slip_stiffness = v),
            d.real("aero_coefficient", "kg/m", "Aerodynamic drag 0.5*rho*Cd*A (paper: 2.081) [kg/m]")
                .parameter(p.aero_coefficient)
                .min(0.0)
                .rw(|m| m.params.aero_coefficient, |m, v| m.params.aero_coefficient = v),
            d.real("rolling_resistance", "1", "Rolling resistance coefficient (EPA GEM vocational baseline tyre, 9.0 kg/t) [1]")
                .parameter(p.rolling_resistance)
                .min(0.0)
                .rw(|m| m.params.rolling_resistance, |m, v| m.params.rolling_resistance = v),
            d.real("suspension_compliance", "m/N", "Rear suspension compliance (paper: 6.34461e-7) [m/N]")
                .parameter(p.suspension_compliance)
                .min(1e-12)
                .rw(|m| m.params.suspension_compliance, |m, v| m.params.suspension_compliance = v),
            d.real("suspension_damping", "N.s/m", "Rear suspension damping (paper: 7000) [N.s/m]")
                .parameter(p.suspension_damping)
                .min(0.0)
                .rw(|m| m.params.suspension_damping, |m, v| m.params.suspension_damping = v),
            d.real("tire_compliance", "m/N", "Rear tyre compliance (paper: 2.97403e-7) [m/N]")
                .parameter(p.tire_compliance)
                .min(1e-12)
                .rw(|m| m.params.tire_compliance, |m, v| m.params.tire_compliance = v),
            d.real("tire_damping", "N.s/m", "Rear tyre damping (paper: 2000) [N.s/m]")
                .parameter(p.tire_damping)
                .min(0.0)
                .rw(|m| m.params.tire_damping, |m, v| m.params.tire_damping = v),
            d.integer("explicit_steps", "Internal steps since the start taken explicitly because the implicit step's matrix I - h.J was singular: 0 in a sound run, and a run with any is not to be trusted [1]")
                .output()
                .ro(|m| m.vehicle.as_ref().map_or(0, |v| v.explicit_steps() as i32)),
        ]
    }

    fn instantiate(_resources: &Path) -> Result<Self, String> {
        Ok(VehicleFmu {
            params: VehicleParams::default(),
            initial_speed: 0.0,
            u: VehicleInputs::default(),
            vehicle: None,
            out: Outputs::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.vehicle.as_ref().map_or(Ok(()), Vehicle::check_state)
    }

    fn initialize(&mut self, _start_time: f64, _log: &LogSink) -> Result<(), String> {
        self.vehicle = Some(Vehicle::new(self.params.clone(), self.initial_speed)?);
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &LogSink) -> Result<(), StepError> {
        let v = self
            .vehicle
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        v.step(&self.u, h);
        self.update_outputs();
        Ok(())
    }
}
