//! Lithium-ion pack physics, free of FMI: strings of identical modules in series, in parallel.
//!
//! Each module is ADVISOR's Rint model of the Saft 6–7 A·h module (ESS_LI7_temp): terminal
//! voltage `e = Voc(T, SOC) − R(T, SOC)·i`, with the discharge or the charge resistance by the
//! sign of the current (positive when discharging), interpolated in temperature and SOC and
//! held at the ends of the measured 0–41 °C. Capacity and coulombic efficiency follow the
//! temperature too. The pack is one lumped thermal mass: its Rint and coulombic losses heat it,
//! and it loses heat to the ambient air through ADVISOR's thermal resistance, lower when the
//! fan runs (above 35 °C). Temperatures are kelvin inside; the data's °C become K on reading.

use fmu_battery::{rint_current, PowerLimits, RintLimits};
use lookup::{DataError, DataFile, Table1D, Table2D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// 0 °C in kelvin.
pub const ZERO_CELSIUS: f64 = 273.15;

/// One module's measured maps: over (temperature [K], SOC [1]) and over temperature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModuleMaps {
    /// Open-circuit voltage per module [V].
    pub open_circuit_voltage: Table2D,
    /// Resistance per module while discharging [Ω].
    pub discharge_resistance: Table2D,
    /// Resistance per module while charging [Ω].
    pub charge_resistance: Table2D,
    /// Capacity at C/3 [A·h].
    pub capacity_ah: Table1D,
    /// Fraction of the charging current stored [1].
    pub coulombic_efficiency: Table1D,
}

impl ModuleMaps {
    /// Reads the Rint file (`temperature_C`, `soc`, `open_circuit_voltage_V`,
    /// `discharge_resistance_ohm`, `charge_resistance_ohm`, one point per row) and the
    /// temperature file (`temperature_C`, `capacity_Ah`, `coulombic_efficiency`).
    pub fn read(rint: &Path, temperature: &Path) -> Result<Self, DataError> {
        let f = DataFile::read(rint)?;
        let kelvin: Vec<f64> = f
            .column("temperature_C")?
            .iter()
            .map(|c| c + ZERO_CELSIUS)
            .collect();
        let soc = f.column("soc")?;
        let map = |col: &str| -> Result<Table2D, DataError> {
            let z = f.column(col)?;
            if z.iter().any(|&v| v <= 0.0) {
                return Err(f.table_error(format!("column \"{col}\" must be positive")));
            }
            Table2D::from_long(&kelvin, soc, z).map_err(|e| f.table_error(e))
        };
        let t = DataFile::read(temperature)?;
        let axis: Vec<f64> = t
            .column("temperature_C")?
            .iter()
            .map(|c| c + ZERO_CELSIUS)
            .collect();
        let by_temperature = |col: &str, max: f64| -> Result<Table1D, DataError> {
            let y = t.column(col)?.to_vec();
            if y.iter().any(|&v| !(v > 0.0 && v <= max)) {
                return Err(t.table_error(format!("column \"{col}\" must be in (0, {max}]")));
            }
            Table1D::new(axis.clone(), y).map_err(|e| t.table_error(e))
        };
        Ok(ModuleMaps {
            open_circuit_voltage: map("open_circuit_voltage_V")?,
            discharge_resistance: map("discharge_resistance_ohm")?,
            charge_resistance: map("charge_resistance_ohm")?,
            capacity_ah: by_temperature("capacity_Ah", f64::INFINITY)?,
            coulombic_efficiency: by_temperature("coulombic_efficiency", 1.0)?,
        })
    }
}

/// Pack parameters (per-module values scale to the pack by its layout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiIonParams {
    /// Modules in series in each string.
    pub modules: u32,
    /// Strings in parallel.
    pub strings: u32,
    /// Lowest and highest module terminal voltage allowed [V] (ADVISOR: 6.0 and 11.7 V).
    pub min_module_voltage: f64,
    pub max_module_voltage: f64,
    /// SOC at which the available discharge (charge) power reaches zero, and the band over
    /// which it tapers there [1].
    pub soc_min: f64,
    pub soc_max: f64,
    pub soc_taper: f64,
    /// Mass of one module [kg] and the heat capacity of its material [J/(kg·K)] (ADVISOR:
    /// 1.13472 kg, 795 J/(kg·K)).
    pub module_mass: f64,
    pub specific_heat: f64,
    /// Temperature of the air around the pack, and at which its fan starts [K].
    pub ambient_temperature: f64,
    pub fan_on_temperature: f64,
    /// Thermal resistance from one module to the air with the fan off and on [K/W].
    pub thermal_resistance_fan_off: f64,
    pub thermal_resistance_fan_on: f64,
}

