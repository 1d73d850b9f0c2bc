//! Drive cycles: speed traces interpolated linearly in time (never stepped), and the paper's
//! launch tests, where the driver holds a speed and then full pedal until a target speed.

use lookup::{DataError, DataFile, Table1D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A launch test: hold `hold_speed` until `start`, then full pedal until `target` is reached.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Launch {
    /// Speed held before the launch [m/s].
    pub hold_speed: f64,
    /// Time full pedal begins [s].
    pub start: f64,
    /// Speed at which the test ends and the pedal is released [m/s].
    pub target: f64,
    /// End of the run, long enough for the slower truck to reach the target [s].
    pub end: f64,
}

impl Launch {
    /// The paper's launch tests by cycle name: `accel_0_60` (standstill 2 s, then full pedal to
    /// 60 mph) and `accel_30_50` (30 mph for 40 s, then full pedal to 50 mph).
    pub fn builtin(name: &str) -> Option<Launch> {
        match name {
            "accel_0_60" => Some(Launch {
                hold_speed: 0.0,
                start: 2.0,
                target: 60.0 * MPH,
                end: 60.0,
            }),
            "accel_30_50" => Some(Launch {
                hold_speed: 30.0 * MPH,
                start: 40.0,
                target: 50.0 * MPH,
                end: 80.0,
            }),
            _ => None,
        }
    }
}

/// What the driver follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Schedule {
    /// Speed over time [m/s over s].
    Trace(Table1D),
    Launch(Launch),
}

/// A named drive cycle and how long it runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveCycle {
    pub name: String,
    pub schedule: Schedule,
    /// End of the cycle [s].
    pub duration: f64,
}

const MPH: f64 = 0.44704;

/// The built-in cycles: (name, file in resources or launch, description).
pub const BUILT_IN: &[(&str, &str)] = &[
    (
        "udds",
        "EPA Urban Dynamometer Driving Schedule = FUDS, the paper's cycle (1369 s, 7.45 mi)",
    ),
    (
        "udds_hdv",
        "EPA heavy-duty UDDS (1060 s, 5.55 mi); not in the paper",
    ),
    (
        "accel_0_60",
        "0-60 mph launch: standstill for 2 s, then full pedal until 60 mph (60 s)",
    ),
    (
        "accel_30_50",
        "30-50 mph: hold 30 mph for 40 s, then full pedal until 50 mph (80 s)",
    ),
];

impl DriveCycle {
    /// A built-in cycle by name (see [`BUILT_IN`]), or a user CSV by path with columns
    /// `time_s` and `speed_m_s` (or `speed_mph`).
    pub fn load(name_or_path: &str, resources: &Path) -> Result<Self, String> {
        if let Some(l) = Launch::builtin(name_or_path) {
            return Ok(DriveCycle {
                name: name_or_path.into(),
                schedule: Schedule::Launch(l),
                duration: l.end,
            });
        }
        match name_or_path {
            "udds" | "fuds" => Self::from_csv(&resources.join("cycle_udds_1hz.csv"), "udds"),
            "udds_hdv" => Self::from_csv(&resources.join("cycle_udds_hdv_1hz.csv"), "udds_hdv"),
            path => {
                let p = Path::new(path);
                if !p.is_file() {
                    let names: Vec<&str> = BUILT_IN.iter().map(|b| b.0).collect();
                    return Err(format!(
                        "cycle \"{path}\" is neither a built-in ({}) nor a CSV file",
                        names.join(", ")
                    ));
                }
                Self::from_csv(p, path)
            }
        }
    }

    /// Reads a speed trace; time must start at or after 0 and rise strictly, speed be ≥ 0.
    pub fn from_csv(path: &Path, name: &str) -> Result<Self, String> {
        let err = |e: DataError| format!("cycle: {e}");
        let f = DataFile::read(path).map_err(err)?;
        let time = f.column("time_s").map_err(err)?.to_vec();
        let speed: Vec<f64> = match f.column("speed_m_s") {
            Ok(s) => s.to_vec(),
            Err(_) => f
                .column("speed_mph")
                .map_err(err)?
                .iter()
                .map(|v| v * MPH)
                .collect(),
        };
        if time[0] < 0.0 {
            return Err(format!(
                "cycle {}: time starts at {} s, before 0",
                path.display(),
                time[0]
            ));
        }
        if let Some(k) = speed.iter().position(|&v| v < 0.0) {
            return Err(format!(
                "cycle {}: negative speed {} at row {}",
                path.display(),
                speed[k],
                k + 1
            ));
        }
        let duration = *time.last().expect("at least one row");
        let trace =
            Table1D::new(time, speed).map_err(|e| format!("cycle {}: {e}", path.display()))?;
        Ok(DriveCycle {
            name: name.into(),
            schedule: Schedule::Trace(trace),
            duration,
        })
    }

    /// The speed the cycle asks for at time `t` [m/s]; for a launch, the target once started.
    pub fn speed(&self, t: f64) -> f64 {
        match &self.schedule {
            Schedule::Trace(trace) => trace.eval(t),
            Schedule::Launch(l) => {
                if t < l.start {
                    l.hold_speed
                } else {
                    l.target
                }
            }
        }
    }

    /// The launch, if this cycle is one.
    pub fn launch(&self) -> Option<&Launch> {
        match &self.schedule {
            Schedule::Launch(l) => Some(l),
            Schedule::Trace(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resources() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
    }

    #[test]
    fn udds_is_interpolated_and_has_the_published_distance() {
        let c = DriveCycle::load("udds", &resources()).unwrap();
        assert_eq!(c.duration, 1369.0);
        let (a, b) = (c.speed(20.0), c.speed(21.0));
        assert!(
            (c.speed(20.5) - 0.5 * (a + b)).abs() < 1e-12,
            "linear between samples"
        );
        let distance: f64 = (0..13690).map(|k| c.speed(k as f64 * 0.1) * 0.1).sum();
        assert!((distance - 11990.2).abs() < 5.0, "{distance} m");
    }

    #[test]
    fn bad_cycle_files_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("hevesim-cycle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cases = [
            ("t1.csv", "time_s,speed_m_s\n0,0\n1,x\n", "not a number"),
            (
                "t2.csv",
                "time_s,speed_m_s\n0,0\n0,1\n",
                "not strictly increasing",
            ),
            ("t3.csv", "time_s,speed_m_s\n0,0\n1,-2\n", "negative speed"),
            ("t4.csv", "time,speed\n0,0\n1,2\n", "no column \"time_s\""),
        ];
        for (file, text, why) in cases {
            let p = dir.join(file);
            std::fs::write(&p, text).unwrap();
            let e = DriveCycle::load(p.to_str().unwrap(), &resources()).unwrap_err();
            assert!(e.contains(why) && e.contains(file), "{e}");
        }
        let e = DriveCycle::load("nowhere", &resources()).unwrap_err();
        assert!(
            e.contains("neither a built-in") && e.contains("udds"),
            "{e}"
        );
        std::fs::remove_dir_all(dir).ok();
    }
}
