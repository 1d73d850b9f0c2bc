//! The truck DP on the simplified model, from the packed FMUs' own data.

use crate::common;
use common::fmu_dir;

use dp::Problem;
use master::optimal::rollout::CANDIDATES;
use master::optimal::{
    ecms, learned, rule_based, simulate_start, solve, solve_on_truck, solve_to, traction,
    wheel_speed, wheel_torque, HybridDp, HybridModel, LikeForLike, Penalties, Phase, GRIP_LIMIT,
};
use master::run;
use master::run::RunSpec;
use master::truck::{Strategy, Truck};
use std::path::{Path, PathBuf};

/// The first 300 s of FUDS (the first hill, to 56 mph, and back) as a cycle file in `dir`.
fn first_300_s_file(dir: &Path) -> PathBuf {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let full = fmu_controller::DriveCycle::load("udds", &data).unwrap();
    let csv = dir.join("part.csv");
    let rows: Vec<String> = (0..=300)
        .map(|t| format!("{t},{}", full.speed(t as f64)))
        .collect();
    std::fs::write(&csv, format!("time_s,speed_m_s\n{}\n", rows.join("\n"))).unwrap();
    csv
}

fn first_300_s() -> fmu_controller::DriveCycle {
    let dir = tempfile::tempdir().unwrap();
    fmu_controller::DriveCycle::from_csv(&first_300_s_file(dir.path()), "part").unwrap()
}

#[test]
fn the_dp_is_charge_sustaining_and_grid_converged() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let cycle = first_300_s();
    let problem = |n| HybridDp::for_cycle(&model, &cycle, n, 21);
    let (fine, plan) = solve(&problem(1001), 0.6, None).unwrap();
    let (finer, _) = solve(&problem(2001), 0.6, None).unwrap();
    for r in [&fine, &finer] {
        assert!(r.meets_end_soc);
        // At least the initial SOC, and no more than one grid spacing above it.
        assert!(
            r.soc_end >= 0.6 - 1e-9 && r.soc_end < 0.6 + 4e-4,
            "final SOC {}",
            r.soc_end
        );
    }
    assert!(
        fine.fuel_kg > 0.1 && fine.fuel_kg < 1.0,
        "{} kg",
        fine.fuel_kg
    );
    assert!(plan.iter().all(|s| (0.4..=0.8).contains(&s.soc)));
    // Once the grid resolves one stage's SOC change (≈ 4e-4), halving its spacing changes the
    // fuel by less than 0.3 %.
    let change = (finer.fuel_kg / fine.fuel_kg - 1.0).abs();
    assert!(
        change < 0.003,
        "1001 points {} kg vs 2001 points {} kg",
        fine.fuel_kg,
        finer.fuel_kg
    );
}

#[test]
fn the_dp_beats_the_rules_on_the_same_simplified_model() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let mut problem = HybridDp::for_cycle(&model, &first_300_s(), 1001, 21);
    let rules = rule_based(&problem, &model, 0.6);
    assert_eq!(rules.infeasible_stages, 0);
    let no_worse = dp::Target {
        lo: rules.soc_end,
        hi: f64::INFINITY,
    };
    let (dp, _) = solve_to(&problem, 0.6, no_worse, None).unwrap();
    assert!(dp.soc_end >= rules.soc_end - 1e-9);
    // On the objective both pay (fuel + the same shift and start penalties), and on fuel alone
    // once the penalties are dropped: the rules' trajectory is one the DP could have taken.
    assert!(
        dp.cost_kg < rules.cost_kg,
        "DP {} kg vs rules {} kg",
        dp.cost_kg,
        rules.cost_kg
    );
    problem.set_penalties(Penalties {
        shift: 0.0,
        start: 0.0,
    });
    let rules = rule_based(&problem, &model, 0.6);
    let (fuel_only, _) = solve_to(&problem, 0.6, no_worse, None).unwrap();
    assert!(
        fuel_only.fuel_kg < rules.fuel_kg,
        "DP {} kg vs rules {} kg",
        fuel_only.fuel_kg,
        rules.fuel_kg
    );
}

