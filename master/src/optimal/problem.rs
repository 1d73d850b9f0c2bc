//! The DP problem: per stage, mode (the engine off, or its phase in a gear) and control, what the
//! simplified model does, independent of SOC; the SOC step solves the battery's quadratic for
//! the current.

use super::columns::{self, Action, Columns, StageBattery};
use super::stage::{EngineStage, Place, StageLoad, StartTables};
use super::start::StartTable;
use super::HybridModel;
use dp::{Grid, Problem};
use fmu_controller::DriveCycle;
use fmu_engine::Engine;

/// Battery quantities at one SOC.
type Pack = super::PackAt;

/// The DP problem: stages of `dt` along a cycle; modes = the engine off, or on in gear 1–4 for
/// so many stages since its start (the start stage, then the stages the controller's minimum
/// on time holds it on, then free to stop); controls = the engine off (or, running, its closed
/// throttle) or one of `levels − 1` engine torques.
pub struct HybridDp {
    pub dt: f64,
    levels: usize,
    /// The engine's peak torque, the top torque level [N·m].
    peak_torque: f64,
    /// The actions, table by table ([`OFF`], [`STARTING`], [`RUNNING`], then from [`YOUNG`]
    /// each stage after the start that the minimum on time still holds): the engine off per
    /// stage; then per stage, gear and control the stage of a start, a running engine (control
    /// 0 its closed throttle), and the start's transient in its later stages (the engine still
    /// spinning up, its turbocharger still building boost) at this stage's turbine speed and
    /// torque. `None` where they would not fit in [`KEPT_ACTIONS`] (a long route): an action
    /// is then recomputed from the same functions when asked ([`Self::recompute`]).
    tables: Option<Vec<Vec<Option<Action>>>>,
    /// The same tables as columns, for the SOC loop: always kept, at a quarter of the size.
    columns: Vec<Columns>,
    /// What a stage is recomputed from: the model, the cycle, and where each stage begins
    /// along its road [m].
    model: HybridModel,
    cycle: DriveCycle,
    starts: Vec<f64>,
    /// The start's and the spin-up's transients and the torque levels, which the ledger
    /// books a trajectory's stages from.
    pub(super) start_tables: StartTables,
    /// Stages a started engine runs at least (its start included), and the on phases the
    /// modes count (the last holds every stage after the others).
    min_on: usize,
    phases: usize,
    successors: Vec<Vec<(usize, f64)>>,
    pub grid: Grid,
    pack: Vec<Pack>,
    /// The pack at every grid point as the backward pass steps it ([`Self::stage_battery`] at
    /// [`Grid::value`]: the same at every stage), field by field.
    grid_packs: columns::Packs,
    /// SOC a coulomb moves over one stage: dt / capacity [1/C·s].
    soc_per_coulomb: f64,
    coulombic_efficiency: f64,
    /// Distance of the cycle [m].
    pub distance: f64,
    /// What the cycle asks of the powertrain in each stage.
    pub demand: Vec<Demand>,
    penalties: Penalties,
    /// The cycle and the truck the problem is of, which its policies carry (the start SOC
    /// is the plan's).
    pub provenance: fmu_controller::Provenance,
}

/// The engine's side of a DP mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Off,
    /// On in gear index `gear` (0–3), in its `stage`-th stage since the start (1: the start).
    On {
        gear: usize,
        stage: usize,
    },
}

/// Fuel-equivalent costs of drivability events [kg].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Penalties {
    pub shift: f64,
    pub start: f64,
}

impl Default for Penalties {
    fn default() -> Self {
        Penalties {
            shift: SHIFT_PENALTY,
            start: START_PENALTY,
        }
    }
}

/// The cycle's demand in one stage, as the powertrain sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demand {
    /// Mean vehicle speed [m/s].
    pub speed: f64,
    /// Transmission output (pinion) speed [rad/s].
    pub output_speed: f64,
    /// Motor speed [rad/s].
    pub motor_speed: f64,
    /// Power the pinion must deliver, negative when braking [W].
    pub pinion_power: f64,
    /// Power at the wheels, negative when braking [W]: a braking stage's power request, as the
    /// controller's (the brake's wheel torque times the wheel speed).
    pub wheel_power: f64,
}

