//! The units our variables may carry, with their SI base-unit exponents and display units.
//! A unit not listed here is refused when the catalog is built, so every unit an FMU names
//! is defined in its model description.

use model_description::{BaseUnit, DisplayUnit, Unit};

/// (name, [kg, m, s, A, K, rad], factor, display units as (name, factor, offset): shown as
/// factor × value + offset)
type UnitRow = (
    &'static str,
    [i32; 6],
    f64,
    &'static [(&'static str, f64, f64)],
);

const RAD_S_TO_RPM: f64 = 30.0 / std::f64::consts::PI;
const M_S_TO_MPH: f64 = 1.0 / 0.44704;

const UNITS: &[UnitRow] = &[
    ("1", [0, 0, 0, 0, 0, 0], 1.0, &[("%", 100.0, 0.0)]),
    ("s", [0, 0, 1, 0, 0, 0], 1.0, &[]),
    ("s/m", [0, -1, 1, 0, 0, 0], 1.0, &[]),
    ("s2/m", [0, -1, 2, 0, 0, 0], 1.0, &[]),
    ("1/s", [0, 0, -1, 0, 0, 0], 1.0, &[]),
    ("kg", [1, 0, 0, 0, 0, 0], 1.0, &[("g", 1000.0, 0.0)]),
    ("kg/s", [1, 0, -1, 0, 0, 0], 1.0, &[("g/s", 1000.0, 0.0)]),
    ("kg/J", [0, -2, 2, 0, 0, 0], 1.0, &[("g/kWh", 3.6e9, 0.0)]),
    (
        "m",
        [0, 1, 0, 0, 0, 0],
        1.0,
        &[("mi", 1.0 / 1609.344, 0.0), ("km", 1e-3, 0.0)],
    ),
    (
        "m/s",
        [0, 1, -1, 0, 0, 0],
        1.0,
        &[("mph", M_S_TO_MPH, 0.0), ("km/h", 3.6, 0.0)],
    ),
    ("m/s2", [0, 1, -2, 0, 0, 0], 1.0, &[]),
    (
        "rad",
        [0, 0, 0, 0, 0, 1],
        1.0,
        &[("deg", 180.0 / std::f64::consts::PI, 0.0)],
    ),
    (
        "rad/s",
        [0, 0, -1, 0, 0, 1],
        1.0,
        &[("rpm", RAD_S_TO_RPM, 0.0)],
    ),
    ("rad/s2", [0, 0, -2, 0, 0, 1], 1.0, &[]),
    ("N", [1, 1, -2, 0, 0, 0], 1.0, &[]),
    ("N.m", [1, 2, -2, 0, 0, 0], 1.0, &[]),
    ("N.m.s/rad", [1, 2, -1, 0, 0, -1], 1.0, &[]),
    ("N.m.s2/rad2", [1, 2, 0, 0, 0, -2], 1.0, &[]),
    ("kg.s/rad", [1, 0, 1, 0, 0, -1], 1.0, &[]),
    ("N.m/rad", [1, 2, -2, 0, 0, -1], 1.0, &[]),
    ("N/m", [1, 0, -2, 0, 0, 0], 1.0, &[]),
    ("m/N", [-1, 0, 2, 0, 0, 0], 1.0, &[]),
    ("N.s/m", [1, 0, -1, 0, 0, 0], 1.0, &[]),
    ("kg.m2", [1, 2, 0, 0, 0, 0], 1.0, &[]),
    ("kg/m", [1, -1, 0, 0, 0, 0], 1.0, &[]),
    ("Pa", [1, -1, -2, 0, 0, 0], 1.0, &[("bar", 1e-5, 0.0)]),
    ("J", [1, 2, -2, 0, 0, 0], 1.0, &[("kWh", 1.0 / 3.6e6, 0.0)]),
    ("W", [1, 2, -3, 0, 0, 0], 1.0, &[("kW", 1e-3, 0.0)]),
    ("V", [1, 2, -3, -1, 0, 0], 1.0, &[]),
    ("A", [0, 0, 0, 1, 0, 0], 1.0, &[]),
    ("A.h", [0, 0, 1, 1, 0, 0], 3600.0, &[]),
    ("Ohm", [1, 2, -3, -2, 0, 0], 1.0, &[]),
    ("F", [-1, -2, 4, 2, 0, 0], 1.0, &[]),
    ("K", [0, 0, 0, 0, 1, 0], 1.0, &[("degC", 1.0, -273.15)]),
    ("K/W", [-1, -2, 3, 0, 1, 0], 1.0, &[]),
    ("J/(kg.K)", [0, 2, -2, 0, -1, 0], 1.0, &[]),
];

/// The FMI unit definition for `name`, or `None` if the project does not know it.
pub fn definition(name: &str) -> Option<Unit> {
    let (name, [kg, m, s, a, k, rad], factor, displays) = *UNITS.iter().find(|u| u.0 == name)?;
    let exp = |e: i32| (e != 0).then_some(e);
    Some(Unit {
        name: name.to_owned(),
        base_unit: Some(BaseUnit {
            kg: exp(kg),
            m: exp(m),
            s: exp(s),
            a: exp(a),
            k: exp(k),
            rad: exp(rad),
            factor: (factor != 1.0).then_some(factor),
            ..BaseUnit::default()
        }),
        display_units: displays
            .iter()
            .map(|&(n, f, o)| DisplayUnit {
                name: n.to_owned(),
                factor: Some(f),
                offset: (o != 0.0).then_some(o),
            })
            .collect(),
    })
}