/// A climb no control holds the trace on (40 mph up 8 %), then a stop: issue 40's case, where
/// the rules burned less fuel than the DP to the same end SOC.
fn short_climb(dir: &Path) -> fmu_controller::DriveCycle {
    let csv = dir.join("climb.csv");
    std::fs::write(
        &csv,
        "time_s,speed_mph,grade_percent\n0,0,0\n30,40,8\n90,40,8\n120,0,0\n130,0,0\n",
    )
    .unwrap();
    fmu_controller::DriveCycle::from_csv(&csv, "climb").unwrap()
}

#[test]
fn a_problem_too_long_to_keep_its_action_tables_recomputes_the_same_actions() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let climb = short_climb(dir.path());
    let grid = dp::Grid {
        min: 0.4,
        max: 0.8,
        points: 401,
    };
    let kept = HybridDp::new(&model, &climb, 1.0, 21, grid);
    let recomputed = HybridDp::new_within(&model, &climb, 1.0, 21, grid, 0);
    assert!(kept.keeps_actions() && !recomputed.keeps_actions());
    let mut present = 0;
    for k in 0..kept.stages() + 1 {
        for m in 0..kept.modes() {
            for u in 0..kept.levels() + 1 {
                let (a, b) = (kept.action(k, m, u), recomputed.action(k, m, u));
                // Debug prints every f64 to its bits (and tells −0 from 0).
                assert_eq!(
                    format!("{a:?}"),
                    format!("{b:?}"),
                    "stage {k}, mode {m}, control {u}"
                );
                present += a.is_some() as usize;
            }
        }
    }
    assert!(present > 2000, "{present} actions compared");
    let (a, b) = (
        rule_based(&kept, &model, 0.6),
        rule_based(&recomputed, &model, 0.6),
    );
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let (a, _) = solve(&kept, 0.6, None).unwrap();
    let (b, _) = solve(&recomputed, 0.6, None).unwrap();
    assert_eq!((a.fuel_kg, a.soc_end), (b.fuel_kg, b.soc_end));
}

#[test]
fn where_the_truck_falls_short_the_dp_buys_delivered_work_and_never_loses_on_its_objective() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let problem = HybridDp::for_cycle(&model, &short_climb(dir.path()), 1001, 41);
    let rules = rule_based(&problem, &model, 0.6);
    let no_worse = dp::Target {
        lo: rules.soc_end,
        hi: f64::INFINITY,
    };
    let (dp, _) = solve_to(&problem, 0.6, no_worse, None).unwrap();
    assert!(dp.meets_end_soc && dp.soc_end >= rules.soc_end - 1e-9);
    // Both fall short of the climb by over a megajoule; the DP delivers more of it.
    assert!(rules.shortfall_j > 1e6 && dp.shortfall_j > 1e6);
    let margin = LikeForLike::of(&dp, &rules);
    assert!(!margin.same_work(), "{margin:?}");
    assert!(margin.more_delivered_j > 0.0, "{margin:?}");
    // On the objective it minimizes it is ahead, whatever the fuel alone says.
    assert!(dp.cost_kg < rules.cost_kg, "{margin:?}");
    assert!(margin.describe().contains("by the objective"));
    // Back to the start SOC is out of reach after the climb (no charging at a stop): the plan
    // says so instead of passing for charge-sustaining.
    let (back, _) = solve(&problem, 0.6, None).unwrap();
    assert!(!back.meets_end_soc && back.soc_end < 0.55, "{back:?}");
    assert_eq!(back.soc_target, 0.6);
}