/// Fuel-equivalent cost of one gear shift [kg]: keeps the DP from shifting for grams.
pub const SHIFT_PENALTY: f64 = 0.5e-3;

/// Fuel-equivalent cost of one engine start beyond what the start's own stage burns and draws
/// [kg]: a drivability penalty, as the shift's; the start itself (the starter, the fuel to idle,
/// the motor carrying the truck until the engine is ready and spun up) is in the start stage.
pub const START_PENALTY: f64 = 0.5e-3;

/// Fuel-equivalent of the starter's work [kg/J]: the 12 V starter battery is recharged by the
/// alternator off the engine, 1 J of starter work costing ≈ 6.5 J of fuel (engine 0.35 ×
/// alternator 0.55 × battery 0.8) at 43 MJ/kg.
pub const STARTER_FUEL_EQUIVALENT: f64 = 6.5 / 43.0e6;

pub use super::columns::SHORTFALL_PENALTY;

use super::tables::{StageTables, OFF, RUNNING, STARTING, YOUNG};

/// Engine brake torque of control `u` of `levels` [N·m]: 0, then even steps up to `peak`.
fn level_torque(u: usize, levels: usize, peak: f64) -> f64 {
    u as f64 / (levels - 1) as f64 * peak
}

/// The SOC window the DP searches [1], within the pack's own limits ([`HybridDp::soc_window`]):
/// wide enough never to bind on FUDS.
pub const SOC_WINDOW: (f64, f64) = (0.4, 0.8);

/// Stage length of the DP [s]: the cycle's own sampling.
pub const STAGE: f64 = 1.0;

/// The action tables are kept whole while they fit in this [bytes]: FUDS's take 0.05 GB, the
/// long haul's would take 2.9 GB, where a stage's action is recomputed when asked instead
/// (about 80 ns a stage load and 0.4 µs an action; the SOC loop reads only the columns).
pub const KEPT_ACTIONS: usize = 1 << 28;

impl HybridDp {
    /// The SOC window the DP of `model` searches: [`SOC_WINDOW`] within the pack's own
    /// `soc_min` and `soc_max` (a pack set to a narrower range is planned in that range).
    pub fn soc_window(model: &HybridModel) -> (f64, f64) {
        let (lo, hi) = model.battery.soc_limits();
        (SOC_WINDOW.0.max(lo), SOC_WINDOW.1.min(hi))
    }

    /// The problem of `cycle` at 1 s stages on `soc_points` points over
    /// [`Self::soc_window`].
    pub fn for_cycle(
        model: &HybridModel,
        cycle: &DriveCycle,
        soc_points: usize,
        levels: usize,
    ) -> HybridDp {
        let (min, max) = Self::soc_window(model);
        let grid = Grid {
            min,
            max,
            points: soc_points,
        };
        HybridDp::new(model, cycle, STAGE, levels, grid)
    }

    /// Precomputes every stage, gear and control of `cycle` at steps of `dt`, with the
    /// controller's minimum on time of `model`, keeping the action tables while they fit in
    /// [`KEPT_ACTIONS`].
    pub fn new(
        model: &HybridModel,
        cycle: &DriveCycle,
        dt: f64,
        levels: usize,
        grid: Grid,
    ) -> HybridDp {
        HybridDp::new_within(model, cycle, dt, levels, grid, KEPT_ACTIONS)
    }

