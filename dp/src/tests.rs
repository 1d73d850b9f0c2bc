use super::*;

/// x' = x + u, cost x² + u², free end: the discrete Riccati recursion gives the optimum.
struct Lq {
    controls: Vec<f64>,
    successors: Vec<(usize, f64)>,
}

impl Problem for Lq {
    fn stages(&self) -> usize {
        20
    }
    fn modes(&self) -> usize {
        1
    }
    fn controls(&self) -> usize {
        self.controls.len()
    }
    fn successors(&self, _: usize) -> &[(usize, f64)] {
        &self.successors
    }
    fn step(&self, _: usize, _: usize, u: usize, x: f64) -> Option<(f64, f64)> {
        let u = self.controls[u];
        Some((x + u, x * x + u * u))
    }
}

#[test]
fn linear_quadratic_matches_riccati() {
    let lq = Lq {
        controls: (0..=240).map(|k| -1.0 + k as f64 * 0.005).collect(),
        successors: vec![(0, 0.0)],
    };
    let grid = Grid {
        min: -0.5,
        max: 1.5,
        points: 801,
    };
    let sol = solve(
        &lq,
        grid,
        Target {
            lo: -10.0,
            hi: 10.0,
        },
    );
    let mut p = 0.0;
    for _ in 0..20 {
        p = 1.0 + p - p * p / (1.0 + p);
    }
    let exact = p * 1.0 * 1.0;
    let dp = sol.cost_to_go(0, 0, 1.0).unwrap();
    assert!(
        (dp - exact).abs() < 0.01 * exact,
        "DP {dp} vs Riccati {exact}"
    );
    let traj = sol.trajectory(0, 1.0);
    let realized: f64 = traj.iter().map(|d| d.cost).sum();
    assert!(
        (realized - exact).abs() < 0.01 * exact,
        "forward pass {realized} vs {exact}"
    );
}

/// A graph: the modes are nodes, switching follows edges; x is 1 once the destination is reached.
struct Graph {
    edges: Vec<Vec<(usize, f64)>>,
    destination: usize,
}

impl Problem for Graph {
    fn stages(&self) -> usize {
        6
    }
    fn modes(&self) -> usize {
        self.edges.len()
    }
    fn controls(&self) -> usize {
        1
    }
    fn successors(&self, m: usize) -> &[(usize, f64)] {
        &self.edges[m]
    }
    fn step(&self, _: usize, m: usize, _: usize, x: f64) -> Option<(f64, f64)> {
        Some((if m == self.destination { 1.0 } else { x }, 0.0))
    }
}

#[test]
fn shortest_path_on_a_small_graph() {
    // 0→1 (4), 0→2 (1), 2→1 (2), 1→3 (1), 2→3 (5), 3→4 (3); staying put costs nothing.
    let mut edges: Vec<Vec<(usize, f64)>> = (0..5).map(|m| vec![(m, 0.0)]).collect();
    for (a, b, c) in [
        (0, 1, 4.0),
        (0, 2, 1.0),
        (2, 1, 2.0),
        (1, 3, 1.0),
        (2, 3, 5.0),
        (3, 4, 3.0),
    ] {
        edges[a].push((b, c));
    }
    let g = Graph {
        edges,
        destination: 4,
    };
    let sol = solve(
        &g,
        Grid {
            min: 0.0,
            max: 1.0,
            points: 2,
        },
        Target { lo: 1.0, hi: 1.0 },
    );
    // 0 → 2 → 1 → 3 → 4 costs 1 + 2 + 1 + 3 = 7 (0 → 1 → 3 → 4 costs 8, 0 → 2 → 3 → 4 costs 9).
    assert_eq!(sol.cost_to_go(0, 0, 0.0), Some(7.0));
    let mut path: Vec<usize> = std::iter::once(0)
        .chain(sol.trajectory(0, 0.0).iter().map(|d| d.mode))
        .collect();
    path.dedup(); // waiting is free, so the optimum may wait; the route is what counts
    assert_eq!(path, [0, 2, 1, 3, 4]);
    assert!(sol.level(0, 0, 0.0).unwrap() <= 0.0);
}

