//! The designs of a study: each a value for every factor.
//!
//! The Latin hypercube is written here (a dozen lines over `rand`'s seeded ChaCha stream and
//! its shuffle): the crates that offer one (egobox-doe) bring ndarray and linfa for it.

use super::study::{DesignKind, Factor, FactorKind, Study};
use super::units::Units;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;

/// One design's factor values: factor name → value (in the parameter's SI unit).
pub type Values = BTreeMap<String, f64>;

/// One design: its factor values and its units.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub values: Values,
    pub units: Units,
}

/// `designs` crossed with every combination of the study's unit choices (`units`: component →
/// the units to compare), the units varying fastest; `designs` as they are with none.
pub fn with_units(designs: Vec<Values>, units: &BTreeMap<String, Vec<String>>) -> Vec<Point> {
    let combinations = super::units::combinations(units);
    designs
        .into_iter()
        .flat_map(|values| {
            combinations.iter().map(move |units| Point {
                values: values.clone(),
                units: units.clone(),
            })
        })
        .collect()
}

/// The study's designs, in a fixed order (the factorial's last factor varies fastest).
/// Integer parameters take whole values: evenly spaced levels and hypercube samples are
/// rounded, and levels that round alike are one level.
pub fn designs(study: &Study, kinds: &BTreeMap<String, FactorKind>) -> Result<Vec<Values>, String> {
    let integer = |name: &str| kinds.get(name) == Some(&FactorKind::Integer);
    let whole = |name: &str, x: f64| if integer(name) { x.round() } else { x };
    let factors = &study.design.factors;
    if factors.is_empty() {
        // A study of units alone: one design of factor values, the truck's own.
        return Ok(vec![Values::new()]);
    }
    match study.design.kind {
        DesignKind::Factorial => {
            if study.design.samples.is_some() {
                return Err("samples is for a latin-hypercube design; a factorial runs every combination of the levels".into());
            }
            let mut levels = Vec::new();
            for (name, f) in factors {
                let mut v = factorial_levels(name, f)?
                    .into_iter()
                    .map(|x| whole(name, x))
                    .collect::<Vec<_>>();
                v.dedup();
                levels.push((name.clone(), v));
            }
            Ok(product(&levels))
        }
        DesignKind::LatinHypercube => {
            let n = study
                .design
                .samples
                .filter(|&n| n > 0)
                .ok_or("a latin-hypercube design needs samples = N (N ≥ 1)")?;
            let mut ranges = Vec::new();
            for (name, f) in factors {
                match f {
                    Factor::Range {
                        levels: Some(_), ..
                    } => {
                        return Err(format!(
                            "{name}: levels is for a factorial design; a latin hypercube samples from/to"
                        ))
                    }
                    Factor::Levels(_) => {
                        return Err(format!(
                            "{name}: a latin hypercube samples a range: give {{ from = …, to = … }}"
                        ))
                    }
                    Factor::Range { .. } => ranges.push((name.clone(), f.bounds()?)),
                }
            }
            let mut d = latin_hypercube(&ranges, n, study.design.seed);
            for values in &mut d {
                for (name, x) in values.iter_mut() {
                    *x = whole(name, *x);
                }
            }
            Ok(d)
        }
    }
}

/// A factor's levels in a factorial design: as listed, or `levels` evenly spaced ones.
fn factorial_levels(name: &str, f: &Factor) -> Result<Vec<f64>, String> {
    match f {
        Factor::Levels(v) => {
            f.bounds()?;
            Ok(v.clone())
        }
        Factor::Range {
            from,
            to,
            levels: Some(n),
        } if *n >= 1 => Ok(if *n == 1 {
            vec![*from]
        } else {
            (0..*n)
                .map(|i| from + (to - from) * i as f64 / (*n - 1) as f64)
                .collect()
        }),
        Factor::Range { .. } => Err(format!(
            "{name}: a factorial factor needs its levels, as a list or {{ from = …, to = …, levels = N }}"
        )),
    }
}

/// Every combination of the levels, the last factor varying fastest.
fn product(levels: &[(String, Vec<f64>)]) -> Vec<Values> {
    levels
        .iter()
        .fold(vec![Values::new()], |designs, (name, v)| {
            designs
                .iter()
                .flat_map(|d| {
                    v.iter().map(move |&x| {
                        let mut d = d.clone();
                        d.insert(name.clone(), x);
                        d
                    })
                })
                .collect()
        })
}