#[test]
fn the_plan_carried_onto_the_truck_is_what_its_replay_does_and_a_replay_off_it_says_so() {
    let dir = fmu_dir();
    let model = HybridModel::load(&dir).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let cycle_file = first_300_s_file(tmp.path());
    let cycle = fmu_controller::DriveCycle::from_csv(&cycle_file, "part").unwrap();
    let policy = tmp.path().join("policy.bin");
    let truck = RunSpec {
        in_process: true,
        ..RunSpec::new(Truck::Hybrid, &cycle_file.display().to_string(), &dir)
    };
    let problem = HybridDp::for_cycle(&model, &cycle, 1001, 41);
    let (plan, _, rolled) =
        solve_on_truck(&problem, &model, 0.6, &truck, CANDIDATES, &policy, None).unwrap();
    assert_eq!(rolled.plan.decisions.len(), problem.stages());
    // The rollout's plan, or the model's own where its replay did better: what the truck did.
    match &rolled.kept_model_plan {
        None => assert!(rolled.tried >= problem.stages() && rolled.changed_stages > 0),
        Some(why) => assert!(
            why.contains("did better") || why.contains("could not go on"),
            "{why}"
        ),
    }
    // The replay, through the FMUs, closed loop: the truck does what the plan did, to the bit.
    let replay = |soc0: f64| {
        run::run(&RunSpec {
            strategy: Strategy::Dp,
            soc_initial: soc0,
            overrides: vec![format!("controller.dp_policy_file={}", policy.display())],
            ..RunSpec::new(Truck::Hybrid, &cycle_file.display().to_string(), &dir)
        })
        .unwrap()
    };
    let on_plan = replay(0.6);
    assert_eq!(on_plan.fuel_kg, rolled.fuel_kg);
    assert_eq!(on_plan.soc_end, rolled.soc_end);
    if rolled.kept_model_plan.is_none() {
        assert_eq!(on_plan.dp_parted_at, None);
        assert_eq!(on_plan.dp_plan_stages as usize, problem.stages());
        assert!(on_plan.trusted, "{:?}", on_plan.warnings);
    }
    // The plan on the truck burns more than the simplified model's own, and ends where the
    // DP ends, at its start SOC within a few thousandths.
    assert!(
        rolled.fuel_kg > plan.fuel_kg,
        "{} vs {}",
        rolled.fuel_kg,
        plan.fuel_kg
    );
    assert!((rolled.soc_end - 0.6).abs() < 0.004, "{}", rolled.soc_end);
    // From a SOC beyond the plan's band the replay follows the table, and its summary says
    // where it left the plan.
    let off = replay(0.65);
    assert_eq!(off.dp_parted_at, Some(0));
    assert!(!off.trusted);
    assert!(
        off.warnings
            .iter()
            .any(|w| w.contains("left its plan at stage 0")),
        "{:?}",
        off.warnings
    );
    // The policy says what it was solved for, and a replay on anything else is refused,
    // naming what differs (issue 41, item 5): another cycle, another truck.
    let provenance = fmu_controller::DpPolicy::read_provenance(&policy).unwrap();
    assert_eq!(provenance.soc_start, 0.6);
    assert_eq!(provenance.cycle, cycle.fingerprint());
    assert!(provenance
        .truck
        .iter()
        .any(|t| t.starts_with("engine guid=")));
    let elsewhere = |cycle: &str, overrides: &[&str]| {
        run::run(&RunSpec {
            strategy: Strategy::Dp,
            overrides: std::iter::once(format!("controller.dp_policy_file={}", policy.display()))
                .chain(overrides.iter().map(|o| o.to_string()))
                .collect(),
            ..RunSpec::new(Truck::Hybrid, cycle, &dir)
        })
        .unwrap_err()
        .to_string()
    };
    let e = elsewhere("hwfet", &[]);
    assert!(
        e.contains("was solved for the cycle part") && e.contains("not for hwfet"),
        "{e}"
    );
    let e = elsewhere(
        &cycle_file.display().to_string(),
        &["vehicle.total_mass=9000"],
    );
    assert!(
        e.contains("solved for another truck")
            && e.contains(
                "the policy's truck has nothing where this run's has vehicle.total_mass=9000"
            ),
        "{e}"
    );
}

