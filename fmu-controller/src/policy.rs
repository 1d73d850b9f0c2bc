//! A dynamic-programming policy as the controller replays it: for every stage, DP mode (the
//! engine off, or on in a gear for so many stages since its start) and SOC grid point, the mode
//! to go to and the engine torque; and the SOC the DP planned, which the replay may track.

use crate::decisions::{Decisions, NO_DECISION};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a policy was solved for: a replay on anything else is refused, naming what differs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// The cycle's name and fingerprint ([`crate::DriveCycle::fingerprint`]): the controller
    /// refuses the policy over another cycle.
    pub cycle_name: String,
    pub cycle: String,
    /// The truck the DP planned: each unit's GUID and every parameter set on it
    /// (`component.name=value`, sorted), which a run of hevesim compares with its own.
    pub truck: Vec<String>,
    /// The SOC the plan starts from [1] (a replay from another parts from the plan at once,
    /// and says so).
    pub soc_start: f64,
}

/// u*(stage, mode, SOC) on a uniform SOC grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DpPolicy {
    /// What it was solved for; first in the file, so it reads without the tables
    /// ([`DpPolicy::read_provenance`]).
    pub provenance: Provenance,
    /// Stage length [s].
    pub dt: f64,
    pub soc_min: f64,
    pub soc_max: f64,
    pub soc_points: usize,
    pub stages: usize,
    /// Engine brake torque of each control level [N·m]; level 0 is the engine off, or with
    /// the engine on its closed throttle.
    pub torque_levels: Vec<f32>,
    /// The gear of each DP mode: 0 with the engine off, 1–4 with it on in that gear. The modes
    /// are the DP's own (a started engine counts its stages, so the plan keeps its minimum on
    /// time); the replay only follows them.
    pub mode_gears: Vec<u8>,
    /// The decision at `[(stage * modes + mode) * soc_points + j]`, from the mode of the
    /// stage before: `next mode · torque_levels.len() + level`, run-length encoded;
    /// [`NO_DECISION`] where the DP found no feasible control.
    pub decision: Decisions,
    /// SOC of the plan at every stage's decision (`stages + 1` values, the last its end) [1]:
    /// full precision, so that a replay on the plan finds itself exactly on it.
    pub planned_soc: Vec<f64>,
    /// The decision the plan takes at every stage (`stages` values, coded as
    /// [`Self::decision`]): what a replay on the plan follows, and an open-loop one whatever
    /// the SOC.
    pub planned: Vec<u16>,
}

/// What the policy says at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PolicyCommand {
    /// The DP mode of this stage (what the next stage's decision starts from).
    pub mode: usize,
    pub engine_on: bool,
    /// Engine brake torque [N·m]; `None` with the engine on at closed throttle.
    pub engine_torque: Option<f64>,
    /// Gear 1–4 with the engine on, 0 (neutral) with it off.
    pub gear: u8,
    /// The cell of this SOC had no decision: this one is the nearest SOC's that has one, or
    /// (none in the whole row) the engine off.
    pub off_plan: bool,
}

impl PolicyCommand {
    /// The engine off, decided off the plan: where the policy has no decision at all.
    pub const OFF_PLAN: PolicyCommand = PolicyCommand {
        mode: 0,
        engine_on: false,
        engine_torque: None,
        gear: 0,
        off_plan: true,
    };
}

/// Tag and version at the start of a policy file; the rest is the policy in postcard, deflated.
const TAG: &[u8] = b"hevesim-dp-policy-10\0";