/// `n` designs over `ranges`: each range cut into `n` equal strata, each stratum of each
/// factor used once, the strata paired at random and a uniform point drawn inside each.
fn latin_hypercube(ranges: &[(String, (f64, f64))], n: usize, seed: u64) -> Vec<Values> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut designs = vec![Values::new(); n];
    for (name, (lo, hi)) in ranges {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(&mut rng);
        for (d, s) in designs.iter_mut().zip(strata) {
            let u: f64 = rng.gen();
            d.insert(name.clone(), lo + (hi - lo) * (s as f64 + u) / n as f64);
        }
    }
    designs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(kind: &str, factors: &str) -> Study {
        toml::from_str(&format!("[design]\n{kind}\n[design.factors]\n{factors}")).unwrap()
    }

    #[test]
    fn a_factorial_is_every_combination_with_the_last_factor_fastest() {
        let s = study(
            "",
            "\"motor.scale\" = [0.5, 1.0]\n\"battery.module_count\" = { from = 15, to = 35, levels = 3 }",
        );
        let kinds = BTreeMap::from([("battery.module_count".to_string(), FactorKind::Integer)]);
        let d = designs(&s, &kinds).unwrap();
        let pairs: Vec<(f64, f64)> = d
            .iter()
            .map(|v| (v["battery.module_count"], v["motor.scale"]))
            .collect();
        assert_eq!(
            pairs,
            [
                (15.0, 0.5),
                (15.0, 1.0),
                (25.0, 0.5),
                (25.0, 1.0),
                (35.0, 0.5),
                (35.0, 1.0)
            ]
        );
    }

    #[test]
    fn units_cross_every_design_varying_fastest() {
        let designs = vec![
            Values::from([("motor.scale".to_string(), 0.5)]),
            Values::from([("motor.scale".to_string(), 1.0)]),
        ];
        let units = BTreeMap::from([(
            "battery".to_string(),
            vec!["battery".to_string(), "li_ion".to_string()],
        )]);
        let points = with_units(designs.clone(), &units);
        let seen: Vec<(f64, &str)> = points
            .iter()
            .map(|p| (p.values["motor.scale"], p.units["battery"].as_str()))
            .collect();
        assert_eq!(
            seen,
            [
                (0.5, "battery"),
                (0.5, "li_ion"),
                (1.0, "battery"),
                (1.0, "li_ion")
            ]
        );
        let alone = with_units(designs, &BTreeMap::new());
        assert!(alone.len() == 2 && alone.iter().all(|p| p.units.is_empty()));
    }

    #[test]
    fn integer_levels_are_whole_and_distinct() {
        let s = study(
            "",
            "\"battery.module_count\" = { from = 20, to = 21, levels = 4 }",
        );
        let kinds = BTreeMap::from([("battery.module_count".to_string(), FactorKind::Integer)]);
        let d = designs(&s, &kinds).unwrap();
        let v: Vec<f64> = d.iter().map(|v| v["battery.module_count"]).collect();
        assert_eq!(v, [20.0, 21.0]);
    }

    #[test]
    fn a_latin_hypercube_samples_every_stratum_of_every_factor_once() {
        let s = study(
            "kind = \"latin-hypercube\"\nsamples = 8\nseed = 3",
            "\"motor.scale\" = { from = 0.5, to = 1.5 }\n\"controller.p_ch\" = { from = 5000, to = 15000 }",
        );
        let d = designs(&s, &BTreeMap::new()).unwrap();
        assert_eq!(d.len(), 8);
        for (name, lo, hi) in [
            ("motor.scale", 0.5, 1.5),
            ("controller.p_ch", 5000.0, 15000.0),
        ] {
            let mut strata: Vec<usize> = d
                .iter()
                .map(|v| ((v[name] - lo) / (hi - lo) * 8.0).floor() as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..8).collect::<Vec<_>>(), "{name}");
        }
        assert_eq!(
            d,
            designs(&s, &BTreeMap::new()).unwrap(),
            "the seed fixes the designs"
        );
        let other = study(
            "kind = \"latin-hypercube\"\nsamples = 8\nseed = 4",
            "\"motor.scale\" = { from = 0.5, to = 1.5 }\n\"controller.p_ch\" = { from = 5000, to = 15000 }",
        );
        assert_ne!(d, designs(&other, &BTreeMap::new()).unwrap());
    }

    #[test]
    fn a_design_refuses_what_belongs_to_the_other_kind() {
        let lhs_levels = study(
            "kind = \"latin-hypercube\"\nsamples = 4",
            "\"motor.scale\" = [0.5, 1.0]",
        );
        assert!(designs(&lhs_levels, &BTreeMap::new())
            .unwrap_err()
            .contains("samples a range"));
        let factorial_range = study("", "\"motor.scale\" = { from = 0.5, to = 1.0 }");
        assert!(designs(&factorial_range, &BTreeMap::new())
            .unwrap_err()
            .contains("levels = N"));
    }
}
