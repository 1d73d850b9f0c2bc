//! The physics reference: the hybrid's FUDS fuel [kg] and energy-audit residual [fraction of
//! the fuel energy] on the physics of issue 27 (the controller computing with the plant's own
//! numbers: the V6 map's 128 kW, the motor envelope's 49.6 kW, the driver's road load from the
//! vehicle's), rule-based, one run from SOC 0.6 at 10 ms through the FMUs. Speed work keeps
//! both to the bit (`cargo xtask bench` checks it, and the test
//! `the_physics_is_the_benchmarks_reference_to_the_bit`); a change of physics or numerics
//! moves them in its own commit, saying why. (Before issue 27: 1.985378 kg, −0.0755 %. The
//! literal was 1 ulp off, 1.985_355_940_957_266, until the check was made to the bit.)

/// The reference fuel [kg].
pub const REFERENCE_FUEL_KG: f64 = 1.985_355_940_957_265_9;
/// The reference audit residual [fraction of the fuel energy].
pub const REFERENCE_RESIDUAL: f64 = -7.014_686_145_942_709e-4;

/// Whether `fuel` [kg] and `residual` are the reference's, to the bit.
pub fn is_reference(fuel: f64, residual: f64) -> bool {
    fuel.to_bits() == REFERENCE_FUEL_KG.to_bits()
        && residual.to_bits() == REFERENCE_RESIDUAL.to_bits()
}
