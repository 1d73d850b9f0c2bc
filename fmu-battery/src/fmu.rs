//! The battery as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Battery`] model.

use crate::model::{Battery, BatteryParams, ModuleMaps, PowerLimits};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The module map shipped in the FMU's resources, used unless `module_table` names another.
const DEFAULT_TABLE: &str = "battery_module_pb25.csv";

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    terminal_voltage: f64,
    soc: f64,
    open_circuit_voltage: f64,
    v_polarization: f64,
    v_incipient: f64,
    limits: PowerLimits,
    terminal_power: f64,
    loss_power: f64,
    chemical_power: f64,
    coulombic_loss_power: f64,
    mass: f64,
}

/// FMU state: parameters, the input, the pack once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BatteryFmu {
    resources: PathBuf,
    maps: fmi_export::Kept<ModuleMaps>,
    params: BatteryParams,
    module_count: i32,
    soc_initial: f64,
    module_table: String,
    current: f64,
    pack: Option<Battery>,
    /// Steps since the initialization whose current drove the pack past empty or full.
    soc_held_steps: i32,
    out: Outputs,
}

impl BatteryFmu {
    /// The pack as built at initialization from the parameters, for Rust code that uses the
    /// model directly (the DP); `None` before initialization.
    pub fn battery(&self) -> Option<&Battery> {
        self.pack.as_ref()
    }

    /// The module maps named by `table`: a file in the resources folder, or a path.
    fn read_maps(resources: &Path, table: &str) -> Result<ModuleMaps, String> {
        let path = fmi_export::resource_path(resources, table);
        ModuleMaps::read(&path).map_err(|e| format!("module_table: {e}"))
    }

    fn update_outputs(&mut self) {
        let Some(pack) = &self.pack else { return };
        let (vp, vi) = pack.branch_voltages();
        let e = pack.terminal_voltage(self.current);
        self.out = Outputs {
            terminal_voltage: e,
            soc: pack.soc(),
            open_circuit_voltage: pack.open_circuit_voltage(),
            v_polarization: vp,
            v_incipient: vi,
            limits: pack.power_limits(),
            terminal_power: e * self.current,
            loss_power: pack.loss_power(self.current),
            chemical_power: pack.chemical_power(self.current),
            coulombic_loss_power: pack.coulombic_loss_power(self.current),
            mass: pack.mass(),
        };
    }
}