#[test]
fn the_kept_decisions_are_the_ones_decide_takes() {
    let lq = Lq {
        controls: (0..=40).map(|k| -1.0 + k as f64 * 0.05).collect(),
        successors: vec![(0, 0.0)],
    };
    let grid = Grid {
        min: -0.5,
        max: 1.5,
        points: 41,
    };
    let sol = solve(&lq, grid, Target { lo: 0.2, hi: 10.0 });
    let mut compared = 0;
    for k in 0..lq.stages() {
        for j in 0..grid.points {
            let decided = sol.decide(k, 0, grid.value(j)).map(|d| (d.mode, d.control));
            assert_eq!(sol.grid_decision(k, 0, j), decided, "stage {k}, point {j}");
            compared += decided.is_some() as usize;
        }
    }
    assert!(compared > 500, "{compared} decisions compared");
}

/// x' = x + 0.013·u + 0.004 with u ∈ {−1, 0, 1} and cost |u|: ten stages of drift must be
/// cancelled to end within ±0.0015 of 0.5 — a band narrower than the grid spacing (0.01).
struct Drift {
    successors: Vec<(usize, f64)>,
}

impl Problem for Drift {
    fn stages(&self) -> usize {
        10
    }
    fn modes(&self) -> usize {
        1
    }
    fn controls(&self) -> usize {
        3
    }
    fn successors(&self, _: usize) -> &[(usize, f64)] {
        &self.successors
    }
    fn step(&self, _: usize, _: usize, u: usize, x: f64) -> Option<(f64, f64)> {
        let u = u as f64 - 1.0;
        Some((x + 0.013 * u + 0.004, u.abs()))
    }
}

