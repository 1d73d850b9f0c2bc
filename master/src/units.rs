//! Conversions at the edges: everything inside is SI (m/s, rad/s, kg, J); miles, gallons, mph
//! and rpm appear only where a result is printed or a paper's figure is read, and they are
//! converted here, once.

/// Diesel density [kg/L] of the ADVISOR map.
pub const FUEL_DENSITY: f64 = 0.843;
/// Diesel lower heating value [J/kg] of the ADVISOR map.
pub const FUEL_LHV: f64 = 43.0e6;
const LITRES_PER_GALLON: f64 = 3.785_411_784;
/// One mile [m].
pub const METRES_PER_MILE: f64 = 1609.344;

/// US gallons of `fuel_kg` of diesel.
pub fn gallons(fuel_kg: f64) -> f64 {
    fuel_kg / FUEL_DENSITY / LITRES_PER_GALLON
}

/// Miles per US gallon of `fuel_kg` of diesel over `distance` [m].
pub fn mpg(distance: f64, fuel_kg: f64) -> f64 {
    distance / METRES_PER_MILE / gallons(fuel_kg)
}

/// One mile per hour [m/s].
pub const MPH: f64 = 0.44704;

/// One revolution per minute [rad/s].
pub const RPM: f64 = std::f64::consts::PI / 30.0;

/// A number as a person reads it: 7367.302274, 6.34461e-7, 49000.
pub fn number(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e7) {
        format!("{x:e}")
    } else {
        let fixed = format!("{x:.6}");
        fixed.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}
