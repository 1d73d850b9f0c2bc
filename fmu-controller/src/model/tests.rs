use super::*;

#[test]
fn the_engine_starts_when_wanted_and_runs_its_minimum_on_time() {
    let min = 3.0;
    assert_eq!(held_on(None, 1.0, false, min), None);
    assert_eq!(held_on(None, 1.0, true, min), Some(1.0));
    // No longer wanted: held until 3 s have passed, then off.
    assert_eq!(held_on(Some(1.0), 3.9, false, min), Some(1.0));
    assert_eq!(held_on(Some(1.0), 4.0, false, min), None);
    // Still wanted: runs on, whatever the time.
    assert_eq!(held_on(Some(1.0), 100.0, true, min), Some(1.0));
}
use crate::policy::DpPolicy;

/// A controller driven by external pedals, with the engine at idle and the motor free.
fn controller(strategy: Strategy, policy: Option<DpPolicy>) -> (Controller, Measurements) {
    let params = ControllerParams {
        strategy,
        external_driver: true,
        dp_policy: policy.map(fmi_export::Shared::new),
        ..Default::default()
    };
    let cycle = DriveCycle::load("udds", std::path::Path::new("../data")).unwrap();
    let c = Controller::new(
        params,
        crate::plant::tests::hybrid(),
        DriverParams::default(),
        crate::shift::tests::v8(),
        cycle,
    )
    .unwrap();
    let m = Measurements {
        vehicle_speed: 10.0,
        engine_speed: 150.0,
        engine_max_torque: 500.0,
        engine_closed_throttle_torque: -40.0,
        output_speed: 100.0,
        gear: 2,
        motor_speed: 300.0,
        soc: 0.6,
        motor_max_torque: 200.0,
        motor_min_torque: -200.0,
        ..Default::default()
    };
    (c, m)
}

/// Engine on in gear 2 at 100 N·m in every stage, mode and SOC; the plan's SOC is 0.6
/// throughout.
fn always_on() -> DpPolicy {
    let (stages, n) = (2, 3);
    DpPolicy {
        provenance: Default::default(),
        dt: 1.0,
        soc_min: 0.4,
        soc_max: 0.8,
        soc_points: n,
        stages,
        torque_levels: vec![0.0, 100.0],
        mode_gears: vec![0, 2],
        decision: vec![3; stages * 2 * n].into_iter().collect(),
        planned_soc: vec![0.6; stages + 1],
        planned: vec![3; stages],
    }
}

#[test]
fn a_started_engine_idles_until_its_gear_is_in_while_the_motor_covers() {
    let (mut c, mut m) = controller(Strategy::RuleBased, None);
    m.pedal = 0.5;
    m.gear = 0;
    let shifting = c.step(0.0, 0.01, &m);
    assert!(shifting.engine_on);
    assert_eq!(shifting.engine_torque_demand, 0.0);
    let p_m_max = c.plant.motor_max_power;
    assert_eq!(shifting.split.p_m, shifting.split.p_req.min(p_m_max));
    m.gear = 2;
    let engaged = c.step(0.01, 0.01, &m);
    assert!(engaged.engine_torque_demand > 100.0);
    assert!(engaged.split.p_m < shifting.split.p_m);
}

#[test]
fn the_dp_replay_keeps_a_running_engine_on_through_a_brake_touch() {
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
    m.brake = 0.05;
    let cmd = c.step(0.5, 0.01, &m);
    assert!(cmd.engine_on, "the policy, not the brake, stops the engine");
    assert_eq!(cmd.engine_torque_demand, m.engine_closed_throttle_torque);
    assert!(cmd.motor_torque_request < 0.0, "the motor regenerates");
}

