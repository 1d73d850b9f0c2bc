//! What a run reads of the truck's units: the summary's figures, the energy audit's terms and
//! the pack's mass. The run ([`crate::run`]) probes them and the contract
//! ([`super::contract`]) requires them of any unit that stands in for a built-in one.

/// The driveline's loss outputs, summed in the energy audit.
pub const DRIVELINE_LOSSES: [&str; 8] = [
    "driveline.converter_loss_power",
    "driveline.gear_loss_power",
    "driveline.churning_loss_power",
    "driveline.charging_pump_loss_power",
    "driveline.coupling_loss_power",
    "driveline.differential_loss_power",
    "driveline.axle_churning_loss_power",
    "driveline.damping_loss_power",
];

/// What a run reads of its units after every step for the summary's figures: required of
/// every unit (the contract, [`crate::truck::contract`]).
pub const SUMMARY_READS: [&str; 19] = [
    "controller.cycle_speed",
    "controller.cycle_duration",
    "controller.tracking_saturated",
    "controller.engine_on",
    "vehicle.speed",
    "vehicle.distance",
    "driveline.gear",
    "engine.fuel_used",
    "engine.speed",
    "engine.brake_torque",
    "driveline.shift_time_total",
    "controller.dp_off_plan_stages",
    "controller.dp_plan_stages",
    "controller.dp_parted_at",
    "driveline.shifts_timed_out",
    "driveline.shifts_dropped",
    "controller.route_climb",
    "controller.route_descent",
    "battery.soc",
];

/// The engine's speeds the summary times it above: its governed speed (where the measured
/// map ends and the governor's droop begins) and its high idle (where it cuts all fuel). An
/// engine unit without them leaves those times out.
pub const ENGINE_LIMITS: [&str; 2] = ["engine.governed_speed", "engine.high_idle_speed"];

/// Counters of the numerical fallbacks a unit reports, each with what it means: 0 in a sound
/// run, and a run with any fails its checks ([`crate::run::checks`]). A unit without the
/// output reports none.
pub const FALLBACKS: [(&str, &str); 3] = [
    (
        "driveline.explicit_steps",
        "internal step(s) of the driveline were explicit: its implicit step's matrix I - h.J was singular",
    ),
    (
        "vehicle.explicit_steps",
        "internal step(s) of the vehicle were explicit: its implicit step's matrix I - h.J was singular",
    ),
    (
        "battery.soc_held_steps",
        "step(s) drove the pack past empty or full: its SOC was held at 0 or 1, and the energy drawn beyond it came from nowhere",
    ),
];

/// The battery's mass [kg], which the truck's mass follows when the battery is another unit
/// ([`crate::truck::linked::sprung_mass_with_pack`]); a unit without it leaves the paper pack's mass.
pub const PACK_MASS: &str = "battery.mass";

/// One term of the energy audit and the outputs it is made of.
pub struct AuditTerm {
    pub name: &'static str,
    pub outputs: &'static [&'static str],
}

/// The energy audit's terms: a unit that lacks an output leaves its term unknown, and the
/// audit then reports no residual (it would hide the unknown term).
pub const AUDIT_TERMS: &[AuditTerm] = &[
    AuditTerm {
        name: "starter work",
        outputs: &["engine.starter_work"],
    },
    AuditTerm {
        name: "battery energy",
        outputs: &["battery.chemical_power"],
    },
    AuditTerm {
        name: "engine losses",
        outputs: &["engine.brake_work"],
    },
    AuditTerm {
        name: "engine kinetic energy",
        outputs: &["engine.kinetic_energy"],
    },
    AuditTerm {
        name: "driveline losses",
        outputs: &DRIVELINE_LOSSES,
    },
    AuditTerm {
        name: "shift losses",
        outputs: &["driveline.shift_loss_energy"],
    },
    AuditTerm {
        name: "driveline stored energy",
        outputs: &["driveline.stored_energy"],
    },
    AuditTerm {
        name: "motor losses",
        outputs: &["motor.electrical_power", "motor.mechanical_power"],
    },
    AuditTerm {
        name: "battery losses",
        outputs: &["battery.loss_power", "battery.coulombic_loss_power"],
    },
    AuditTerm {
        name: "wheel work",
        outputs: &["vehicle.axle_power"],
    },
    AuditTerm {
        name: "aerodynamic drag",
        outputs: &["vehicle.aero_power"],
    },
    AuditTerm {
        name: "rolling resistance",
        outputs: &["vehicle.rolling_power"],
    },
    AuditTerm {
        name: "grade work",
        outputs: &["vehicle.grade_power"],
    },
    AuditTerm {
        name: "brakes",
        outputs: &["vehicle.brake_power"],
    },
    AuditTerm {
        name: "wheel losses",
        outputs: &[
            "vehicle.bearing_power",
            "vehicle.slip_power",
            "vehicle.heave_damping_power",
        ],
    },
    AuditTerm {
        name: "vehicle kinetic energy",
        outputs: &["vehicle.kinetic_energy"],
    },
];