    /// [`Self::new`], keeping the action tables only if they fit in `bytes`: the same problem
    /// either way, to the bit.
    pub fn new_within(
        model: &HybridModel,
        cycle: &DriveCycle,
        dt: f64,
        levels: usize,
        grid: Grid,
        bytes: usize,
    ) -> HybridDp {
        let d = &model.driveline;
        let peak = (1..=60)
            .map(|k| model.engine.max_torque(k as f64 * 5.0))
            .fold(0.0, f64::max);
        let governed = model.engine.params().governor.governed_speed;
        let torques: Vec<f64> = (0..levels).map(|u| level_torque(u, levels, peak)).collect();
        let min_on = ((model.controller.engine_min_on_time / dt).ceil() as usize).max(1);
        let phases = min_on.max(2);
        // A start from rest, and the stages the minimum on time holds the engine on after it,
        // from idle (where the start leaves it: it barely gets beyond before its stage ends).
        let idle = model.engine.params().governor.idle_speed;
        let table = |engine: Engine, engagement: f64, stages: usize| {
            StartTable::new(
                &engine,
                &model.converter,
                d.charging_pump_torque,
                engagement,
                &torques,
                governed,
                dt,
                stages,
            )
        };
        let tables = StartTables {
            start: table(model.engine.unloaded_at(0.0), d.gearbox.inertia_phase, 1),
            spin_up: table(model.engine.unloaded_at(idle), 0.0, phases - 2),
            torques,
        };
        let built = StageTables::of(model, cycle, dt, &tables, phases, bytes);
        let penalties = Penalties::default();
        let pack = (0..grid.points)
            .map(|j| model.battery.at(grid.value(j)))
            .collect();
        let mut problem = HybridDp {
            dt,
            levels,
            peak_torque: peak,
            columns: built.columns,
            tables: built.kept,
            model: model.clone(),
            cycle: cycle.clone(),
            starts: built.starts,
            start_tables: tables,
            min_on,
            phases,
            successors: Vec::new(),
            grid,
            pack,
            grid_packs: columns::Packs::default(),
            soc_per_coulomb: dt / (3600.0 * model.battery.capacity_ah()),
            coulombic_efficiency: model.battery.coulombic_efficiency(),
            distance: built.distance,
            demand: built.demand,
            penalties,
            provenance: fmu_controller::Provenance {
                cycle_name: cycle.name.clone(),
                cycle: cycle.fingerprint(),
                truck: model.truck.clone(),
                soc_start: f64::NAN,
            },
        };
        problem.grid_packs =
            columns::Packs::of((0..grid.points).map(|j| problem.stage_battery(grid.value(j))));
        problem.set_penalties(penalties);
        problem
    }

    /// Changes the drivability penalties of the objective.
    pub fn set_penalties(&mut self, penalties: Penalties) {
        self.penalties = penalties;
        self.successors = (0..self.modes())
            .map(|m| self.successors_of(m, &penalties))
            .collect();
    }

    /// The modes `mode` may go to and what that costs: a start from off (into any gear, the
    /// engagement from neutral being in the start's stage); one gear up or down while on; off
    /// once the minimum on time is done.
    fn successors_of(&self, mode: usize, p: &Penalties) -> Vec<(usize, f64)> {
        match self.phase(mode) {
            Phase::Off => std::iter::once((0, 0.0))
                .chain((0..4).map(|g| (self.mode_of(Phase::On { gear: g, stage: 1 }), p.start)))
                .collect(),
            Phase::On { gear, stage } => {
                let next = (stage + 1).min(self.phases);
                let mut to: Vec<(usize, f64)> = [gear.wrapping_sub(1), gear, gear + 1]
                    .into_iter()
                    .filter(|&g| g < 4)
                    .map(|g| {
                        let cost = if g == gear { 0.0 } else { p.shift };
                        (
                            self.mode_of(Phase::On {
                                gear: g,
                                stage: next,
                            }),
                            cost,
                        )
                    })
                    .collect();
                if stage >= self.min_on {
                    to.push((0, 0.0));
                }
                to
            }
        }
    }

    /// The controller's power request at stage `k`, as its closed loop makes it: while the
    /// truck drives, the shafts' power of the way it runs when the stage begins — the engine
    /// off (`running` None: the motor alone meets the demand), or running in gear index `g` at
    /// torque level `u` (`Some((g, u))`: the level held, the motor making up the rest);
    /// braking, the wheels' power. A strategy decides on this, as the controller FMU does on
    /// its request, which lags its own decision by the driver's PI.
    pub fn request(&self, k: usize, running: Option<(usize, usize)>) -> f64 {
        let d = &self.demand[k];
        if d.pinion_power <= 0.0 {
            return d.wheel_power;
        }
        let mode = running.map(|(g, u)| {
            let m = self.mode_of(Phase::On {
                gear: g,
                stage: usize::MAX,
            });
            (m, u)
        });
        mode.and_then(|(m, u)| self.action(k, m, u))
            .or_else(|| self.action(k, 0, 0))
            .map_or(d.pinion_power, |a| a.shaft_power())
    }

