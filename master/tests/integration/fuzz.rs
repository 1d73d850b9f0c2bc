//! The parsers of untrusted input — modelDescription.xml, SSP .ssd, the data and cycle CSVs and
//! DP policy files — fed mutated copies of the committed seed corpus (tests/fuzz-corpus, and a
//! policy made here): each returns a value or an error, never panics, answers within a second
//! and allocates at most 1 MiB plus 256 bytes per input byte. Bounded: a few thousand cases.

use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// The system allocator, counting each thread's live bytes and their peak, so a parser that
/// believes a length field and reserves gigabytes fails here instead of in a user's process.
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn track(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

// SAFETY: every call forwards to the system allocator unchanged; only counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            track(layout.size() as isize);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            track(layout.size() as isize);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        track(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            track(new_size as isize - layout.size() as isize);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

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

/// Runs a parser on `len` bytes of input: it must answer within a second and allocate at most
/// 1 MiB + 256 bytes per input byte at its peak.
fn bounded<T>(what: &str, len: usize, f: impl FnOnce() -> T) -> T {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let start = std::time::Instant::now();
    let out = f();
    let took = start.elapsed();
    let peak = PEAK.with(Cell::get) - base;
    assert!(took.as_secs_f64() < 1.0, "{what} took {took:?}");
    let limit = (1 << 20) + 256 * len as isize;
    assert!(
        peak <= limit,
        "{what} of {len} bytes allocated {peak} bytes at its peak"
    );
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn model_descriptions_never_panic((_, text) in mutated(".modelDescription.xml")) {
        if let Ok(md) = bounded("modelDescription.xml", text.len(), || model_description::ModelDescription::from_xml(&text)) {
            // Whatever parses also writes back and re-reads.
            let xml = md.to_xml().unwrap();
            prop_assert!(model_description::ModelDescription::from_xml(&xml).is_ok());
        }
    }

    #[test]
    fn system_structures_never_panic((path, text) in mutated(".ssd")) {
        if let Ok(ssd) = bounded("ssd", text.len(), || cosim::ssp::Ssd::parse(&text, &path)) {
            prop_assert!(cosim::ssp::Ssd::parse(&ssd.to_xml(), &path).is_ok());
        }
    }

    #[test]
    fn data_tables_never_panic((path, text) in mutated(".csv")) {
        let _ = bounded("csv", text.len(), || lookup::DataFile::parse(&path, &text));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn drive_cycles_never_panic((_, text) in mutated("cycle_udds_head.csv")) {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("cycle.csv");
        std::fs::write(&file, &text).unwrap();
        if let Ok(c) = bounded("cycle", text.len(), || fmu_controller::DriveCycle::from_csv(&file, "fuzz")) {
            prop_assert!(c.duration.is_finite() && c.duration >= 0.0);
            prop_assert!(c.speed(0.5 * c.duration).is_finite());
        }
    }
}

/// A small policy as `hevesim dp` writes it: 3 stages, 4 SOC points.
fn policy_bytes() -> Vec<u8> {
    let (stages, soc_points) = (3, 4);
    let n = stages * 5 * soc_points;
    fmu_controller::DpPolicy {
        provenance: Default::default(),
        dt: 1.0,
        soc_min: 0.4,
        soc_max: 0.8,
        soc_points,
        stages,
        torque_levels: (0..7).map(|u| u as f32 * 40.0).collect(),
        mode_gears: vec![0, 1, 2, 3, 4],
        decision: (0..n).map(|i| (i % 5 * 7 + i % 7) as u16).collect(),
        planned_soc: vec![0.6, 0.59, 0.6, 0.61],
        planned: vec![7, 8, 0],
    }
    .to_bytes()
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn policy_files_never_panic(edits in prop::collection::vec(edit(), 0..4)) {
        let bytes = apply(&policy_bytes(), &edits);
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("policy.bin");
        std::fs::write(&file, &bytes).unwrap();
        if let Ok(p) = bounded("policy", bytes.len(), || fmu_controller::DpPolicy::read(&file)) {
            for t in [0.0, 1.5, 1e9, f64::NAN] {
                let k = p.stage(t);
                prop_assert!(p.planned_soc(k).is_finite());
                let planned = p.planned_command(k);
                prop_assert!(planned.engine_torque.is_none_or(f64::is_finite) && planned.gear <= 4);
                for soc in [0.0, 0.6, 2.0, f64::NAN] {
                    let c = p.command(k, 2, soc);
                    prop_assert!(c.engine_torque.is_none_or(f64::is_finite) && c.gear <= 4);
                }
            }
        }
    }
}
