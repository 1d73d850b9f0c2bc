//! The DP policy's replay, decided once a stage: on the plan (its mode where the plan was and
//! its SOC within a band of the plan's) the plan's own decision; off it the policy table's at
//! the measured SOC; a supervisor's decision where one is given (the DP's rollout on the truck
//! tries its candidates so); and open loop the plan's decision whatever the SOC. The SOC the
//! replay is behind the plan at the stage's start is held over the stage, for the engine's
//! correction.

use crate::policy::{DpPolicy, PolicyCommand};
use serde::{Deserialize, Serialize};

/// The replay's decision for one stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Decided {
    pub stage: usize,
    pub command: PolicyCommand,
    /// The plan's SOC less the measured one at the stage's start (0 when a supervisor or the
    /// open loop decides) [1].
    pub behind: f64,
}

/// How the replay decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayRules {
    /// Follow the plan's decisions whatever the SOC, without correction.
    pub open_loop: bool,
    /// How far from the plan's SOC the replay still follows the plan's decisions [1].
    pub plan_band: f64,
}

/// The replay's memory.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    pub(crate) decided: Option<Decided>,
    /// Stages decided from a policy cell without a decision (the nearest SOC's taken).
    off_plan: u32,
    /// Stages decided by the plan's own decision.
    followed: u32,
    /// The first stage the replay left the plan (its SOC beyond the band, or its mode not the
    /// plan's).
    parted_at: Option<usize>,
}

impl Replay {
    /// Whether the present decision is one `policy` (the replayed one, if any) can go on from:
    /// a stage and a mode of the policy, a gear of the gearbox, finite numbers.
    pub(crate) fn check(&self, policy: Option<&DpPolicy>) -> Result<(), String> {
        let Some(d) = &self.decided else {
            return Ok(());
        };
        let c = &d.command;
        fmi_export::finite_state(&[
            ("replay's SOC behind the plan", d.behind),
            ("replayed engine torque", c.engine_torque.unwrap_or(0.0)),
        ])?;
        if c.gear > 4 {
            return Err(format!(
                "the replayed decision's gear {} is not one of 0-4",
                c.gear
            ));
        }
        match policy {
            Some(p) if d.stage >= p.stages || c.mode >= p.modes() => Err(format!(
                "the replayed decision (stage {}, mode {}) is outside the policy's {} stages of {} modes",
                d.stage,
                c.mode,
                p.stages,
                p.modes()
            )),
            None => Err("it holds a replayed decision but replays no policy".into()),
            Some(_) => Ok(()),
        }
    }

    /// The decision for the stage holding time `t` at SOC `soc`, taken at the stage's first
    /// instant and held through it; `supervisor` is a decision given from outside (coded as
    /// the policy codes its decisions).
    pub fn decide(
        &mut self,
        policy: &DpPolicy,
        t: f64,
        soc: f64,
        supervisor: Option<u16>,
        rules: ReplayRules,
    ) -> Decided {
        let k = policy.stage_of(t);
        if let Some(d) = self.decided.filter(|d| d.stage == k) {
            return d;
        }
        let from = self.decided.map_or(0, |d| d.command.mode);
        let behind = policy.planned_soc(k) - soc;
        // Past the policy's last stage there is no plan: the replay has left it.
        let on_plan = k < policy.stages
            && behind.abs() <= rules.plan_band
            && (k == 0 || from == policy.planned_mode(k - 1));
        let (command, behind) = if let Some(code) = supervisor {
            (policy.decode(code), 0.0)
        } else if rules.open_loop {
            (policy.planned_command(k), 0.0)
        } else if on_plan {
            self.followed += 1;
            (policy.planned_command(k), behind)
        } else {
            self.parted_at.get_or_insert(k);
            let c = policy.command(k, from, soc);
            self.off_plan += u32::from(c.off_plan);
            (c, behind)
        };
        let d = Decided {
            stage: k,
            command,
            behind,
        };
        self.decided = Some(d);
        d
    }

    /// Stages decided from a cell without a decision.
    pub fn off_plan_stages(&self) -> u32 {
        self.off_plan
    }

    /// Stages that followed the plan's own decision.
    pub fn followed_stages(&self) -> u32 {
        self.followed
    }

    /// The first stage the replay left the plan, if it did.
    pub fn parted_at(&self) -> Option<usize> {
        self.parted_at
    }
}