impl FmuModel for BatteryFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Battery",
            model_identifier: "hevesim_battery",
            description: "Lead-acid pack: modules in series, Voc and charge/discharge resistance vs SOC \
                          (ADVISOR ESS_PB25 Hawker Genesis 12 V 25 Ah by default), two RC branches \
                          (terminal ohmic Rb, polarization Cp, incipient Ci), coulombic efficiency on charge",
            version: env!("CARGO_PKG_VERSION"),
            resources: &["battery_module_pb25.csv", "battery_module_pb18.csv", "battery_module_pb16.csv"],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = BatteryParams::default();
        vec![
            d.real("current", "A", "Bus current drawn from the pack, positive when discharging [A]")
                .input(0.0)
                .rw(|m| m.current, |m, v| m.current = v),
            d.real("terminal_voltage", "V", "Pack terminal voltage e_tb [V]").output().ro(|m| m.out.terminal_voltage),
            d.real("soc", "1", "State of charge, fraction of capacity [1]").output().ro(|m| m.out.soc),
            d.real("open_circuit_voltage", "V", "Pack open-circuit voltage Voc(SOC) [V]")
                .output()
                .ro(|m| m.out.open_circuit_voltage),
            d.real("polarization_voltage", "V", "Voltage across the polarization branch Cp, positive when discharging [V]")
                .output()
                .ro(|m| m.out.v_polarization),
            d.real("incipient_voltage", "V", "Voltage across the incipient branch Ci, positive when discharging [V]")
                .output()
                .ro(|m| m.out.v_incipient),
            d.real("max_discharge_power", "W", "Sustained power the pack can deliver at its terminals within the voltage and SOC limits, >= 0 [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.limits.discharge),
            d.real("max_charge_power", "W", "Sustained power the pack can accept at its terminals within the voltage and SOC limits, >= 0 [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.limits.charge),
            d.real("terminal_power", "W", "Electrical power delivered at the terminals e_tb * i, positive when discharging [W]")
                .output()
                .display("kW")
                .ro(|m| m.out.terminal_power),
            d.real("loss_power", "W", "Power dissipated in Rb and the two RC branches [W]")
                .output()
                .ro(|m| m.out.loss_power),
            d.real("chemical_power", "W", "Power drawn from the chemistry: Voc times the SOC-changing current, negative when charging [W]")
                .output()
                .ro(|m| m.out.chemical_power),
            d.real("coulombic_loss_power", "W", "Charging power lost to the coulombic inefficiency [W]")
                .output()
                .ro(|m| m.out.coulombic_loss_power),
            d.integer("module_count", "Number of modules in series [1]")
                .parameter(p.modules as i32)
                .min(1.0)
                .rw(|m| m.module_count, |m, v| m.module_count = v),
            d.real("capacity", "A.h", "Module (and pack) capacity [A.h]")
                .parameter(p.capacity_ah)
                .min(1e-3)
                .rw(|m| m.params.capacity_ah, |m, v| m.params.capacity_ah = v),
            d.real("soc_initial", "1", "State of charge at the start time [1]")
                .parameter(0.6)
                .min(0.0)
                .max(1.0)
                .rw(|m| m.soc_initial, |m, v| m.soc_initial = v),
            d.real("coulombic_efficiency", "1", "Fraction of charging current stored as charge [1]")
                .parameter(p.coulombic_efficiency)
                .min(1e-3)
                .max(1.0)
                .rw(|m| m.params.coulombic_efficiency, |m, v| m.params.coulombic_efficiency = v),
            d.real("ohmic_resistance", "Ohm", "Terminal ohmic resistance Rb per module; must stay below the module map's smallest resistance [Ohm]")
                .parameter(p.ohmic_resistance)
                .min(0.0)
                .rw(|m| m.params.ohmic_resistance, |m, v| m.params.ohmic_resistance = v),
            d.real("polarization_share", "1", "Share of R(SOC) - Rb in the polarization branch; the rest is in the incipient branch [1]")
                .parameter(p.polarization_share)
                .min(0.0)
                .max(0.999)
                .rw(|m| m.params.polarization_share, |m, v| m.params.polarization_share = v),
            d.real("polarization_capacitance", "F", "Polarization capacitance Cp per module [F]")
                .parameter(p.polarization_capacitance)
                .min(1e-6)
                .rw(|m| m.params.polarization_capacitance, |m, v| m.params.polarization_capacitance = v),
            d.real("incipient_capacitance", "F", "Incipient capacitance Ci per module [F]")
                .parameter(p.incipient_capacitance)
                .min(1e-6)
                .rw(|m| m.params.incipient_capacitance, |m, v| m.params.incipient_capacitance = v),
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
            d.real("mass", "kg", "Pack mass: modules x module mass [kg]")
                .output()
                .ro(|m| m.out.mass),
            d.real("module_mass", "kg", "Mass of one module [kg]")
                .parameter(p.module_mass)
                .min(1e-6)
                .rw(|m| m.params.module_mass, |m, v| m.params.module_mass = v),
            d.string("module_table", "Module map CSV (columns soc, open_circuit_voltage_V, discharge_resistance_ohm, charge_resistance_ohm): a file in resources/ or a path")
                .parameter(DEFAULT_TABLE)
                .rw(|m| &m.module_table, |m, v| m.module_table = v.to_owned()),
            d.integer("soc_held_steps", "Steps since the start in which the current drove the pack past empty or full and its SOC was held at 0 or 1: 0 in a sound run, and a run with any is not to be trusted [1]")
                .output()
                .ro(|m| m.soc_held_steps),
        ]
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        let mut maps = fmi_export::Kept::default();
        maps.get(DEFAULT_TABLE, || Self::read_maps(resources, DEFAULT_TABLE))?;
        Ok(BatteryFmu {
            resources: resources.to_owned(),
            maps,
            params: BatteryParams::default(),
            module_count: 0,
            soc_initial: 0.0,
            module_table: String::new(),
            current: 0.0,
            pack: None,
            soc_held_steps: 0,
            out: Outputs::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.pack.as_ref().map_or(Ok(()), Battery::check_state)
    }

    fn initialize(&mut self, _start_time: f64, log: &LogSink) -> Result<(), String> {
        let (maps, loaded) = self.maps.get(&self.module_table, || {
            Self::read_maps(&self.resources, &self.module_table)
        })?;
        if loaded {
            log.event(|| format!("module map loaded from {}", self.module_table));
        }
        self.params.modules = self.module_count as u32;
        self.soc_held_steps = 0;
        self.pack = Some(Battery::new(self.params.clone(), maps, self.soc_initial)?);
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

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::InProcess;

    /// A table set back to its default name during initialization is the default table again
    /// at the next initialization, never the user's kept one (issue 41, item 16).
    #[test]
    fn a_table_set_back_to_its_default_is_the_default_again() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let mut m = InProcess::<BatteryFmu>::new(&data, "battery").unwrap();
        let vr = |name: &str| m.description().variable(name).unwrap().value_reference;
        let (table, voc) = (vr("module_table"), vr("open_circuit_voltage"));
        m.enter_initialization(0.0);
        m.refresh().unwrap();
        let default = m.get_real(voc).unwrap();
        m.set_string(table, "battery_module_pb16.csv").unwrap();
        m.refresh().unwrap();
        let other = m.get_real(voc).unwrap();
        assert!((other - default).abs() > 1e-3, "{other} vs {default} V");
        m.set_string(table, DEFAULT_TABLE).unwrap();
        m.exit_initialization().unwrap();
        assert_eq!(m.get_real(voc).unwrap(), default);
    }

    /// A current that drives the pack past empty holds the SOC at 0 and is counted, whether or
    /// not logging is on, so that a run can fail on it (issue 41, item 15).
    #[test]
    fn a_pack_driven_past_empty_is_counted() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let mut m = InProcess::<BatteryFmu>::new(&data, "battery").unwrap();
        let vr = |name: &str| m.description().variable(name).unwrap().value_reference;
        let (soc0, current, held) = (vr("soc_initial"), vr("current"), vr("soc_held_steps"));
        m.set_real(soc0, 0.001).unwrap();
        m.enter_initialization(0.0);
        m.exit_initialization().unwrap();
        m.set_real(current, 0.0).unwrap();
        m.do_step(0.0, 1.0).unwrap();
        assert_eq!(m.get_integer(held), Some(0));
        m.set_real(current, 500.0).unwrap();
        for k in 1..4 {
            m.do_step(k as f64, 1.0).unwrap();
        }
        assert!(
            m.get_integer(held).unwrap() >= 2,
            "{:?}",
            m.get_integer(held)
        );
    }
}
