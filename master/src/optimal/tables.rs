//! The DP problem's stage tables: for every stage of a cycle, what each gear and control of the
//! engine does (the engine off, a start, the stages after it, running), built once from the
//! model, as columns for the SOC loop and, while they fit, as the actions themselves.

use super::columns::{Action, Columns};
use super::stage::{EngineStage, Place, StageLoad, StartTables};
use super::{Demand, HybridModel};
use fmu_controller::DriveCycle;

/// The action tables of [`super::HybridDp`], in order: the engine off, a start, a running engine, and
/// from `YOUNG` on the stages after a start that the minimum on time holds (the second first).
pub(super) const OFF: usize = 0;
pub(super) const STARTING: usize = 1;
pub(super) const RUNNING: usize = 2;
pub(super) const YOUNG: usize = 3;

/// The stage tables of a cycle as [`super::HybridDp::new_within`] builds them: the actions' columns,
/// the actions themselves if they fit in its `bytes`, where each stage begins along the road
/// [m], each stage's demand, and the cycle's distance [m].
pub(super) struct StageTables {
    pub(super) columns: Vec<Columns>,
    pub(super) kept: Option<Vec<Vec<Option<Action>>>>,
    pub(super) starts: Vec<f64>,
    pub(super) demand: Vec<Demand>,
    pub(super) distance: f64,
}

impl StageTables {
    /// Every stage of `cycle` at steps of `dt`, every gear and control of the start `tables`,
    /// for the engine's `phases`.
    pub(super) fn of(
        model: &HybridModel,
        cycle: &DriveCycle,
        dt: f64,
        tables: &StartTables,
        phases: usize,
        bytes: usize,
    ) -> StageTables {
        let stages = (cycle.duration / dt).round() as usize;
        let levels = tables.torques.len();
        let table_count = 3 + (phases - 2);
        let per_stage = 1 + (table_count - 1) * 4 * levels;
        let keep =
            stages.saturating_mul(per_stage * std::mem::size_of::<Option<Action>>()) <= bytes;
        // Each table's cells, reserved exactly: a long route's columns are most of its memory.
        let cells = |t: usize| stages * if t == OFF { 1 } else { 4 * levels };
        let mut columns: Vec<Columns> = (0..table_count)
            .map(|t| Columns::with_capacity(cells(t)))
            .collect();
        let mut kept: Vec<Vec<Option<Action>>> = (0..table_count)
            .map(|t| Vec::with_capacity(if keep { cells(t) } else { 0 }))
            .collect();
        let mut stage_tables: Vec<Vec<Option<Action>>> = vec![Vec::new(); table_count];
        let (mut distance, mut starts) = (0.0, Vec::with_capacity(stages));
        let mut demand = Vec::with_capacity(stages);
        for k in 0..stages {
            let (stage, load) = StageLoad::of(model, cycle, k, dt, distance);
            starts.push(distance);
            distance += stage.speed * dt;
            demand.push(stage);
            stage_tables.iter_mut().for_each(Vec::clear);
            stage_tables[OFF].push(load.drive(EngineStage::default()));
            for g in 1..=4u8 {
                let closed = load.closed_throttle(g);
                for u in 0..levels {
                    let steady = (u > 0).then(|| load.steady(g, tables.torques[u])).flatten();
                    let act = |place| {
                        load.engine_at(tables, place, g, u, closed, steady)
                            .and_then(|e| load.drive(e))
                    };
                    stage_tables[STARTING].push(act(Place::Start));
                    for i in 0..phases - 2 {
                        stage_tables[YOUNG + i].push(act(Place::Young(i)));
                    }
                    stage_tables[RUNNING].push(act(Place::Running));
                }
            }
            for (t, actions) in stage_tables.iter().enumerate() {
                columns[t].append(actions);
                if keep {
                    kept[t].extend_from_slice(actions);
                }
            }
        }
        StageTables {
            columns,
            kept: keep.then_some(kept),
            starts,
            demand,
            distance,
        }
    }
}