#[test]
fn the_dp_replay_steps_through_the_plans_modes_once_a_stage() {
    // Modes: 0 off, 1 starting in gear 2, 2 running in gear 2. From off the policy starts the
    // engine at level 1, a start runs on at closed throttle (level 0), running it stops.
    let (stages, n, levels) = (4, 3, 2);
    let next = [levels + 1, 2 * levels, 0];
    let mut p = always_on();
    p.stages = stages;
    p.mode_gears = vec![0, 2, 2];
    p.decision = (0..stages * 3 * n)
        .map(|i| next[(i / n) % 3] as u16)
        .collect();
    // A plan no SOC is near: the table decides (and no correction toward that plan).
    p.planned_soc = vec![0.0; stages + 1];
    p.planned = vec![3; stages];
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
    c.params.dp_soc_gain = 0.0;
    m.pedal = 0.3;
    let mut seen = Vec::new();
    for step in 0..400 {
        let cmd = c.step(step as f64 * 0.01, 0.01, &m);
        if step % 100 == 50 {
            seen.push((cmd.engine_on, cmd.gear_command, cmd.engine_torque_demand));
        }
    }
    let closed = m.engine_closed_throttle_torque;
    assert!(seen[0].0, "stage 0 starts the engine");
    assert!(seen[0].2 > 50.0, "{seen:?}");
    assert_eq!(seen[1], (true, 2, closed), "then closed throttle, in gear");
    assert_eq!((seen[2].0, seen[2].1), (false, 0), "then it stops: neutral");
    assert!(seen[3].0, "and starts again");
}

#[test]
fn the_dp_replay_decides_once_a_stage_at_the_soc_it_starts_at() {
    // Stage 0 from off: at SOC 0.4 start in gear 2 (level 1), at 0.6 and 0.8 stay off.
    let mut p = always_on();
    let (n, levels) = (3, 2);
    let mut cells = vec![0; p.stages * 2 * n];
    cells[0] = (levels + 1) as u16;
    // Stage 1 from off: the same, at index (1 · 2 modes + 0) · 3 SOC points + 0.
    cells[2 * n] = (levels + 1) as u16;
    p.decision = cells.into_iter().collect();
    // A plan no SOC is near: the table decides.
    p.planned_soc = vec![0.0; p.stages + 1];
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
    m.pedal = 0.3;
    m.soc = 0.6;
    assert!(
        !c.step(0.1, 0.01, &m).engine_on,
        "decided off at the stage's start"
    );
    m.soc = 0.4;
    assert!(
        !c.step(0.5, 0.01, &m).engine_on,
        "a SOC change inside the stage does not move its decision"
    );
    // The next stage decides anew, at the SOC it starts at (0.4), from the mode the stage
    // before ended in (off).
    assert!(c.step(1.0, 0.01, &m).engine_on);
    assert_eq!(c.replay().off_plan_stages(), 0);
}

/// A memory the step cannot go on from (a gear the gearbox lacks, which the shift schedule
/// would index past its lines with; a NaN integrator; a replayed mode the policy lacks) is
/// refused by the check fmi2DeSerializeFMUstate and every step make (issue 41, item 9).
#[test]
fn a_controller_memory_the_step_cannot_go_on_from_is_refused() {
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
    m.pedal = 0.3;
    c.step(0.1, 0.01, &m);
    assert_eq!(c.check_state(), Ok(()));
    let sound = c.dynamics();
    for gear in [0, 5] {
        c.shifter.restore((gear, 0.0));
        let e = c.check_state().unwrap_err();
        assert!(e.contains(&format!("gear {gear} is not one of 1-4")), "{e}");
    }
    c.restore(sound.clone());
    c.driver.restore(f64::NAN);
    let e = c.check_state().unwrap_err();
    assert!(e.contains("driver's integrator is NaN"), "{e}");
    c.restore(sound.clone());
    let decided = c.replay.decided.as_mut().unwrap();
    decided.command.mode = 99;
    let e = c.check_state().unwrap_err();
    assert!(
        e.contains("mode 99") && e.contains("outside the policy"),
        "{e}"
    );
    c.restore(sound);
    assert_eq!(c.check_state(), Ok(()));
}

#[test]
fn every_hybrid_strategy_asks_the_engines_and_the_motors_power_at_full_pedal() {
    for strategy in [
        Strategy::RuleBased,
        Strategy::DpPolicy,
        Strategy::Ecms,
        Strategy::Learned,
    ] {
        let (c, _) = controller(strategy, Some(always_on()));
        let p = &c.plant;
        assert_eq!(
            c.full_pedal_power(),
            p.engine_max_power + p.motor_max_power,
            "{strategy:?}"
        );
    }
    let (c, _) = controller(Strategy::Conventional, None);
    assert_eq!(c.full_pedal_power(), c.plant.engine_max_power);
}

