//! The parsers of untrusted input — modelDescription.xml, SSP .ssd, and the data and cycle CSVs —
//! fed mutated copies of the committed seed corpus (tests/fuzz-corpus): each returns a value or
//! an error, never panics, and answers quickly. Bounded: a few thousand cases in all.

use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn corpus(suffix: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fuzz-corpus");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no {suffix} seeds in {}", dir.display());
    files
}

/// One edit of a seed: at a position (a fraction of its length), insert, delete, overwrite or
/// duplicate a few bytes.
#[derive(Debug, Clone)]
enum Edit {
    Insert(f64, Vec<u8>),
    Delete(f64, usize),
    Overwrite(f64, u8),
    Duplicate(f64, usize),
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    // Bytes that matter to XML and CSV, and any byte.
    let byte = prop_oneof![
        prop::sample::select(b"<>/=\"'&;,#.-+eE0123456789 \n\r\t\0".to_vec()),
        any::<u8>()
    ];
    prop_oneof![
        (at.clone(), prop::collection::vec(byte.clone(), 1..6))
            .prop_map(|(a, b)| Edit::Insert(a, b)),
        (at.clone(), 1..40usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (at.clone(), byte).prop_map(|(a, b)| Edit::Overwrite(a, b)),
        (at.clone(), 1..200usize).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        at.prop_map(Edit::Truncate),
    ]
}

fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for e in edits {
        let pos = |f: f64, len: usize| ((f * len as f64) as usize).min(len);
        match e {
            Edit::Insert(f, b) => {
                let p = pos(*f, v.len());
                v.splice(p..p, b.iter().copied());
            }
            Edit::Delete(f, n) => {
                let p = pos(*f, v.len());
                let end = (p + n).min(v.len());
                v.drain(p..end);
            }
            Edit::Overwrite(f, b) => {
                if !v.is_empty() {
                    let p = pos(*f, v.len() - 1);
                    v[p] = *b;
                }
            }
            Edit::Duplicate(f, n) => {
                let p = pos(*f, v.len());
                let end = (p + n).min(v.len());
                let piece = v[p..end].to_vec();
                v.splice(p..p, piece);
            }
            Edit::Truncate(f) => v.truncate(pos(*f, v.len())),
        }
    }
    v
}

fn mutated(suffix: &'static str) -> impl Strategy<Value = (PathBuf, String)> {
    let seeds = corpus(suffix);
    (0..seeds.len(), prop::collection::vec(edit(), 0..6)).prop_map(move |(i, edits)| {
        let (path, seed) = &seeds[i];
        (
            path.clone(),
            String::from_utf8_lossy(&apply(seed, &edits)).into_owned(),
        )
    })
}

fn quickly<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = std::time::Instant::now();
    let out = f();
    let took = start.elapsed();
    assert!(took.as_secs_f64() < 1.0, "{what} took {took:?}");
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn model_descriptions_never_panic((_, text) in mutated(".modelDescription.xml")) {
        if let Ok(md) = quickly("modelDescription.xml", || model_description::ModelDescription::from_xml(&text)) {
            // Whatever parses also writes back and re-reads.
            let xml = md.to_xml().unwrap();
            prop_assert!(model_description::ModelDescription::from_xml(&xml).is_ok());
        }
    }

    #[test]
    fn system_structures_never_panic((path, text) in mutated(".ssd")) {
        if let Ok(ssd) = quickly("ssd", || master::ssp::Ssd::parse(&text, &path)) {
            prop_assert!(master::ssp::Ssd::parse(&ssd.to_xml(), &path).is_ok());
        }
    }

    #[test]
    fn data_tables_never_panic((path, text) in mutated(".csv")) {
        let _ = quickly("csv", || lookup::DataFile::parse(&path, &text));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn drive_cycles_never_panic((_, text) in mutated("cycle_udds_head.csv")) {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("cycle.csv");
        std::fs::write(&file, &text).unwrap();
        if let Ok(c) = quickly("cycle", || fmu_controller::DriveCycle::from_csv(&file, "fuzz")) {
            prop_assert!(c.duration.is_finite() && c.duration >= 0.0);
            prop_assert!(c.speed(0.5 * c.duration).is_finite());
        }
    }
}