    /// The drivability penalties in the objective.
    pub fn penalties(&self) -> Penalties {
        self.penalties
    }

    /// Engine brake torque of control `u` [N·m]: 0 (engine off), then even steps to the peak.
    pub fn level_torque(&self, u: usize) -> f64 {
        level_torque(u, self.levels, self.peak_torque)
    }

    /// Number of controls: engine off (or closed throttle), then the engine torque levels.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Stages a started engine runs at least, its start included.
    pub fn min_on_stages(&self) -> usize {
        self.min_on
    }

    /// The mode of `phase`: 0 is the engine off, then the on phases gear by gear.
    pub fn mode_of(&self, phase: Phase) -> usize {
        match phase {
            Phase::Off => 0,
            Phase::On { gear, stage } => 1 + gear * self.phases + stage.clamp(1, self.phases) - 1,
        }
    }

    /// The phase of `mode`.
    pub fn phase(&self, mode: usize) -> Phase {
        match mode {
            0 => Phase::Off,
            m => Phase::On {
                gear: (m - 1) / self.phases,
                stage: (m - 1) % self.phases + 1,
            },
        }
    }

    /// The gear of `mode`: 1–4 with the engine on, 0 (neutral) with it off.
    pub fn gear(&self, mode: usize) -> u8 {
        match self.phase(mode) {
            Phase::Off => 0,
            Phase::On { gear, .. } => gear as u8 + 1,
        }
    }

    /// The action of control `u` in `mode` at stage `k`: the engine off has only "off", a
    /// start every torque, a running engine those and its closed throttle.
    pub fn action(&self, k: usize, mode: usize, u: usize) -> Option<Action> {
        let (table, row, controls) = self.row(k, mode);
        if !controls.contains(&u) || k >= self.stages() {
            return None;
        }
        match &self.tables {
            Some(tables) => tables[table][row + if table == OFF { 0 } else { u }],
            None => self.recompute(k, mode, u),
        }
    }

    /// The action of control `u` in `mode` at stage `k`, from the functions the tables are
    /// built with ([`Self::new_within`]), to the same bits.
    fn recompute(&self, k: usize, mode: usize, u: usize) -> Option<Action> {
        let (_, load) = StageLoad::of(&self.model, &self.cycle, k, self.dt, self.starts[k]);
        self.engine_stage(&load, mode, u)
            .and_then(|e| load.drive(e))
    }

    /// The engine's side of control `u` in `mode` at a stage of load `load`, as the tables
    /// have it.
    pub(super) fn engine_stage(
        &self,
        load: &StageLoad,
        mode: usize,
        u: usize,
    ) -> Option<EngineStage> {
        let Some(place) = Place::of(self.phase(mode), self.phases) else {
            return (u == 0).then(EngineStage::default);
        };
        let g = self.gear(mode);
        let tables = &self.start_tables;
        let closed = load.closed_throttle(g);
        let steady = (u > 0)
            .then(|| load.steady(g, *tables.torques.get(u)?))
            .flatten();
        load.engine_at(tables, place, g, u, closed, steady)
    }

    /// Whether the action tables are kept whole ([`KEPT_ACTIONS`]).
    pub fn keeps_actions(&self) -> bool {
        self.tables.is_some()
    }

    /// Where `mode`'s actions at stage `k` are: its table (in [`Self::tables`] and
    /// [`Self::columns`]), the row's first index, and its controls.
    #[inline]
    fn row(&self, k: usize, mode: usize) -> (usize, usize, std::ops::Range<usize>) {
        let levels = self.levels;
        let at = |gear: usize| (k * 4 + gear) * levels;
        match self.phase(mode) {
            Phase::Off => (OFF, k, 0..1),
            Phase::On { gear, stage: 1 } => (STARTING, at(gear), 1..levels),
            Phase::On { gear, stage } if stage < self.phases => {
                (YOUNG + stage - 2, at(gear), 0..levels)
            }
            Phase::On { gear, .. } => (RUNNING, at(gear), 0..levels),
        }
    }