#[test]
fn a_number_that_overflows_in_a_decision_is_named_and_commands_nothing() {
    let (mut c, mut m) = controller(Strategy::Ecms, None);
    m.pedal = 0.5;
    assert!(c.take_fault().is_none());
    let before = c.dynamics();
    // A SOC no FMU input takes (fmi2SetReal bounds it), as a corrupt state might hold it.
    m.soc = -1e308;
    let cmd = c.step(0.0, 0.01, &m);
    let fault = c.take_fault().expect("a fault");
    assert_eq!(fault, "the ECMS equivalence factor is inf");
    assert!(cmd.motor_torque_request.is_finite() && cmd.engine_torque_demand.is_finite());
    c.restore(before.clone());
    assert_eq!(c.dynamics(), before, "put back as it was");
}

#[test]
fn on_its_plan_the_replay_takes_the_plans_decision_off_it_the_tables_and_says_where() {
    // The table: the engine off everywhere; the plan: on in gear 2 at 100 N·m.
    let mut p = always_on();
    p.decision = vec![0; p.decision.len()].into_iter().collect();
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(p));
    m.pedal = 0.3;
    assert!(c.step(0.0, 0.01, &m).engine_on, "on the plan: its decision");
    assert_eq!(c.replay().followed_stages(), 1);
    // The next stage begins 0.03 below the plan's SOC, beyond the 0.02 band.
    m.soc = 0.57;
    assert!(
        !c.step(1.0, 0.01, &m).engine_on,
        "off the plan: the table's"
    );
    assert_eq!(c.replay().parted_at(), Some(1));
    // A supervisor's decision wins over both, without the SOC correction.
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
    m.pedal = 0.3;
    m.soc = 0.5;
    m.dp_command = Some(0);
    assert!(
        !c.step(0.0, 0.01, &m).engine_on,
        "the supervisor's engine off"
    );
    m.dp_command = Some(3);
    let cmd = c.step(1.0, 0.01, &m);
    assert!(cmd.engine_on && (cmd.engine_torque_demand - 100.0).abs() < 1e-9);
    assert_eq!(c.replay().parted_at(), None);
}

#[test]
fn a_replay_past_the_policys_last_stage_has_left_its_plan_and_says_where() {
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
    m.pedal = 0.3;
    for t in [0.0, 1.0] {
        c.step(t, 0.01, &m);
    }
    assert_eq!(c.replay().parted_at(), None);
    // The policy has two stages, ending at 2 s (still its last); the cycle goes on.
    c.step(2.0, 0.01, &m);
    assert_eq!(c.replay().parted_at(), None);
    let cmd = c.step(2.01, 0.01, &m);
    assert!(cmd.engine_on, "the last stage's table decision");
    assert_eq!(c.replay().parted_at(), Some(2));
    assert_eq!(c.replay().off_plan_stages(), 1);
    c.step(3.0, 0.01, &m);
    assert_eq!(
        c.replay().off_plan_stages(),
        2,
        "every stage past the end counts"
    );
}

#[test]
fn the_dp_replay_adds_engine_power_in_proportion_to_the_soc_behind_plan() {
    let (mut c, mut m) = controller(Strategy::DpPolicy, Some(always_on()));
    m.pedal = 0.3;
    let on_plan = c.step(0.5, 0.01, &m);
    assert_eq!(on_plan.engine_torque_demand, 100.0);
    // The SOC behind the plan at a stage's start is held over the stage.
    m.soc = 0.599;
    let behind = c.step(1.0, 0.01, &m);
    let extra = (behind.engine_torque_demand - 100.0) * m.engine_speed;
    assert!((extra - 1e7 * 0.001).abs() < 1e-6, "{extra} W");
    assert!(behind.split.p_m < on_plan.split.p_m, "the motor takes less");
    m.soc = 0.6;
    let held = c.step(1.5, 0.01, &m);
    assert_eq!(held.engine_torque_demand, behind.engine_torque_demand);
}
