//! The lithium-ion pack as an FMI 2.0 co-simulation FMU, with the battery contract's interface
//! (docs/interface.md): its variables, declared once, bound to the [`LiIon`] model.

use crate::model::{LiIon, LiIonParams, ModuleMaps};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use fmu_battery::PowerLimits;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The module maps shipped in the FMU's resources, used unless the table parameters name others.
const RINT_TABLE: &str = "battery_module_li7.csv";
const TEMPERATURE_TABLE: &str = "battery_module_li7_temperature.csv";

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    terminal_voltage: f64,
    soc: f64,
    open_circuit_voltage: f64,
    limits: PowerLimits,
    terminal_power: f64,
    loss_power: f64,
    chemical_power: f64,
    coulombic_loss_power: f64,
    temperature: f64,
    heat_power: f64,
    mass: f64,
}

/// FMU state: parameters, the input, the pack once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LiIonFmu {
    resources: PathBuf,
    maps: fmi_export::Kept<ModuleMaps>,
    params: LiIonParams,
    module_count: i32,
    string_count: i32,
    soc_initial: f64,
    rint_table: String,
    temperature_table: String,
    current: f64,
    pack: Option<LiIon>,
    /// Steps since the initialization whose current drove the pack past empty or full.
    soc_held_steps: i32,
    out: Outputs,
}

impl LiIonFmu {
    /// The pack as built at initialization, for Rust code that uses the model directly (the
    /// DP); `None` before initialization.
    pub fn pack(&self) -> Option<&LiIon> {
        self.pack.as_ref()
    }

    fn update_outputs(&mut self) {
        let Some(pack) = &self.pack else { return };
        let i = self.current;
        let e = pack.terminal_voltage(i);
        self.out = Outputs {
            terminal_voltage: e,
            soc: pack.soc(),
            open_circuit_voltage: pack.open_circuit_voltage(),
            limits: pack.power_limits(),
            terminal_power: e * i,
            loss_power: pack.loss_power(i),
            chemical_power: pack.chemical_power(i),
            coulombic_loss_power: pack.coulombic_loss_power(i),
            temperature: pack.temperature(),
            heat_power: pack.heat_power(i),
            mass: pack.mass(),
        };
    }
}

impl LiIonFmu {
    /// The module's resistance and temperature tables named by `rint` and `temperature`: files
    /// in the resources folder, or paths.
    fn read_maps(resources: &Path, rint: &str, temperature: &str) -> Result<ModuleMaps, String> {
        let path = |name: &str| fmi_export::resource_path(resources, name);
        ModuleMaps::read(&path(rint), &path(temperature)).map_err(|e| format!("module tables: {e}"))
    }

    /// What the two tables' names key the kept maps by.
    fn maps_key(rint: &str, temperature: &str) -> String {
        format!("{rint}\n{temperature}")
    }
}

