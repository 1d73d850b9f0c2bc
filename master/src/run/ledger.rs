//! A run's books in one shape for the truck and for the DP's simplified model: fuel, the
//! pack's charge, how the engine and gearbox were used, and where every joule went, term by
//! term. The fidelity check lays the two side by side; the truck's comes from its
//! [`Summary`], the model's from a trajectory of its stages ([`crate::optimal`]).

use super::Summary;
use serde::Serialize;

/// What one run adds up to.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Ledger {
    pub fuel_kg: f64,
    pub soc_start: f64,
    pub soc_end: f64,
    /// Net energy change of the pack's chemistry, positive when it ends fuller [J].
    pub net_battery_energy: f64,
    /// Gear-to-gear shifts, engagements from neutral, engine starts.
    pub shifts: u32,
    pub engagements: u32,
    pub engine_starts: u32,
    /// Time with the engine on [s].
    pub engine_on_seconds: f64,
    /// Time in each gear, neutral first [s].
    pub gear_seconds: [f64; 5],
    pub energy: EnergyTerms,
}

/// Where a run's energy came from and went [J], as the truck's audit books it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyTerms {
    /// In: the fuel's heating value, the starter's work, the pack's chemical energy given up.
    pub fuel: f64,
    pub starter: f64,
    pub battery_out: f64,
    /// The engine's losses (fuel energy less brake work) and its kinetic energy's change.
    pub engine_losses: f64,
    pub engine_kinetic: f64,
    pub converter: f64,
    pub charging_pump: f64,
    /// Gear mesh and churning.
    pub gearbox: f64,
    pub coupling: f64,
    /// Differential mesh and axle churning.
    pub axle: f64,
    pub shift_clutches: f64,
    /// Shaft damping and the driveline's stored energy's change.
    pub shafts: f64,
    pub motor: f64,
    /// The pack's resistive and coulombic losses.
    pub battery: f64,
    pub brakes: f64,
    pub aero: f64,
    pub rolling: f64,
    pub grade: f64,
    /// Wheel bearings, tyre slip and heave damping.
    pub bearings_and_tyres: f64,
    pub vehicle_kinetic: f64,
    /// Wheel work the truck fell short of (the simplified model's shortfall; 0 for the truck,
    /// whose shortfall shows in its speed error instead).
    pub unmet: f64,
}

impl EnergyTerms {
    /// Every term with its name, inputs first.
    pub fn named(&self) -> [(&'static str, f64); 22] {
        [
            ("fuel", self.fuel),
            ("starter", self.starter),
            ("battery out", self.battery_out),
            ("engine losses", self.engine_losses),
            ("engine kinetic change", self.engine_kinetic),
            ("converter", self.converter),
            ("charging pump", self.charging_pump),
            ("gearbox", self.gearbox),
            ("motor coupling", self.coupling),
            ("differential and axle", self.axle),
            ("shift clutches", self.shift_clutches),
            ("shafts", self.shafts),
            ("motor", self.motor),
            ("battery", self.battery),
            ("brakes", self.brakes),
            ("aero", self.aero),
            ("rolling", self.rolling),
            ("grade", self.grade),
            ("bearings and tyres", self.bearings_and_tyres),
            ("vehicle kinetic change", self.vehicle_kinetic),
            ("unmet", self.unmet),
            ("residual", self.residual()),
        ]
    }

    /// In less out [J]: 0 for books that close.
    pub fn residual(&self) -> f64 {
        let into = self.fuel + self.starter + self.battery_out + self.unmet;
        let out = self.engine_losses
            + self.engine_kinetic
            + self.converter
            + self.charging_pump
            + self.gearbox
            + self.coupling
            + self.axle
            + self.shift_clutches
            + self.shafts
            + self.motor
            + self.battery
            + self.brakes
            + self.aero
            + self.rolling
            + self.grade
            + self.bearings_and_tyres
            + self.vehicle_kinetic;
        into - out
    }

    /// Adds `other` term by term.
    pub fn add(&mut self, o: &EnergyTerms) {
        self.fuel += o.fuel;
        self.starter += o.starter;
        self.battery_out += o.battery_out;
        self.engine_losses += o.engine_losses;
        self.engine_kinetic += o.engine_kinetic;
        self.converter += o.converter;
        self.charging_pump += o.charging_pump;
        self.gearbox += o.gearbox;
        self.coupling += o.coupling;
        self.axle += o.axle;
        self.shift_clutches += o.shift_clutches;
        self.shafts += o.shafts;
        self.motor += o.motor;
        self.battery += o.battery;
        self.brakes += o.brakes;
        self.aero += o.aero;
        self.rolling += o.rolling;
        self.grade += o.grade;
        self.bearings_and_tyres += o.bearings_and_tyres;
        self.vehicle_kinetic += o.vehicle_kinetic;
        self.unmet += o.unmet;
    }
}

impl Summary {
    /// The truck's books from its summary and energy audit.
    pub fn ledger(&self) -> Ledger {
        let (a, d) = (&self.audit, &self.audit.driveline_terms);
        Ledger {
            fuel_kg: self.fuel_kg,
            soc_start: self.soc_start,
            soc_end: self.soc_end,
            net_battery_energy: self.net_battery_energy,
            shifts: self.shifts,
            engagements: self.engagements,
            engine_starts: self.engine_starts,
            engine_on_seconds: self.operation.engine_on_seconds,
            gear_seconds: self.operation.gear_seconds,
            energy: EnergyTerms {
                fuel: a.fuel_energy,
                starter: a.starter_work,
                battery_out: a.battery_energy_out,
                engine_losses: a.engine_losses,
                engine_kinetic: a.engine_kinetic_change,
                converter: d.converter,
                charging_pump: d.charging_pump,
                gearbox: d.gear_mesh + d.churning,
                coupling: d.coupling,
                axle: d.differential + d.axle_churning,
                shift_clutches: a.shift_losses,
                shafts: d.damping + a.driveline_stored_change,
                motor: a.motor_losses,
                battery: a.battery_losses,
                brakes: a.brakes,
                aero: a.aero,
                rolling: a.rolling,
                grade: a.grade,
                bearings_and_tyres: a.wheel_losses,
                vehicle_kinetic: a.vehicle_kinetic_change,
                unmet: 0.0,
            },
        }
    }
}