impl LiIonParams {
    /// ADVISOR's thermal resistance of a module [K/W]: `(1/h + thickness/conductivity) / area`
    /// with its case (1 mm at 15 W/(m·K)) and 0.032 m² of surface; `h` is 4 W/(m²·K) in still
    /// air, and with the fan `30·(v/5)^0.8` at the air speed v its 0.07/12 kg/s of air reach in
    /// its 0.0011 m² duct (ρ = 1.16 kg/m³).
    pub fn advisor_thermal_resistance(fan: bool) -> f64 {
        let h = if fan {
            let v = (0.07 / 12.0) / (1.16 * 0.0011);
            30.0 * (v / 5.0f64).powf(0.8)
        } else {
            4.0
        };
        (1.0 / h + 0.001 / 15.0) / 0.032
    }
}

impl Default for LiIonParams {
    /// A pack of the production class: 31 modules (93 cells, 336 V at SOC 0.6 and 25 °C) in one
    /// string, 2.4 kWh, on a 25 °C day.
    fn default() -> Self {
        LiIonParams {
            modules: 31,
            strings: 1,
            min_module_voltage: 6.0,
            max_module_voltage: 11.7,
            soc_min: 0.3,
            soc_max: 0.9,
            soc_taper: 0.02,
            module_mass: 1.13472,
            specific_heat: 795.0,
            ambient_temperature: ZERO_CELSIUS + 25.0,
            fan_on_temperature: ZERO_CELSIUS + 35.0,
            thermal_resistance_fan_off: Self::advisor_thermal_resistance(false),
            thermal_resistance_fan_on: Self::advisor_thermal_resistance(true),
        }
    }
}

/// The pack: its SOC and its temperature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiIon {
    params: LiIonParams,
    /// The module's maps, shared (read-only) with snapshots and copies.
    maps: fmi_export::Shared<ModuleMaps>,
    soc: f64,
    temperature: f64,
}

impl LiIon {
    /// The pack from `params` and `maps` at `soc0`, at the ambient temperature; an error naming
    /// a parameter it cannot take.
    pub fn new(
        params: LiIonParams,
        maps: impl Into<fmi_export::Shared<ModuleMaps>>,
        soc0: f64,
    ) -> Result<Self, String> {
        let p = &params;
        let positive = [
            ("module_mass", p.module_mass),
            ("specific_heat", p.specific_heat),
            ("ambient_temperature", p.ambient_temperature),
            ("thermal_resistance_fan_off", p.thermal_resistance_fan_off),
            ("thermal_resistance_fan_on", p.thermal_resistance_fan_on),
            ("soc_taper", p.soc_taper),
        ];
        if let Some((name, x)) = positive.iter().find(|(_, x)| !(*x > 0.0 && x.is_finite())) {
            return Err(format!("{name} = {x}: it must be a positive number"));
        }
        if p.modules == 0 || p.strings == 0 {
            return Err("module_count and string_count must be at least 1".into());
        }
        if !(0.0 < p.min_module_voltage && p.min_module_voltage < p.max_module_voltage) {
            return Err(format!(
                "min_module_voltage {} V must be positive and below max_module_voltage {} V",
                p.min_module_voltage, p.max_module_voltage
            ));
        }
        if !(0.0..=1.0).contains(&soc0) {
            return Err(format!("soc_initial = {soc0}: it must be within 0 and 1"));
        }
        let temperature = params.ambient_temperature;
        Ok(LiIon {
            params,
            maps: maps.into(),
            soc: soc0,
            temperature,
        })
    }

    pub fn params(&self) -> &LiIonParams {
        &self.params
    }

    /// The same pack at `soc` (clamped to 0..1), its temperature kept: for quasi-static use.
    pub fn with_soc(&self, soc: f64) -> LiIon {
        LiIon {
            soc: soc.clamp(0.0, 1.0),
            ..self.clone()
        }
    }

    /// The fraction of a charging current stored, at the pack's temperature [1].
    pub fn coulombic_efficiency(&self) -> f64 {
        self.maps.coulombic_efficiency.eval(self.temperature)
    }

