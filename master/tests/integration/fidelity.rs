//! The fidelity check's books: the simplified model's stages booked as the truck's audit books a
//! run, and the check's targets.

use crate::common::fmu_dir;

use master::optimal::{ledger, rule_based, solve, HybridDp, HybridModel};
use master::run::ledger::{EnergyTerms, Ledger};
use master::studies::fidelity::{Pair, CAUSAL_TOLERANCE};
use master::units::FUEL_LHV;

#[test]
fn the_models_books_close_and_hold_what_its_runs_found() {
    let dir = fmu_dir();
    let model = HybridModel::load(&dir).unwrap();
    let cycle = master::truck::load_cycle(&dir, "udds").unwrap();
    let problem = HybridDp::for_cycle(&model, &cycle, 401, 21);
    let rules = rule_based(&problem, &model, 0.6);
    let (plan, planned) = solve(&problem, 0.6, None).unwrap();
    let decisions: Vec<(usize, usize)> = planned.iter().map(|p| (p.mode, p.torque_level)).collect();
    for (name, decisions, fuel, soc_end) in [
        ("rules", &rules.decisions, rules.fuel_kg, rules.soc_end),
        ("DP", &decisions, plan.fuel_kg, plan.soc_end),
    ] {
        let (books, stages) = ledger(&problem, &model, &cycle, decisions, 0.6).unwrap();
        assert_eq!(stages.len(), decisions.len());
        // The same fuel and the same end SOC as the run that made the decisions.
        assert!(
            (books.fuel_kg - fuel).abs() < 1e-12,
            "{name}: {} vs {fuel}",
            books.fuel_kg
        );
        assert!(
            (books.soc_end - soc_end).abs() < 1e-12,
            "{name}: {}",
            books.soc_end
        );
        let e = &books.energy;
        assert!((e.fuel - fuel * FUEL_LHV).abs() < 1e-3);
        // Every joule accounted for within 0.1 % of the fuel's, and the road's terms the
        // cycle's own whatever the strategy.
        assert!(
            e.residual().abs() < 1e-3 * e.fuel,
            "{name}: residual {} J",
            e.residual()
        );
        assert!(
            e.aero > 5.0e6 && e.rolling > 7.0e6 && e.brakes > 1.0e6,
            "{name}: {e:?}"
        );
        assert!(books.engine_on_seconds > 0.0 && books.gear_seconds.iter().sum::<f64>() > 1368.0);
        assert_eq!(books.engagements, books.engine_starts);
    }
}

#[test]
fn a_pair_says_what_misses_its_target() {
    let model = Ledger {
        fuel_kg: 2.0,
        soc_end: 0.59,
        shifts: 30,
        engine_starts: 60,
        energy: EnergyTerms::default(),
        ..Ledger::default()
    };
    let truck = Ledger {
        fuel_kg: 2.015,
        soc_end: 0.597,
        shifts: 34,
        engine_starts: 80,
        ..model.clone()
    };
    let pair = Pair {
        name: "rule-based",
        model,
        truck,
        tolerance: CAUSAL_TOLERANCE,
        model_stages: Vec::new(),
        truck_stages: Vec::new(),
    };
    let misses = pair.misses();
    assert_eq!(misses.len(), 2, "{misses:?}");
    assert!(misses[0].starts_with("end SOC +0.0070"), "{misses:?}");
    assert!(misses[1].starts_with("engine starts +33 %"), "{misses:?}");
}