#[test]
fn the_level_set_meets_a_narrow_final_constraint_where_a_plain_penalty_fails() {
    let problem = Drift {
        successors: vec![(0, 0.0)],
    };
    let grid = Grid {
        min: 0.3,
        max: 0.7,
        points: 41,
    };
    let target = Target {
        lo: 0.4985,
        hi: 0.5015,
    };

    // Naive: terminal cost 0 inside the band, infinite outside, interpolated like any cost.
    let mut j: Vec<f64> = (0..grid.points)
        .map(|i| {
            if target.violation(grid.value(i)) <= 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        })
        .collect();
    for k in (0..problem.stages()).rev() {
        j = (0..grid.points)
            .map(|i| {
                (0..3)
                    .filter_map(|u| {
                        let (next, c) = problem.step(k, 0, u, grid.value(i))?;
                        let s = (next - grid.min) / grid.spacing();
                        if !(0.0..(grid.points - 1) as f64).contains(&s) {
                            return None;
                        }
                        let (a, f) = (s as usize, s.fract());
                        let v = j[a] + f * (j[a + 1] - j[a]);
                        Some(if v.is_nan() { f64::INFINITY } else { v + c })
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
    }
    assert!(
        j[20].is_infinite(),
        "the penalty leaks: every start looks infeasible ({})",
        j[20]
    );

    // The level set on the same coarse grid meets the constraint.
    let sol = solve(&problem, grid, target);
    let traj = sol.trajectory(0, 0.5);
    let end = traj.last().unwrap().next;
    assert!(target.violation(end) <= 1e-12, "ends at {end}");
    // On a grid fine enough to resolve the 0.013 moves, it also finds the optimum: three
    // downward corrections cancel ten stages of drift.
    let fine = solve(
        &problem,
        Grid {
            points: 4001,
            ..grid
        },
        target,
    );
    let traj = fine.trajectory(0, 0.5);
    assert!(target.violation(traj.last().unwrap().next) <= 1e-12);
    assert_eq!(traj.iter().map(|d| d.cost).sum::<f64>(), 3.0);
}

/// x' = x − 0.37·h + u·0.74·h (h = grid spacing, u ∈ {0, 1}, cost u) for 1000 stages: the
/// state falls between grid points at every stage and must be pushed up to end at 0.5 or above.
struct OffGrid {
    h: f64,
    successors: Vec<(usize, f64)>,
}

impl Problem for OffGrid {
    fn stages(&self) -> usize {
        1000
    }
    fn modes(&self) -> usize {
        1
    }
    fn controls(&self) -> usize {
        2
    }
    fn successors(&self, _: usize) -> &[(usize, f64)] {
        &self.successors
    }
    fn step(&self, _: usize, _: usize, u: usize, x: f64) -> Option<(f64, f64)> {
        Some((x - 0.37 * self.h + u as f64 * 0.74 * self.h, u as f64))
    }
}

#[test]
fn a_one_sided_target_stays_exact_over_a_thousand_off_grid_stages() {
    let grid = Grid {
        min: 0.4,
        max: 0.6,
        points: 501,
    };
    let h = grid.spacing();
    let problem = OffGrid {
        h,
        successors: vec![(0, 0.0)],
    };
    // "End at least at 0.5": the level set is linear, so interpolating it is exact however the
    // state falls between grid points, and the optimum (push on every other stage, 500 in all)
    // is found.
    let one_sided = Target {
        lo: 0.5,
        hi: f64::INFINITY,
    };
    let sol = solve(&problem, grid, one_sided);
    assert!(sol.level(0, 0, 0.5).unwrap() <= 0.0);
    let traj = sol.trajectory(0, 0.5);
    let end = traj.last().unwrap().next;
    assert!(end >= 0.5 - 1e-12 && end < 0.5 + h, "ends at {end}");
    assert_eq!(traj.iter().map(|d| d.cost).sum::<f64>(), 500.0);
}

#[test]
fn the_ranked_decisions_lead_with_the_one_decide_takes_in_its_order() {
    // The graph of the shortest-path test: from 0 the modes 0 (wait), 1 and 2 compete.
    let mut edges: Vec<Vec<(usize, f64)>> = (0..5).map(|m| vec![(m, 0.0)]).collect();
    for (a, b, c) in [
        (0, 1, 4.0),
        (0, 2, 1.0),
        (2, 1, 2.0),
        (1, 3, 1.0),
        (2, 3, 5.0),
        (3, 4, 3.0),
    ] {
        edges[a].push((b, c));
    }
    let g = Graph {
        edges,
        destination: 4,
    };
    let grid = Grid {
        min: 0.0,
        max: 1.0,
        points: 2,
    };
    let sol = solve(&g, grid, Target { lo: 1.0, hi: 1.0 });
    let ranked = sol.ranked(0, 0, 0.0, 3);
    let best = sol.decide(0, 0, 0.0).unwrap();
    assert_eq!(
        (ranked[0].mode, ranked[0].control),
        (best.mode, best.control)
    );
    // Each by its cost to the end: through 2 (1 + 6), waiting (0 + 7), through 1 (4 + 4).
    let totals: Vec<f64> = ranked
        .iter()
        .map(|d| d.cost + sol.cost_to_go(1, d.mode, d.next).unwrap())
        .collect();
    assert_eq!(totals, [7.0, 7.0, 8.0]);
    assert_eq!(ranked[2].mode, 1);
    assert_eq!(sol.ranked(0, 0, 0.0, 1).len(), 1);
    // The LQ problem: the next best controls around the optimum.
    let lq = Lq {
        controls: (0..=40).map(|k| -1.0 + k as f64 * 0.05).collect(),
        successors: vec![(0, 0.0)],
    };
    let lq_grid = Grid {
        min: -1.5,
        max: 1.5,
        points: 61,
    };
    let sol = solve(
        &lq,
        lq_grid,
        Target {
            lo: -10.0,
            hi: 10.0,
        },
    );
    let ranked = sol.ranked(0, 0, 0.5, 5);
    assert_eq!(ranked.len(), 5);
    assert_eq!(ranked[0].control, sol.decide(0, 0, 0.5).unwrap().control);
    let best = ranked[0].control as i64;
    assert!(
        ranked.iter().all(|d| (d.control as i64 - best).abs() <= 3),
        "{ranked:?}"
    );
}

/// Three gears over 200 stages whose costs change stage by stage: x' = x + (0.01·u − 0.004)·g
/// at cost (1 + k mod 7)·u² / g, switching gear at 0.05.
struct Gears {
    successors: Vec<Vec<(usize, f64)>>,
}

impl Problem for Gears {
    fn stages(&self) -> usize {
        200
    }
    fn modes(&self) -> usize {
        3
    }
    fn controls(&self) -> usize {
        5
    }
    fn successors(&self, m: usize) -> &[(usize, f64)] {
        &self.successors[m]
    }
    fn step(&self, k: usize, m: usize, u: usize, x: f64) -> Option<(f64, f64)> {
        let g = (m + 1) as f64;
        let u = u as f64;
        Some((x + (0.01 * u - 0.004) * g, (1 + k % 7) as f64 * u * u / g))
    }
}

fn gears() -> Gears {
    Gears {
        successors: (0..3)
            .map(|m| {
                (0..3)
                    .map(|n| (n, if n == m { 0.0 } else { 0.05 }))
                    .collect()
            })
            .collect(),
    }
}

#[test]
fn checkpoints_give_the_dense_solution_to_the_bit() {
    let problem = gears();
    let grid = Grid {
        min: 0.0,
        max: 1.0,
        points: 101,
    };
    let target = Target {
        lo: 0.5,
        hi: f64::INFINITY,
    };
    let dense = solve(&problem, grid, target);
    let sparse = solve_within(&problem, grid, target, 0);
    assert_eq!(dense.checkpoint_interval(), 1);
    assert_eq!(sparse.checkpoint_interval(), 15, "⌈√201⌉");
    // Every stage, backwards too, so that segments are recomputed out of order.
    for k in (0..=problem.stages()).rev().chain(0..=problem.stages()) {
        for m in 0..3 {
            for j in 0..grid.points {
                let x = grid.value(j) + 0.3 * grid.spacing();
                let (a, b) = (dense.value(k, m, x), sparse.value(k, m, x));
                assert_eq!(
                    a.map(|(c, l)| (c.to_bits(), l.to_bits())),
                    b.map(|(c, l)| (c.to_bits(), l.to_bits())),
                    "stage {k}, mode {m}, point {j}"
                );
                if k < problem.stages() {
                    assert_eq!(dense.grid_decision(k, m, j), sparse.grid_decision(k, m, j));
                }
            }
        }
    }
    let (a, b) = (dense.trajectory(0, 0.5), sparse.trajectory(0, 0.5));
    assert_eq!(a, b);
    assert_eq!(a.len(), 200);
    assert!(a.last().unwrap().next >= 0.5 - 1e-12);
    assert!(
        a.windows(2).any(|w| w[0].mode != w[1].mode),
        "the plan uses more than one gear"
    );
    assert_eq!(dense.ranked(57, 1, 0.43, 6), sparse.ranked(57, 1, 0.43, 6));
}

#[test]
fn the_decision_runs_hold_every_cell_once() {
    let problem = gears();
    let grid = Grid {
        min: 0.0,
        max: 1.0,
        points: 101,
    };
    let sol = solve(&problem, grid, Target { lo: 0.5, hi: 0.9 });
    let cells = 3 * grid.points;
    let mut runs = 0;
    for k in [0, 99, 199] {
        let mut at = 0;
        for (decision, len) in sol.decision_runs(k) {
            assert!(len > 0, "stage {k}: an empty run at {at}");
            for i in at..at + len {
                assert_eq!(
                    sol.grid_decision(k, i / grid.points, i % grid.points),
                    decision
                );
            }
            at += len;
            runs += 1;
        }
        assert_eq!(at, cells, "stage {k}");
    }
    assert!(
        runs < 3 * cells / 4,
        "{runs} runs over 3 stages of {cells} cells"
    );
    assert!(sol.decision_run_count() >= runs);
}

#[test]
fn the_memory_estimate_grows_with_the_root_of_a_long_route() {
    // FUDS at 1001 points is kept whole: 1370 stages × 13 013 cells × 8 bytes and its runs.
    let fuds = memory_estimate(1369, 13, 1001);
    assert!(fuds > 1370 * 13_013 * 8 && fuds < 160_000_000, "{fuds}");
    // The long haul keeps checkpoints: far below its 8.6 GB of values.
    let haul = memory_estimate(83_042, 13, 1001);
    assert!(haul < 400_000_000, "{haul}");
    let quarter = memory_estimate(83_042 / 4, 13, 1001);
    assert!(
        haul < 4 * quarter,
        "{haul} against {quarter} for a quarter of it"
    );
}