impl DpPolicy {
    /// The policy file's bytes (the tag, then the postcard deflated), for the writer to store
    /// atomically. Deflate takes the long haul's decision runs from 16.9 MB to 2.7 MB.
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        use std::io::Write;
        let plain =
            postcard::to_stdvec(self).map_err(|e| format!("cannot encode the policy: {e}"))?;
        let mut deflated =
            flate2::write::DeflateEncoder::new(TAG.to_vec(), flate2::Compression::default());
        deflated
            .write_all(&plain)
            .and_then(|()| deflated.finish())
            .map_err(|e| format!("cannot deflate the policy: {e}"))
    }

    /// The provenance of the policy file at `path`, read without its tables.
    pub fn read_provenance(path: &Path) -> Result<Provenance, String> {
        use std::io::Read;
        let mut tag = vec![0; TAG.len()];
        let mut file = std::fs::File::open(path)
            .map_err(|e| format!("dp_policy_file {}: {e}", path.display()))?;
        if file.read_exact(&mut tag).is_err() || tag != TAG {
            return Err(Self::not_ours(path));
        }
        let mut head = Vec::new();
        flate2::read::DeflateDecoder::new(file)
            .take(1 << 20)
            .read_to_end(&mut head)
            .map_err(|e| format!("dp_policy_file {}: corrupt: {e}", path.display()))?;
        postcard::take_from_bytes::<Provenance>(&head)
            .map(|(p, _)| p)
            .map_err(|e| format!("dp_policy_file {}: corrupt: {e}", path.display()))
    }

    fn not_ours(path: &Path) -> String {
        format!(
            "dp_policy_file {}: not a hevesim DP policy of this version (solve it again with `hevesim dp --cycle CYCLE --policy {}`)",
            path.display(),
            path.display()
        )
    }

    /// Reads and checks a policy file.
    pub fn read(path: &Path) -> Result<DpPolicy, String> {
        use std::io::Read;
        let bytes =
            std::fs::read(path).map_err(|e| format!("dp_policy_file {}: {e}", path.display()))?;
        let body = bytes
            .strip_prefix(TAG)
            .ok_or_else(|| Self::not_ours(path))?;
        let mut plain = Vec::new();
        flate2::read::DeflateDecoder::new(body)
            .read_to_end(&mut plain)
            .map_err(|e| format!("dp_policy_file {}: corrupt: {e}", path.display()))?;
        let p: DpPolicy = postcard::from_bytes(&plain)
            .map_err(|e| format!("dp_policy_file {}: corrupt: {e}", path.display()))?;
        p.check()
            .map_err(|why| format!("dp_policy_file {}: {why}", path.display()))?;
        Ok(p)
    }

    pub fn modes(&self) -> usize {
        self.mode_gears.len()
    }

    /// Everything the replay relies on: sizes that match the grid, finite numbers, real gears
    /// and modes.
    fn check(&self) -> Result<(), String> {
        let modes = self.modes();
        if modes == 0 || self.mode_gears[0] != 0 || self.mode_gears.iter().any(|&g| g > 4) {
            return Err(format!(
                "mode gears {:?}: mode 0 must be the engine off (0), the others gears 0-4",
                self.mode_gears
            ));
        }
        let n = self
            .stages
            .checked_mul(modes)
            .and_then(|m| m.checked_mul(self.soc_points))
            .ok_or("the grid size overflows")?;
        if self.stages == 0 || self.soc_points < 2 {
            return Err(format!(
                "{} stages and {} SOC points: need at least 1 and 2",
                self.stages, self.soc_points
            ));
        }
        if self.decision.len() != n
            || self.planned_soc.len() != self.stages + 1
            || self.planned.len() != self.stages
        {
            return Err("inconsistent sizes".into());
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(format!("stage length {} s must be positive", self.dt));
        }
        if !(self.soc_min.is_finite() && self.soc_max.is_finite() && self.soc_min < self.soc_max) {
            return Err(format!(
                "SOC grid [{}, {}] is not an interval",
                self.soc_min, self.soc_max
            ));
        }
        let levels = self.torque_levels.len();
        if levels == 0 || modes * levels > u16::MAX as usize + 1 {
            return Err(format!(
                "{levels} torque levels in {modes} modes: more decisions than two bytes hold"
            ));
        }
        if !self.torque_levels.iter().all(|v| v.is_finite())
            || !self.planned_soc.iter().all(|v| v.is_finite())
            || self.torque_levels[0] != 0.0
        {
            return Err("non-finite torque or SOC, or a level 0 that is not 0 N·m".into());
        }
        if let Some(d) = self
            .decision
            .run_values()
            .iter()
            .chain(&self.planned)
            .find(|&&d| d != NO_DECISION && d as usize >= modes * levels)
        {
            return Err(format!(
                "decision {d} names mode {} of {modes}",
                *d as usize / levels
            ));
        }
        Ok(())
    }

    /// Next mode and torque level of the decision in `cell`.
    fn decided(&self, cell: usize) -> (usize, usize) {
        let levels = self.torque_levels.len();
        let d = self.decision.get(cell) as usize;
        (d / levels, d % levels)
    }

    /// The stage holding time `t` (a time a rounding error short of a stage's start is in it),
    /// counted on past the policy's last stage; the instant the last stage ends (the cycle's
    /// end) is still in it.
    pub fn stage_of(&self, t: f64) -> usize {
        let k = (t / self.dt + 1e-9).max(0.0) as usize;
        let end = self.stages as f64 * self.dt;
        if t <= end + 1e-9 * end.max(1.0) {
            k.min(self.stages - 1)
        } else {
            k
        }
    }

    /// [`Self::stage_of`] within the policy: its last stage past its end.
    pub fn stage(&self, t: f64) -> usize {
        self.stage_of(t).min(self.stages - 1)
    }

    /// The plan's SOC at stage `k`'s decision [1].
    pub fn planned_soc(&self, k: usize) -> f64 {
        self.planned_soc[k.min(self.stages)]
    }

    /// The mode the plan is in during stage `k`.
    pub fn planned_mode(&self, k: usize) -> usize {
        self.decode(self.planned[k.min(self.stages - 1)]).mode
    }

    /// The decision the plan takes at stage `k`, whatever the SOC: its mode, gear and torque
    /// level; the engine off where the plan has none.
    pub fn planned_command(&self, k: usize) -> PolicyCommand {
        self.decode(self.planned[k.min(self.stages - 1)])
    }

    /// A decision as the policy codes it (`next mode · torque_levels.len() + level`), made a
    /// command; [`NO_DECISION`], or a code naming no mode, is the engine off, off the plan.
    pub fn decode(&self, d: u16) -> PolicyCommand {
        let levels = self.torque_levels.len();
        let (next, level) = (d as usize / levels, d as usize % levels);
        let Some(&gear) = self.mode_gears.get(next).filter(|_| d != NO_DECISION) else {
            return PolicyCommand::OFF_PLAN;
        };
        PolicyCommand {
            mode: next,
            engine_on: gear > 0,
            engine_torque: (gear > 0 && level > 0).then(|| f64::from(self.torque_levels[level])),
            gear,
            off_plan: false,
        }
    }

    /// The decision for stage `k` from `mode` (the mode of the stage before) at `soc`: the
    /// mode and torque level of the nearest SOC grid point, the torque interpolated linearly
    /// in SOC with the neighbour only where that neighbour goes to the same mode. A cell with
    /// no decision takes the nearest SOC's that has one, and says so; so does a SOC outside
    /// the grid (the edge's decision is taken) and a stage past the last (the last's).
    pub fn command(&self, k: usize, mode: usize, soc: f64) -> PolicyCommand {
        let outside = k >= self.stages || !(self.soc_min..=self.soc_max).contains(&soc);
        let k = k.min(self.stages - 1);
        let m = mode.min(self.modes() - 1);
        let last = self.soc_points - 1;
        let s = ((soc - self.soc_min) / (self.soc_max - self.soc_min) * last as f64)
            .clamp(0.0, last as f64);
        // A SOC that is not a number reads as the grid's bottom, never as a torque.
        let s = if s.is_nan() { 0.0 } else { s };
        let j = (s as usize).min(last - 1);
        let f = s - j as f64;
        let base = (k * self.modes() + m) * self.soc_points;
        let nearest = j + usize::from(f >= 0.5);
        let decided = |jj: usize| self.decision.get(base + jj) != NO_DECISION;
        let found = self
            .decision
            .nearest_decided(base, self.soc_points, nearest);
        let Some(cell) = found else {
            return PolicyCommand::OFF_PLAN;
        };
        let (next, level) = self.decided(base + cell);
        let gear = self.mode_gears[next];
        let on = gear > 0;
        let torque_at = |jj: usize| {
            decided(jj)
                .then(|| self.decided(base + jj))
                .filter(|&(n, l)| n == next && l > 0)
                .map(|(_, l)| f64::from(self.torque_levels[l]))
        };
        let engine_torque = if !on || level == 0 {
            None
        } else if cell == nearest {
            match (torque_at(j), torque_at(j + 1)) {
                (Some(a), Some(b)) => Some(a + f * (b - a)),
                _ => Some(f64::from(self.torque_levels[level])),
            }
        } else {
            Some(f64::from(self.torque_levels[level]))
        };
        PolicyCommand {
            mode: next,
            engine_on: on,
            engine_torque,
            gear,
            off_plan: cell != nearest || outside,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> DpPolicy {
        let (stages, soc_points) = (2, 3);
        let n = stages * 3 * soc_points;
        DpPolicy {
            provenance: Default::default(),
            dt: 1.0,
            soc_min: 0.4,
            soc_max: 0.8,
            soc_points,
            stages,
            torque_levels: vec![0.0, 50.0],
            mode_gears: vec![0, 1, 2],
            decision: vec![3; n].into_iter().collect(),
            planned_soc: vec![0.6; stages + 1],
            planned: vec![3; stages],
        }
    }

    fn read_back(p: &DpPolicy) -> Result<DpPolicy, String> {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.bin");
        std::fs::write(&file, p.to_bytes().unwrap()).unwrap();
        DpPolicy::read(&file)
    }

    #[test]
    fn a_policy_reads_back_and_bad_ones_are_refused() {
        assert_eq!(read_back(&small()).unwrap(), small());
        type Spoil = fn(&mut DpPolicy);
        let bad: [(&str, Spoil); 11] = [
            ("at least 1", |p| {
                p.stages = 0;
                p.decision = Decisions::default();
                p.planned_soc.truncate(1);
            }),
            ("overflows", |p| p.stages = usize::MAX / 4),
            ("inconsistent sizes", |p| p.soc_points = 4),
            ("must be positive", |p| p.dt = f64::INFINITY),
            ("not an interval", |p| p.soc_max = f64::NAN),
            ("non-finite", |p| p.torque_levels[1] = f32::NAN),
            ("non-finite", |p| p.planned_soc[1] = f64::INFINITY),
            ("names mode 3 of 3", |p| {
                p.decision = (0..18).map(|i| if i == 5 { 6 } else { 3 }).collect()
            }),
            ("names mode 3 of 3", |p| p.planned[1] = 6),
            ("inconsistent sizes", |p| p.planned.truncate(1)),
            ("mode 0 must be the engine off", |p| p.mode_gears[0] = 1),
        ];
        for (why, spoil) in bad {
            let mut p = small();
            spoil(&mut p);
            let e = read_back(&p).unwrap_err();
            assert!(e.contains(why), "{why}: {e}");
        }
    }

    #[test]
    fn a_policy_file_is_deflated_and_a_cut_one_is_refused_as_corrupt() {
        let mut p = small();
        p.provenance.truck = vec!["engine.fuel_map_scale=1.02".into()];
        p.planned_soc = vec![0.6; p.stages + 1];
        let bytes = p.to_bytes().unwrap();
        let plain = postcard::to_stdvec(&p).unwrap();
        assert!(bytes.starts_with(TAG) && bytes[TAG.len()..] != plain[..]);
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.bin");
        std::fs::write(&file, &bytes).unwrap();
        assert_eq!(DpPolicy::read_provenance(&file).unwrap(), p.provenance);
        std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
        let e = DpPolicy::read(&file).unwrap_err();
        assert!(e.contains("corrupt"), "{e}");
        std::fs::write(&file, [TAG, b"not deflate at all".as_slice()].concat()).unwrap();
        let e = DpPolicy::read_provenance(&file).unwrap_err();
        assert!(e.contains("corrupt"), "{e}");
    }

    #[test]
    fn a_policy_of_the_two_bytes_a_cell_format_is_refused_with_how_to_solve_it_again() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("old.bin");
        let body = postcard::to_stdvec(&small()).unwrap();
        std::fs::write(&file, [b"hevesim-dp-policy-9\0".as_slice(), &body].concat()).unwrap();
        let e = DpPolicy::read(&file).unwrap_err();
        assert!(
            e.contains("not a hevesim DP policy of this version")
                && e.contains("hevesim dp --cycle"),
            "{e}"
        );
    }

    #[test]
    fn a_cell_without_a_decision_takes_its_nearest_neighbours_and_says_so() {
        // Stage 0 from mode 0 over SOC 0.4 / 0.6 / 0.8: no decision at 0.4, at 0.6 gear 1 at
        // level 1, at 0.8 gear 2 at level 1.
        let mut p = small();
        let (levels, n) = (2, 3);
        let row = [NO_DECISION, (levels + 1) as u16, (2 * levels + 1) as u16];
        let cells = p.decision.len();
        let rest = || std::iter::repeat_n(3, cells - n);
        p.decision = row.into_iter().chain(rest()).collect();
        let low = p.command(0, 0, 0.41);
        assert!(
            low.off_plan && low.gear == 1 && low.engine_torque == Some(50.0),
            "{low:?}"
        );
        let on_plan = p.command(0, 0, 0.6);
        assert!(!on_plan.off_plan && on_plan.gear == 1);
        // Between 0.6 (gear 1) and 0.8 (gear 2) the torque is the nearest's, never a mix of
        // two gears' torques.
        let between = p.command(0, 0, 0.68);
        assert_eq!((between.gear, between.engine_torque), (1, Some(50.0)));
        // A whole row without decisions: the engine off, off the plan.
        p.decision = std::iter::repeat_n(NO_DECISION, n).chain(rest()).collect();
        let none = p.command(0, 0, 0.6);
        assert!(
            none.off_plan && !none.engine_on && none.gear == 0,
            "{none:?}"
        );
        assert_eq!(read_back(&p).unwrap(), p, "the mark is stored");
    }

    #[test]
    fn a_soc_outside_the_grid_or_a_stage_past_the_last_is_off_the_plan() {
        let p = small();
        assert!(!p.command(1, 0, 0.6).off_plan);
        for (k, soc) in [(0, 0.39), (0, 0.81), (0, f64::NAN), (2, 0.6), (7, 0.6)] {
            let c = p.command(k, 0, soc);
            assert!(c.off_plan, "stage {k}, SOC {soc}: {c:?}");
        }
        // The stage counts on past the end, the end's instant still the last stage's; the
        // table's stage is the last.
        assert_eq!((p.stage_of(5.0), p.stage(5.0)), (5, 1));
        assert_eq!((p.stage_of(2.0), p.stage_of(2.01)), (1, 2));
    }
}