#[test]
fn a_start_is_the_engine_models_own_crank_idle_and_spin_up() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let (e, tc, d) = (&model.engine, &model.converter, &model.driveline);
    let (turbine, torque) = (60.0, 300.0);
    let stages = simulate_start(
        &e.unloaded_at(0.0),
        tc,
        d.charging_pump_torque,
        d.gearbox.inertia_phase,
        turbine,
        torque,
        1.0,
        3,
    );
    let idle = e.params().governor.idle_speed;
    let first = stages[0];
    assert!(first.starter_work > 100.0, "{first:?}");
    assert!(stages[1].starter_work == 0.0, "the starter only cranks");
    assert!(first.fuel > 0.0 && first.end_speed > idle, "{first:?}");
    // Steady at this torque and turbine speed the converter passes far more than a start does
    // in its first second, and the start approaches it.
    let steady_pump = tc
        .pump_speed(turbine, torque - d.charging_pump_torque, 300.0)
        .unwrap();
    let steady = tc.torques(steady_pump, turbine).1;
    assert!(first.turbine_torque < 0.8 * steady, "{first:?} vs {steady}");
    assert!(
        stages[2].turbine_torque > 0.9 * steady,
        "{:?} vs {steady}",
        stages[2]
    );
    // The same engine already at idle skips the crank.
    let warm = simulate_start(
        &e.unloaded_at(idle),
        tc,
        d.charging_pump_torque,
        0.0,
        turbine,
        torque,
        1.0,
        1,
    );
    assert!(warm[0].starter_work == 0.0 && warm[0].turbine_torque > first.turbine_torque);
}

#[test]
fn the_plan_keeps_the_controllers_minimum_on_time_and_idles_at_a_stop() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let problem = HybridDp::for_cycle(&model, &first_300_s(), 1001, 21);
    let min_on = (model.controller.engine_min_on_time / problem.dt).ceil() as usize;
    assert_eq!(problem.min_on_stages(), min_on);
    let (dp, plan) = solve(&problem, 0.6, None).unwrap();
    assert!(dp.engine_starts > 0);
    for w in plan.windows(2) {
        if w[0].engine_on && !w[1].engine_on {
            assert!(
                w[0].on_stages >= min_on,
                "stopped after {} stages",
                w[0].on_stages
            );
        }
    }
    // At a stop the engine on in gear burns idle fuel against the converter and drives nothing;
    // coasting down with the engine on, the turbine drags it without fuel and it takes some of
    // what the motor would have regenerated.
    let standing = problem.demand.iter().position(|d| d.speed == 0.0).unwrap();
    let braking = problem
        .demand
        .iter()
        .position(|d| (-12e3..-3e3).contains(&d.pinion_power) && d.speed > 8.0)
        .unwrap();
    let running = |g: usize| {
        problem.mode_of(Phase::On {
            gear: g,
            stage: usize::MAX,
        })
    };
    let idle = problem.action(standing, running(0), 0).unwrap();
    assert!(idle.fuel > 0.0 && idle.electrical_power == 0.0, "{idle:?}");
    let off = problem.action(braking, 0, 0).unwrap();
    let coast = (0..4)
        .find_map(|g| problem.action(braking, running(g), 0))
        .unwrap();
    assert!(coast.fuel == 0.0 && coast.engine_torque < 0.0, "{coast:?}");
    assert!(
        coast.electrical_power > off.electrical_power,
        "{coast:?} vs {off:?}"
    );
    // Neither a stop nor a start is a control of a running mode, nor a closed throttle of a start.
    let start = problem.mode_of(Phase::On { gear: 0, stage: 1 });
    assert!(problem.action(standing, start, 0).is_none());
    assert!(problem.step(braking, start, 3, 0.6).is_none());
}

#[test]
fn the_dp_wheel_slips_as_the_vehicle_models_tyre() {
    let v = fmu_vehicle::VehicleParams::default();
    let rolling = 10.0 / v.wheel_radius;
    let driving = wheel_speed(&v, 10.0, 1.0, 0.0);
    let braking = wheel_speed(&v, 10.0, -1.0, 0.0);
    assert!(driving > rolling && braking < rolling);
    // The tyre law F = μ·N·tanh(C·slip/μ), slip relative to the faster speed, gives the force
    // back: the truck's inertia and road load on the rear axle's load with its transfer.
    let g = 9.80665;
    let force = v.mass() * 1.0 + v.aero_coefficient * 100.0 + v.rolling_resistance * v.mass() * g;
    let normal = (v.rear_sprung_mass() + v.unsprung_mass_rear) * g
        + v.mass() * 1.0 * v.cg_height_over_wheelbase;
    let slip = (driving * v.wheel_radius - 10.0) / (driving * v.wheel_radius);
    let mu = v.friction_coefficient;
    let back = mu * normal * (v.slip_stiffness * slip / mu).tanh();
    assert!((back / force - 1.0).abs() < 1e-9, "{back} vs {force} N");
    assert!(slip > 0.005 && slip < 0.05, "{slip}");
}