    /// Whether the pack's state is one its step can go on from: an SOC within 0–1 and a
    /// temperature above absolute zero.
    pub fn check_state(&self) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.soc) {
            return Err(format!("its SOC {} is outside 0-1", self.soc));
        }
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(format!(
                "its temperature {} K is not a temperature",
                self.temperature
            ));
        }
        Ok(())
    }

    /// State of charge [1].
    pub fn soc(&self) -> f64 {
        self.soc
    }

    /// The pack's temperature [K].
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// Modules in series.
    fn series(&self) -> f64 {
        f64::from(self.params.modules)
    }

    /// Strings in parallel.
    fn parallel(&self) -> f64 {
        f64::from(self.params.strings)
    }

    /// The pack's open-circuit voltage [V].
    pub fn open_circuit_voltage(&self) -> f64 {
        self.series()
            * self
                .maps
                .open_circuit_voltage
                .eval(self.temperature, self.soc)
    }

    /// The pack's resistance for a current of this sign (positive: discharging) [Ω].
    pub fn resistance(&self, current: f64) -> f64 {
        let map = if current >= 0.0 {
            &self.maps.discharge_resistance
        } else {
            &self.maps.charge_resistance
        };
        map.eval(self.temperature, self.soc) * self.series() / self.parallel()
    }

    /// The pack's capacity at its temperature [A·h].
    pub fn capacity_ah(&self) -> f64 {
        self.maps.capacity_ah.eval(self.temperature) * self.parallel()
    }

    /// The pack's mass [kg].
    pub fn mass(&self) -> f64 {
        self.series() * self.parallel() * self.params.module_mass
    }

    /// The current that changes the SOC: all of a discharge, the stored part of a charge [A].
    fn stored_current(&self, current: f64) -> f64 {
        if current >= 0.0 {
            current
        } else {
            self.coulombic_efficiency() * current
        }
    }

    /// Terminal voltage at `current` [V].
    pub fn terminal_voltage(&self, current: f64) -> f64 {
        self.open_circuit_voltage() - self.resistance(current) * current
    }

    /// Power dissipated in the resistance [W].
    pub fn loss_power(&self, current: f64) -> f64 {
        self.resistance(current) * current * current
    }

    /// Power drawn from the chemistry, Voc times the SOC-changing current, negative when
    /// charging [W].
    pub fn chemical_power(&self, current: f64) -> f64 {
        self.open_circuit_voltage() * self.stored_current(current)
    }

    /// Charging power lost to the coulombic inefficiency, ≥ 0 [W].
    pub fn coulombic_loss_power(&self, current: f64) -> f64 {
        self.open_circuit_voltage() * (self.stored_current(current) - current)
    }

    /// Heat released in the pack: the resistive and the coulombic losses [W].
    pub fn heat_power(&self, current: f64) -> f64 {
        self.loss_power(current) + self.coulombic_loss_power(current)
    }

    /// The pack's thermal resistance to the air now [K/W] (modules in parallel to the air).
    pub fn thermal_resistance(&self) -> f64 {
        let p = &self.params;
        let module = if self.temperature > p.fan_on_temperature {
            p.thermal_resistance_fan_on
        } else {
            p.thermal_resistance_fan_off
        };
        module / (self.series() * self.parallel())
    }

    /// The pack's heat capacity [J/K].
    pub fn heat_capacity(&self) -> f64 {
        self.mass() * self.params.specific_heat
    }

    /// Sustained terminal power within the voltage limits, tapering to zero at the SOC window's
    /// ends: the lead-acid pack's rule ([`RintLimits`]), so the two compare on equal terms.
    pub fn power_limits(&self) -> PowerLimits {
        let p = &self.params;
        let limits = RintLimits {
            v_min: self.series() * p.min_module_voltage,
            v_max: self.series() * p.max_module_voltage,
            soc_min: p.soc_min,
            soc_max: p.soc_max,
            soc_taper: p.soc_taper,
        };
        limits.power(
            self.open_circuit_voltage(),
            self.resistance(1.0),
            self.resistance(-1.0),
            self.soc,
        )
    }

    /// The current that draws terminal power `power` in steady state, `None` if the pack
    /// cannot deliver it [A]: for quasi-static use (dynamic programming).
    pub fn current_for_power(&self, power: f64) -> Option<f64> {
        rint_current(self.open_circuit_voltage(), self.resistance(power), power)
    }

    /// Advances by `h` [s] with `current` [A] held: the SOC by the stored charge, the
    /// temperature exactly for the heat of this step (a first-order lag to the ambient air).
    /// Returns whether the SOC had to be held at 0 or 1.
    pub fn step(&mut self, current: f64, h: f64) -> bool {
        let heat = self.heat_power(current);
        let r = self.thermal_resistance();
        let tau = r * self.heat_capacity();
        let steady = self.params.ambient_temperature + heat * r;
        let soc = self.soc - self.stored_current(current) * h / (3600.0 * self.capacity_ah());
        self.temperature = steady + (self.temperature - steady) * (-h / tau).exp();
        self.soc = soc.clamp(0.0, 1.0);
        self.soc != soc
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn maps() -> ModuleMaps {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        ModuleMaps::read(
            &data.join("battery_module_li7.csv"),
            &data.join("battery_module_li7_temperature.csv"),
        )
        .unwrap()
    }

    fn pack(ambient_c: f64) -> LiIon {
        let params = LiIonParams {
            ambient_temperature: ZERO_CELSIUS + ambient_c,
            ..LiIonParams::default()
        };
        LiIon::new(params, maps(), 0.6).unwrap()
    }

    #[test]
    fn the_pack_is_the_sum_of_its_modules_as_advisor_measured_them() {
        let p = pack(25.0);
        // 31 modules of 10.848 V at SOC 0.6 and 25 C; 0.01515 Ohm each discharging.
        assert_relative_eq!(
            p.open_circuit_voltage(),
            31.0 * 10.848,
            max_relative = 1e-12
        );
        assert_relative_eq!(p.resistance(10.0), 31.0 * 0.01515, max_relative = 1e-12);
        assert_relative_eq!(p.capacity_ah(), 7.035, max_relative = 1e-12);
        assert_relative_eq!(p.mass(), 31.0 * 1.13472, max_relative = 1e-12);
        let kwh = p.open_circuit_voltage() * p.capacity_ah() / 1e3;
        assert!((2.3..2.5).contains(&kwh), "{kwh} kWh");
        // Two strings: twice the capacity, half the resistance.
        let two = LiIon::new(
            LiIonParams {
                strings: 2,
                ..LiIonParams::default()
            },
            maps(),
            0.6,
        )
        .unwrap();
        assert_relative_eq!(
            two.capacity_ah(),
            2.0 * p.capacity_ah(),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            two.resistance(1.0),
            0.5 * p.resistance(1.0),
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_terminal_power_is_the_chemistry_less_every_loss() {
        let p = pack(25.0);
        for current in [120.0, -80.0, 0.0] {
            let terminal = p.terminal_voltage(current) * current;
            let balance =
                p.chemical_power(current) - p.loss_power(current) - p.coulombic_loss_power(current);
            assert_relative_eq!(terminal, balance, max_relative = 1e-12, epsilon = 1e-9);
        }
        assert!(p.coulombic_loss_power(-80.0) > 0.0 && p.coulombic_loss_power(80.0) == 0.0);
    }

    #[test]
    fn a_cold_pack_holds_less_charge_and_takes_less_regeneration() {
        let (cold, warm) = (pack(0.0), pack(25.0));
        assert!(cold.capacity_ah() < 0.85 * warm.capacity_ah());
        assert!(
            cold.power_limits().charge < 0.5 * warm.power_limits().charge,
            "{:?} {:?}",
            cold.power_limits(),
            warm.power_limits()
        );
        assert!(cold.resistance(-1.0) > 2.0 * warm.resistance(-1.0));
    }

    #[test]
    fn the_pack_heats_by_its_losses_and_cools_to_the_air() {
        let mut p = pack(25.0);
        let (h, current) = (1.0, 100.0);
        let heat = p.heat_power(current);
        let c = p.heat_capacity();
        p.step(current, h);
        // Over one second the rise is heat / heat capacity, to first order in h / tau.
        assert_relative_eq!(
            p.temperature() - (ZERO_CELSIUS + 25.0),
            heat * h / c,
            max_relative = 1e-3
        );
        // Held long enough it settles where the heat crosses the thermal resistance, with the
        // fan on above 35 C.
        let mut q = pack(25.0);
        for _ in 0..200_000 {
            q.step(60.0, 0.1);
            q.soc = 0.6;
        }
        let rise = q.temperature() - (ZERO_CELSIUS + 25.0);
        assert_relative_eq!(
            rise,
            q.heat_power(60.0) * q.thermal_resistance(),
            max_relative = 1e-6
        );
        assert!(rise > 10.0, "{rise} K");
        let fan = q.params.thermal_resistance_fan_on;
        assert!(
            (q.thermal_resistance() - fan / 31.0).abs() < 1e-12,
            "the fan runs at {} K",
            q.temperature()
        );
    }

    #[test]
    fn the_soc_moves_by_the_stored_charge() {
        let mut p = pack(25.0);
        p.step(-70.35, 36.0);
        // 70.35 A for 36 s is 0.7035 A·h, 0.1 of the capacity, of which 99 % is stored.
        assert_relative_eq!(p.soc(), 0.6 + 0.099, max_relative = 1e-9);
        assert!(LiIon::new(
            LiIonParams {
                strings: 0,
                ..LiIonParams::default()
            },
            maps(),
            0.6
        )
        .is_err());
        assert!(LiIon::new(LiIonParams::default(), maps(), 1.5)
            .unwrap_err()
            .contains("soc_initial"));
    }

    #[test]
    fn advisors_thermal_resistance_is_as_its_formula_gives() {
        // h = 30 (4.571 / 5)^0.8 = 27.9 W/(m^2 K) with the fan; 4 without.
        assert_relative_eq!(
            LiIonParams::advisor_thermal_resistance(true),
            1.1217,
            max_relative = 1e-3
        );
        assert_relative_eq!(
            LiIonParams::advisor_thermal_resistance(false),
            7.8146,
            max_relative = 1e-3
        );
    }
}