    /// The battery's side of a stage from `soc`.
    #[inline]
    pub(super) fn stage_battery(&self, soc: f64) -> StageBattery {
        StageBattery {
            pack: self.pack_at(soc),
            soc,
            soc_per_coulomb: self.soc_per_coulomb,
            coulombic_efficiency: self.coulombic_efficiency,
            dt: self.dt,
        }
    }

    /// Whether `soc` lies in the SOC grid, where the model has its pack: a causal strategy
    /// whose step would leave it is held to what the battery allows there, as the DP is.
    pub fn holds(&self, soc: f64) -> bool {
        (self.grid.min..=self.grid.max).contains(&soc)
    }

    fn pack_at(&self, soc: f64) -> Pack {
        // Through i64, as the grid's own look-up (one instruction each way on SSE2).
        let last = (self.grid.points - 1) as i64;
        let s = ((soc - self.grid.min) / self.grid.spacing()).clamp(0.0, last as f64);
        let j = (s as i64).min(last - 1) as usize;
        let f = s - j as i64 as f64;
        let (a, b) = (&self.pack[j], &self.pack[j + 1]);
        let mix = |x: f64, y: f64| x + f * (y - x);
        Pack {
            voc: mix(a.voc, b.voc),
            r_discharge: mix(a.r_discharge, b.r_discharge),
            r_charge: mix(a.r_charge, b.r_charge),
            max_discharge: mix(a.max_discharge, b.max_discharge),
            max_charge: mix(a.max_charge, b.max_charge),
        }
    }
}

impl Problem for HybridDp {
    fn stages(&self) -> usize {
        self.demand.len()
    }

    fn modes(&self) -> usize {
        1 + 4 * self.phases
    }

    fn controls(&self) -> usize {
        self.levels
    }

    fn successors(&self, mode: usize) -> &[(usize, f64)] {
        &self.successors[mode]
    }

    #[inline]
    fn step(&self, k: usize, mode: usize, u: usize, soc: f64) -> Option<(f64, f64)> {
        self.step_with(&self.action(k, mode, u)?, &self.stage_battery(soc))
    }

    /// The battery at `soc` is looked up once for all controls, which step it together
    /// ([`columns::for_each`]).
    #[inline]
    fn for_each_control<F: FnMut(usize, f64, f64)>(
        &self,
        k: usize,
        mode: usize,
        soc: f64,
        each: F,
    ) {
        let (table, row, controls) = self.row(k, mode);
        columns::for_each(
            &self.columns[table],
            row,
            controls,
            &self.stage_battery(soc),
            each,
        );
    }

    fn for_each_control_over<F: FnMut(usize, &[f64], &[f64], &[bool])>(
        &self,
        k: usize,
        mode: usize,
        grid: &Grid,
        points: std::ops::Range<usize>,
        each: F,
    ) {
        let (table, row, controls) = self.row(k, mode);
        let columns = &self.columns[table];
        if *grid == self.grid {
            columns::for_each_over(columns, row, controls, &self.grid_packs.slice(points), each);
        } else {
            let packs = columns::Packs::of(points.map(|j| self.stage_battery(grid.value(j))));
            columns::for_each_over(columns, row, controls, &packs.slice(0..packs.len()), each);
        }
    }
}

impl HybridDp {
    /// The energy the truck falls short of the stage's demand by from `soc` [J]: the motor's
    /// beyond its envelope and the power the pack cannot give beyond its discharge limit, the
    /// two the stage cost prices at [`SHORTFALL_PENALTY`].
    pub fn shortfall(&self, k: usize, mode: usize, u: usize, soc: f64) -> f64 {
        self.action(k, mode, u).map_or(0.0, |a| {
            let b = self.stage_battery(soc);
            let pack = columns::pack_step(a.electrical_power, a.braking, &b.pack);
            a.shortfall + pack.unmet * b.dt
        })
    }

    /// [`Problem::step`] with the battery at `soc` already looked up.
    #[inline]
    fn step_with(&self, a: &Action, b: &StageBattery) -> Option<(f64, f64)> {
        let (next, cost, possible) =
            columns::battery_step(a.electrical_power, a.braking, a.cost, b);
        possible.then_some((next, cost))
    }
}