/// The DP plans within the pack's own SOC range, and a charge balance searches start SOCs
/// there: a pack set to 0.5–0.7 is neither planned nor balanced at 0.4 (issue 41, item 13).
#[test]
fn the_dp_and_the_charge_balance_keep_to_the_packs_own_soc_range() {
    let dir = fmu_dir();
    let narrow = [
        "battery.soc_min=0.5".to_owned(),
        "battery.soc_max=0.7".to_owned(),
    ];
    let model = HybridModel::with_overrides(&dir, &narrow).unwrap();
    assert_eq!(HybridDp::soc_window(&model), (0.5, 0.7));
    let problem = HybridDp::for_cycle(&model, &first_300_s(), 101, 11);
    assert_eq!((problem.grid.min, problem.grid.max), (0.5, 0.7));
    let default = HybridModel::load(&dir).unwrap();
    assert_eq!(HybridDp::soc_window(&default), (0.4, 0.8));
    let spec = RunSpec {
        overrides: narrow.to_vec(),
        ..RunSpec::new(Truck::Hybrid, "udds", &dir)
    };
    assert_eq!(run::charge_balance::soc_window(&spec), (0.5, 0.7));
    let plain = RunSpec::new(Truck::Hybrid, "udds", &dir);
    assert_eq!(run::charge_balance::soc_window(&plain), (0.3, 0.9));
}

/// A climb steeper than the tyres' grip (30 % on ice, μ 0.3 on the rear axle's load) is planned at the
/// grip the vehicle FMU's tyre can give, the rest of its force a shortfall, never a plan at a
/// force the tyre law cannot carry (issue 41, item 16).
#[test]
fn the_dp_plans_no_tyre_force_beyond_the_grip_and_books_the_rest_as_shortfall() {
    let v = fmu_vehicle::VehicleParams {
        friction_coefficient: 0.3,
        ..Default::default()
    };
    let sin = (0.3f64).atan().sin();
    let steep = traction(&v, 4.47, 0.0, sin);
    assert!(steep.beyond_grip > 1e3, "{steep:?}");
    let g = 9.80665;
    // The force on the road: the wheel torque less the bearings' drag, over the radius.
    let r = v.wheel_radius;
    let force = (wheel_torque(&v, 4.47, 0.0, sin) - v.bearing_damping * 4.47 / r) / r;
    let normal = (v.rear_sprung_mass() + v.unsprung_mass_rear) * g;
    let carried = GRIP_LIMIT * v.friction_coefficient * normal;
    assert!(
        (steep.beyond_grip - (force - carried)).abs() < 1e-6 * force,
        "{steep:?} {force} {carried}"
    );
    // The wheel turns at the slip of the grip limit, not beyond it.
    let slip = 1.0 - 4.47 / (steep.wheel_speed * v.wheel_radius);
    let at_limit = v.friction_coefficient / v.slip_stiffness * GRIP_LIMIT.atanh();
    assert!((slip - at_limit).abs() < 1e-12, "{slip} vs {at_limit}");
    assert_eq!(traction(&v, 4.47, 0.0, 0.05).beyond_grip, 0.0);

    // Over a cycle up that hill, the rules fall short by at least what the tyres cannot carry.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("wall.csv");
    std::fs::write(&csv, "time_s,speed_mph,grade_percent\n0,10,30\n60,10,30\n").unwrap();
    let cycle = fmu_controller::DriveCycle::from_csv(&csv, "wall").unwrap();
    let mut model = HybridModel::load(&fmu_dir()).unwrap();
    model.vehicle.friction_coefficient = 0.3;
    let problem = HybridDp::for_cycle(&model, &cycle, 201, 21);
    let rules = rule_based(&problem, &model, 0.6);
    let beyond = steep.beyond_grip * 4.47 * 59.0;
    assert!(
        rules.shortfall_j >= beyond,
        "{} J vs {beyond} J",
        rules.shortfall_j
    );
}