impl FmuModel for LiIonFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.LiIon",
            model_identifier: "hevesim_li_ion",
            description: "Lithium-ion pack: Saft 6-7 A.h modules (ADVISOR ESS_LI7_temp) in series strings, \
                          Rint over SOC and temperature (0-41 C), capacity and coulombic efficiency by temperature, \
                          one lumped thermal mass cooled by the ambient air (a fan above 35 C)",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[RINT_TABLE, TEMPERATURE_TABLE],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = LiIonParams::default();
        vec![
            d.real("current", "A", "Bus current drawn from the pack, positive when discharging [A]")
                .input(0.0)
                .rw(|m| m.current, |m, v| m.current = v),
            d.real("terminal_voltage", "V", "Pack terminal voltage Voc - R i [V]").output().ro(|m| m.out.terminal_voltage),
            d.real("soc", "1", "State of charge, fraction of the capacity at the pack's temperature [1]").output().ro(|m| m.out.soc),
            d.real("open_circuit_voltage", "V", "Pack open-circuit voltage Voc(T, SOC) [V]")
                .output()
                .ro(|m| m.out.open_circuit_voltage),
            d.real("max_discharge_power", "W", "Sustained power the pack can deliver at its terminals within the voltage and SOC limits, >= 0 [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.limits.discharge),
            d.real("max_charge_power", "W", "Sustained power the pack can accept at its terminals within the voltage and SOC limits, >= 0 [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.limits.charge),
            d.real("terminal_power", "W", "Electrical power delivered at the terminals e i, positive when discharging [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.terminal_power),
            d.real("loss_power", "W", "Power dissipated in the pack's resistance [W]").output().ro(|m| m.out.loss_power),
            d.real("chemical_power", "W", "Power drawn from the chemistry: Voc times the SOC-changing current, negative when charging [W]")
                .output()
                .ro(|m| m.out.chemical_power),
            d.real("coulombic_loss_power", "W", "Charging power lost to the coulombic inefficiency [W]")
                .output()
                .ro(|m| m.out.coulombic_loss_power),
            d.real("temperature", "K", "Pack temperature [K]").output().display("degC").ro(|m| m.out.temperature),
            d.real("heat_power", "W", "Heat released in the pack: resistive and coulombic losses [W]").output().ro(|m| m.out.heat_power),
            d.real("mass", "kg", "Pack mass: modules x strings x module mass [kg]").output().ro(|m| m.out.mass),
            d.integer("module_count", "Modules in series in each string [1]")
                .parameter(p.modules as i32)
                .min(1.0)
                .rw(|m| m.module_count, |m, v| m.module_count = v),
            d.integer("string_count", "Strings of modules in parallel [1]")
                .parameter(p.strings as i32)
                .min(1.0)
                .rw(|m| m.string_count, |m, v| m.string_count = v),
            d.real("soc_initial", "1", "State of charge at the start time [1]")
                .parameter(0.6)
                .min(0.0)
                .max(1.0)
                .rw(|m| m.soc_initial, |m, v| m.soc_initial = v),
            d.real("ambient_temperature", "K", "Temperature of the air around the pack; the pack starts at it [K]")
                .parameter(p.ambient_temperature)
                .display("degC")
                .min(200.0)
                .max(350.0)
                .rw(|m| m.params.ambient_temperature, |m, v| m.params.ambient_temperature = v),
            d.real("fan_on_temperature", "K", "Pack temperature above which the cooling fan runs [K]")
                .parameter(p.fan_on_temperature)
                .display("degC")
                .min(200.0)
                .rw(|m| m.params.fan_on_temperature, |m, v| m.params.fan_on_temperature = v),
            d.real("thermal_resistance_fan_off", "K/W", "Thermal resistance from one module to the air, fan off (ADVISOR's still air) [K/W]")
                .parameter(p.thermal_resistance_fan_off)
                .min(1e-6)
                .rw(|m| m.params.thermal_resistance_fan_off, |m, v| m.params.thermal_resistance_fan_off = v),
            d.real("thermal_resistance_fan_on", "K/W", "Thermal resistance from one module to the air, fan on (ADVISOR's forced air) [K/W]")
                .parameter(p.thermal_resistance_fan_on)
                .min(1e-6)
                .rw(|m| m.params.thermal_resistance_fan_on, |m, v| m.params.thermal_resistance_fan_on = v),
            d.real("module_mass", "kg", "Mass of one module [kg]")
                .parameter(p.module_mass)
                .min(1e-6)
                .rw(|m| m.params.module_mass, |m, v| m.params.module_mass = v),
            d.real("specific_heat", "J/(kg.K)", "Heat capacity of the module's material [J/(kg.K)]")
                .parameter(p.specific_heat)
                .min(1e-6)
                .rw(|m| m.params.specific_heat, |m, v| m.params.specific_heat = v),
            d.real("min_module_voltage", "V", "Lowest module terminal voltage allowed when discharging [V]")
                .parameter(p.min_module_voltage)
                .min(0.1)
                .rw(|m| m.params.min_module_voltage, |m, v| m.params.min_module_voltage = v),
            d.real("max_module_voltage", "V", "Highest module terminal voltage allowed when charging [V]")
                .parameter(p.max_module_voltage)
                .min(0.1)
                .rw(|m| m.params.max_module_voltage, |m, v| m.params.max_module_voltage = v),
            d.real("soc_min", "1", "SOC at which the available discharge power reaches zero [1]")
                .parameter(p.soc_min)
                .min(0.0)
                .max(1.0)
                .rw(|m| m.params.soc_min, |m, v| m.params.soc_min = v),
            d.real("soc_max", "1", "SOC at which the accepted charge power reaches zero [1]")
                .parameter(p.soc_max)
                .min(0.0)
                .max(1.0)
                .rw(|m| m.params.soc_max, |m, v| m.params.soc_max = v),
            d.real("soc_taper", "1", "SOC band over which the available power tapers to zero at soc_min and soc_max [1]")
                .parameter(p.soc_taper)
                .min(1e-6)
                .rw(|m| m.params.soc_taper, |m, v| m.params.soc_taper = v),
            d.string("rint_table", "Module Rint CSV (columns temperature_C, soc, open_circuit_voltage_V, discharge_resistance_ohm, charge_resistance_ohm): a file in resources/ or a path")
                .parameter(RINT_TABLE)
                .rw(|m| &m.rint_table, |m, v| m.rint_table = v.to_owned()),
            d.string("temperature_table", "Module CSV by temperature (columns temperature_C, capacity_Ah, coulombic_efficiency): a file in resources/ or a path")
                .parameter(TEMPERATURE_TABLE)
                .rw(|m| &m.temperature_table, |m, v| m.temperature_table = v.to_owned()),
            d.integer("soc_held_steps", "Steps since the start in which the current drove the pack past empty or full and its SOC was held at 0 or 1: 0 in a sound run, and a run with any is not to be trusted [1]")
                .output()
                .ro(|m| m.soc_held_steps),
        ]
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        let mut maps = fmi_export::Kept::default();
        maps.get(&Self::maps_key(RINT_TABLE, TEMPERATURE_TABLE), || {
            Self::read_maps(resources, RINT_TABLE, TEMPERATURE_TABLE)
        })?;
        Ok(LiIonFmu {
            resources: resources.to_owned(),
            maps,
            params: LiIonParams::default(),
            module_count: 0,
            string_count: 0,
            soc_initial: 0.0,
            rint_table: String::new(),
            temperature_table: String::new(),
            current: 0.0,
            pack: None,
            soc_held_steps: 0,
            out: Outputs::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.pack.as_ref().map_or(Ok(()), LiIon::check_state)
    }

    fn initialize(&mut self, _start_time: f64, log: &LogSink) -> Result<(), String> {
        let key = Self::maps_key(&self.rint_table, &self.temperature_table);
        let (maps, loaded) = self.maps.get(&key, || {
            Self::read_maps(&self.resources, &self.rint_table, &self.temperature_table)
        })?;
        if loaded {
            log.event(|| {
                format!(
                    "module tables loaded from {} and {}",
                    self.rint_table, self.temperature_table
                )
            });
        }
        self.soc_held_steps = 0;
        self.params.modules =
            u32::try_from(self.module_count).map_err(|_| "module_count must be at least 1")?;
        self.params.strings =
            u32::try_from(self.string_count).map_err(|_| "string_count must be at least 1")?;
        let pack = LiIon::new(self.params.clone(), maps, self.soc_initial)?;
        log.event(|| {
            format!(
                "pack of {} x {} modules: {:.0} V open-circuit, {:.2} A.h, {:.1} kg, at {:.1} C",
                self.params.modules,
                self.params.strings,
                pack.open_circuit_voltage(),
                pack.capacity_ah(),
                pack.mass(),
                pack.temperature() - crate::model::ZERO_CELSIUS
            )
        });
        self.pack = Some(pack);
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &LogSink) -> Result<(), StepError> {
        let pack = self
            .pack
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        if pack.step(self.current, h) {
            self.soc_held_steps += 1;
            let soc = pack.soc();
            log.warning(|| {
                format!("SOC held at {soc}: the current drove the pack past empty or full")
            });
        }
        self.update_outputs();
        Ok(())
    }
}
