//! A dynamic-programming policy as the controller replays it: for every stage, gear and SOC
//! grid point, the engine brake torque (0 = engine off) and the gear to be in; and the SOC the
//! DP planned, which the replay may track.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// u*(stage, gear, engine state, SOC) on a uniform SOC grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DpPolicy {
    /// Stage length [s].
    pub dt: f64,
    pub soc_min: f64,
    pub soc_max: f64,
    pub soc_points: usize,
    pub stages: usize,
    /// Engine brake torque of each control level [N·m]; level 0 is the engine off (0 N·m).
    pub torque_levels: Vec<f32>,
    /// The decision at `[(stage * 8 + 2 * gear_index + engine_on) * soc_points + j]`:
    /// `(gear − 1) · torque_levels.len() + level`, two bytes a cell where a torque and a gear
    /// took five (the FUDS table: 22 MB instead of 55).
    pub decision: Vec<u16>,
    /// SOC of the DP's own trajectory at every stage boundary (`stages + 1` values) [1].
    pub planned_soc: Vec<f32>,
}

/// What the policy says at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyCommand {
    pub engine_on: bool,
    pub engine_torque: f64,
    pub gear: u8,
}

/// Tag and version at the start of a policy file.
const TAG: &[u8] = b"hevesim-dp-policy-3\0";

impl DpPolicy {
    /// The policy file's bytes (tag + postcard), for the writer to store atomically.
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        postcard::to_extend(self, TAG.to_vec())
            .map_err(|e| format!("cannot encode the policy: {e}"))
    }

    /// Reads and checks a policy file.
    pub fn read(path: &Path) -> Result<DpPolicy, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("dp_policy_file {}: {e}", path.display()))?;
        let body = bytes
            .strip_prefix(TAG)
            .ok_or_else(|| format!("dp_policy_file {}: not a hevesim DP policy", path.display()))?;
        let p: DpPolicy = postcard::from_bytes(body)
            .map_err(|e| format!("dp_policy_file {}: corrupt: {e}", path.display()))?;
        p.check()
            .map_err(|why| format!("dp_policy_file {}: {why}", path.display()))?;
        Ok(p)
    }

    /// Everything the replay relies on: sizes that match the grid, finite numbers, real gears.
    fn check(&self) -> Result<(), String> {
        let n = self
            .stages
            .checked_mul(8)
            .and_then(|m| m.checked_mul(self.soc_points))
            .ok_or("the grid size overflows")?;
        if self.stages == 0 || self.soc_points < 2 {
            return Err(format!(
                "{} stages and {} SOC points: need at least 1 and 2",
                self.stages, self.soc_points
            ));
        }
        if self.decision.len() != n || self.planned_soc.len() != self.stages + 1 {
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
        if levels == 0 || 4 * levels > u16::MAX as usize + 1 {
            return Err(format!("{levels} torque levels: need 1 to 16384"));
        }
        if !self
            .torque_levels
            .iter()
            .chain(&self.planned_soc)
            .all(|v| v.is_finite())
            || self.torque_levels[0] != 0.0
        {
            return Err("non-finite torque or SOC, or a level 0 that is not 0 N·m".into());
        }
        if let Some(d) = self.decision.iter().find(|&&d| d as usize >= 4 * levels) {
            return Err(format!(
                "decision {d} names gear {} (1-4)",
                *d as usize / levels + 1
            ));
        }
        Ok(())
    }

    /// Engine torque [N·m] and gear (1–4) of the decision in `cell`.
    fn decided(&self, cell: usize) -> (f32, u8) {
        let levels = self.torque_levels.len();
        let d = self.decision[cell] as usize;
        (self.torque_levels[d % levels], (d / levels) as u8 + 1)
    }

    /// The DP's planned SOC at time `t`, linear between stage boundaries [1].
    pub fn planned_soc(&self, t: f64) -> f64 {
        let s = (t / self.dt).clamp(0.0, self.stages as f64);
        let k = (s as usize).min(self.stages - 1);
        let (a, b) = (self.planned_soc[k] as f64, self.planned_soc[k + 1] as f64);
        a + (s - k as f64) * (b - a)
    }

    /// The decision at time `t` in `gear` (1–4) with the engine `on` at `soc`: engine torque
    /// interpolated linearly in SOC, the discrete parts (on/off, gear) from the nearest point.
    pub fn command(&self, t: f64, gear: u8, on: bool, soc: f64) -> PolicyCommand {
        let k = ((t / self.dt) as usize).min(self.stages - 1);
        let g = 2 * (gear.clamp(1, 4) as usize - 1) + on as usize;
        let s = ((soc - self.soc_min) / (self.soc_max - self.soc_min)
            * (self.soc_points - 1) as f64)
            .clamp(0.0, (self.soc_points - 1) as f64);
        let j = (s as usize).min(self.soc_points - 2);
        let f = s - j as f64;
        let base = (k * 8 + g) * self.soc_points;
        let nearest = base + j + (f >= 0.5) as usize;
        let (nearest_torque, gear) = self.decided(nearest);
        let on = nearest_torque > 0.0;
        let (a, b) = (
            self.decided(base + j).0 as f64,
            self.decided(base + j + 1).0 as f64,
        );
        let torque = if on {
            a.max(0.0) + f * (b.max(0.0) - a.max(0.0))
        } else {
            0.0
        };
        PolicyCommand {
            engine_on: on,
            engine_torque: torque.max(if on { 1.0 } else { 0.0 }),
            gear,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> DpPolicy {
        let (stages, soc_points) = (2, 3);
        let n = stages * 8 * soc_points;
        DpPolicy {
            dt: 1.0,
            soc_min: 0.4,
            soc_max: 0.8,
            soc_points,
            stages,
            torque_levels: vec![0.0, 50.0],
            decision: vec![3; n],
            planned_soc: vec![0.6; stages + 1],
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
        let bad: [(&str, Spoil); 7] = [
            ("at least 1", |p| {
                p.stages = 0;
                p.decision.clear();
                p.planned_soc.truncate(1);
            }),
            ("overflows", |p| p.stages = usize::MAX / 4),
            ("inconsistent sizes", |p| p.soc_points = 4),
            ("must be positive", |p| p.dt = f64::INFINITY),
            ("not an interval", |p| p.soc_max = f64::NAN),
            ("non-finite", |p| p.torque_levels[1] = f32::NAN),
            ("names gear 5", |p| p.decision[5] = 8),
        ];
        for (why, spoil) in bad {
            let mut p = small();
            spoil(&mut p);
            let e = read_back(&p).unwrap_err();
            assert!(e.contains(why), "{why}: {e}");
        }
    }
}