/// The causal strategies on the simplified model decide as the controller FMU does and take
/// only paths the DP could take (issue 27, item 3): a start passes through the start's stage
/// and the spin-up stages of the minimum on time, every move is one of the DP's, and the shift
/// schedule and the gear ratios are the controller's, overrides included.
#[test]
fn the_causal_strategies_take_paths_the_dp_could_take_on_the_controllers_schedule() {
    let dir = fmu_dir();
    let cycle = first_300_s();
    let model = HybridModel::load(&dir).unwrap();
    let problem = HybridDp::for_cycle(&model, &cycle, 201, 21);
    let runs = [
        ("rules", rule_based(&problem, &model, 0.6)),
        ("ECMS", ecms(&problem, &model, 0.6)),
        ("learned rules", learned(&problem, &model, 0.6)),
    ];
    for (name, run) in &runs {
        assert_eq!(run.infeasible_stages, 0, "{name}");
        assert!(
            run.engine_starts > 0,
            "{name} never starts the engine: {run:?}"
        );
        let mut from = 0;
        for (k, &(mode, u)) in run.decisions.iter().enumerate() {
            assert!(
                problem.successors(from).iter().any(|&(m, _)| m == mode),
                "{name}, stage {k}: {:?} to {:?} is not a move the DP has",
                problem.phase(from),
                problem.phase(mode)
            );
            assert!(problem.action(k, mode, u).is_some(), "{name}, stage {k}");
            from = mode;
        }
    }
    // The controller's schedule and ratios, as set: a longer interval between shifts, or the
    // conventional ratios, change how the rules shift.
    let shifts = |overrides: &[&str]| {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let m = HybridModel::with_overrides(&dir, &o).unwrap();
        rule_based(&HybridDp::for_cycle(&m, &cycle, 201, 21), &m, 0.6).shifts
    };
    let base = runs[0].1.shifts;
    assert_ne!(shifts(&["controller.shift_min_interval=8"]), base);
    assert_ne!(shifts(&["driveline.ratio_set=1"]), base);
}

#[test]
fn the_grid_sweep_of_the_controls_is_the_pointwise_one_to_the_bit() {
    // The backward pass sweeps each control over the grid's points at once
    // (Problem::for_each_control_over, the packs kept per grid point); the forward pass and the
    // rollout step one SOC at a time (Problem::for_each_control). Both must give the same
    // next SOCs and costs, or the backward pass's decisions are not the ones the forward pass
    // takes. On the problem's own grid and on another one (the packs computed there).
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let climb = short_climb(dir.path());
    let grid = dp::Grid {
        min: 0.4,
        max: 0.8,
        points: 201,
    };
    let problem = HybridDp::new(&model, &climb, 1.0, 21, grid);
    let other = dp::Grid { points: 77, ..grid };
    let mut compared = 0;
    for g in [grid, other] {
        for k in 0..problem.stages() {
            for m in 0..problem.modes() {
                let points = 3..g.points - 5;
                let mut swept = vec![Vec::new(); points.len()];
                problem.for_each_control_over(k, m, &g, points.clone(), |u, next, cost, ok| {
                    for (i, s) in swept.iter_mut().enumerate() {
                        if ok[i] {
                            s.push(format!("{u} {:?} {:?}", next[i], cost[i]));
                        }
                    }
                });
                for (i, j) in points.enumerate() {
                    let mut pointwise = Vec::new();
                    problem.for_each_control(k, m, g.value(j), |u, next, cost| {
                        pointwise.push(format!("{u} {next:?} {cost:?}"))
                    });
                    assert_eq!(
                        swept[i], pointwise,
                        "grid of {}, stage {k}, mode {m}, point {j}",
                        g.points
                    );
                    compared += pointwise.len();
                }
            }
        }
    }
    assert!(compared > 100_000, "{compared} steps compared");
}
