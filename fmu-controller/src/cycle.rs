//! Drive cycles: speed traces interpolated linearly in time (never stepped), and the paper's
//! launch tests, where the driver holds a speed and then full pedal until a target speed.

use crate::route::Route;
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

/// A named drive cycle, the road it runs on, and how long it runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveCycle {
    pub name: String,
    pub schedule: Schedule,
    /// End of the cycle [s].
    pub duration: f64,
    /// The road's elevation over distance; `None` for a level road.
    pub route: Option<Route>,
}

/// The columns a cycle file may have: time, one speed, at most one of the road's grade or
/// elevation, each with its unit and what it is.
pub const COLUMNS: &[(&str, &str)] = &[
    ("time_s", "time from the start [s], from 0, rising strictly"),
    ("speed_m_s", "speed the driver follows [m/s]"),
    (
        "speed_mph",
        "the same in mph, used when speed_m_s is not given",
    ),
    (
        "grade",
        "road grade, rise over run [1], of the second that ends at the sample",
    ),
    ("grade_percent", "the same in percent"),
    ("grade_rad", "the same as an angle [rad]"),
    (
        "elevation_m",
        "road elevation at the sample [m]; the grade follows over the trace's distance",
    ),
];

/// The columns that give the road: one at most.
const GRADE_COLUMNS: &[&str] = &["grade", "grade_percent", "grade_rad", "elevation_m"];

const MPH: f64 = 0.44704;

/// The fastest speed a cycle may ask for [m/s] (180 km/h, 112 mph): above any road truck's,
/// so a larger value is a unit mistake or a corrupt file, not a cycle.
pub const MAX_SPEED: f64 = 50.0;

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
        "hwfet",
        "EPA Highway Fuel Economy Test (765 s, 10.26 mi); not in the paper",
    ),
    (
        "long_haul",
        "FASTSim's long-haul route with grade (83,042 s, 500 mi, -2.3 % to +2.9 %); not in the paper",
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
    /// The cycle's content as a fingerprint (SHA-256 of its schedule, duration and road, not
    /// its name; hex, 16 bytes): what a DP policy names the cycle it was solved for by.
    pub fn fingerprint(&self) -> String {
        use sha2::{Digest, Sha256};
        let bytes = postcard::to_allocvec(&(&self.schedule, self.duration, &self.route))
            .expect("a cycle serializes");
        Sha256::digest(&bytes)[..16]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// A built-in cycle by name (see [`BUILT_IN`]), or a user CSV by path with columns
    /// `time_s` and `speed_m_s` (or `speed_mph`).
    pub fn load(name_or_path: &str, resources: &Path) -> Result<Self, String> {
        if let Some(l) = Launch::builtin(name_or_path) {
            return Ok(DriveCycle {
                name: name_or_path.into(),
                schedule: Schedule::Launch(l),
                duration: l.end,
                route: None,
            });
        }
        match name_or_path {
            "udds" | "fuds" => Self::from_csv(&resources.join("cycle_udds_1hz.csv"), "udds"),
            "udds_hdv" => Self::from_csv(&resources.join("cycle_udds_hdv_1hz.csv"), "udds_hdv"),
            "hwfet" => Self::from_csv(&resources.join("cycle_hwfet_1hz.csv"), "hwfet"),
            "long_haul" => Self::from_csv(
                &resources.join("cycle_long_haul_grade_1hz.csv"),
                "long_haul",
            ),
            path => {
                let p = Path::new(path);
                if !p.is_file() {
                    let names: Vec<&str> = BUILT_IN.iter().map(|b| b.0).collect();
                    return Err(format!(
                        "cycle \"{path}\": no such file, and not a built-in cycle ({}); a cycle file is a CSV with a time_s column and speed_m_s or speed_mph",
                        names.join(", ")
                    ));
                }
                Self::from_csv(p, path)
            }
        }
    }

    /// Reads a speed trace, and the road's grade or elevation if it has one (see
    /// [`COLUMNS`]), and checks it is one a truck can be asked to drive: time starts at 0 s
    /// and rises strictly, speeds are finite, ≥ 0 and ≤ [`MAX_SPEED`], grades within
    /// ±[`crate::route::MAX_GRADE`]. A column it does not know is refused, never ignored. A
    /// refusal names the file, the 1-based line and the column by its header name.
    pub fn from_csv(path: &Path, name: &str) -> Result<Self, String> {
        let err = |e: DataError| format!("cycle: {e}");
        let header = first_header(path)
            .map_err(|e| format!("cycle: {}: cannot read: {e}", path.display()))?;
        check_columns(path, &header)?;
        let mut f = DataFile::read(path).map_err(err)?;
        let time = f.take_column("time_s").map_err(err)?;
        let (column, scale) = if f.has_column("speed_m_s") || !f.has_column("speed_mph") {
            ("speed_m_s", 1.0)
        } else {
            ("speed_mph", MPH)
        };
        let mut speed = f.take_column(column).map_err(err)?;
        speed.iter_mut().for_each(|v| *v *= scale);
        let refuse = |row: usize, column: &str, why: String| err(f.value_error(row, column, why));
        if time[0] != 0.0 {
            return Err(refuse(
                0,
                "time_s",
                format!("the cycle starts at {} s; it must start at 0 s", time[0]),
            ));
        }
        if let Some(k) = (1..time.len()).find(|&k| time[k] <= time[k - 1]) {
            return Err(refuse(
                k,
                "time_s",
                format!(
                    "{} s does not come after {} s: time must rise strictly",
                    time[k],
                    time[k - 1]
                ),
            ));
        }
        let in_unit = |v: f64| {
            if scale == 1.0 {
                format!("{v} m/s")
            } else {
                format!("{} mph = {v:.2} m/s", v / scale)
            }
        };
        if let Some(k) = speed.iter().position(|&v| v < 0.0) {
            return Err(refuse(
                k,
                column,
                format!("negative speed {}", in_unit(speed[k])),
            ));
        }
        if let Some(k) = speed.iter().position(|&v| v > MAX_SPEED) {
            return Err(refuse(
                k,
                column,
                format!(
                    "{} is above {MAX_SPEED} m/s ({:.0} mph), beyond any road truck",
                    in_unit(speed[k]),
                    MAX_SPEED / MPH
                ),
            ));
        }
        let duration = *time.last().expect("at least one row");
        let route = road(&mut f, &time, &speed)?;
        let trace =
            Table1D::new(time, speed).map_err(|e| format!("cycle {}: {e}", path.display()))?;
        Ok(DriveCycle {
            name: name.into(),
            schedule: Schedule::Trace(trace),
            duration,
            route,
        })
    }

    /// Grade angle of the road at `distance` along it [rad], positive uphill; 0 on a level
    /// road.
    pub fn grade_at(&self, distance: f64) -> f64 {
        self.route.as_ref().map_or(0.0, |r| r.grade_at(distance))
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

/// The road of a cycle file `f` whose trace is `speed` over `time`: from its grade or
/// elevation column, `None` without one or when it is level everywhere.
fn road(f: &mut DataFile, time: &[f64], speed: &[f64]) -> Result<Option<Route>, String> {
    let Some(&column) = GRADE_COLUMNS.iter().find(|c| f.has_column(c)) else {
        return Ok(None);
    };
    let mut values = f.take_column(column).map_err(|e| format!("cycle: {e}"))?;
    let distance = Route::trace_distance(time, speed);
    let route = if column == "elevation_m" {
        Route::from_elevation(&distance, &values)
    } else {
        // The grade as an angle, in place: a long route's column is not copied.
        match column {
            "grade_rad" => {}
            "grade_percent" => values.iter_mut().for_each(|g| *g = (*g / 100.0).atan()),
            _ => values.iter_mut().for_each(|g| *g = g.atan()),
        }
        Route::from_grade(&distance, &values)
    };
    let route = route.map_err(|(k, why)| format!("cycle: {}", f.value_error(k, column, why)))?;
    Ok((!route.is_flat()).then_some(route))
}

/// The header of a CSV file: its first line that is not a `#` comment, split at commas.
fn first_header(path: &Path) -> std::io::Result<Vec<String>> {
    use std::io::BufRead;
    let file = std::io::BufReader::new(std::fs::File::open(path)?);
    for line in file.lines() {
        let line = line?;
        if !line.trim_start().starts_with('#') {
            return Ok(line.split(',').map(|c| c.trim().to_owned()).collect());
        }
    }
    Ok(Vec::new())
}

/// Refuses a column a cycle file may not have, or two columns that give the road.
fn check_columns(path: &Path, header: &[String]) -> Result<(), String> {
    let accepted = || {
        COLUMNS
            .iter()
            .map(|(c, what)| format!("{c} ({what})"))
            .collect::<Vec<_>>()
            .join("; ")
    };
    if let Some(c) = header
        .iter()
        .find(|c| !COLUMNS.iter().any(|(known, _)| known == c))
    {
        return Err(format!(
            "cycle: {}: column \"{c}\" is not one a cycle has; the columns are {}",
            path.display(),
            accepted()
        ));
    }
    let given = |set: &[&str]| -> Vec<String> {
        header
            .iter()
            .filter(|c| set.contains(&c.as_str()))
            .cloned()
            .collect()
    };
    let road = given(GRADE_COLUMNS);
    if road.len() > 1 {
        return Err(format!(
            "cycle: {}: columns {} say the same thing; give one",
            path.display(),
            road.join(" and ")
        ));
    }
    Ok(())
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
    fn the_long_haul_route_has_its_published_length_and_net_rise() {
        let c = DriveCycle::load("long_haul", &resources()).unwrap();
        assert_eq!(c.duration, 83042.0);
        let r = c.route.as_ref().expect("a route with grade");
        assert!(
            (r.length() / 1609.344 - 500.0).abs() < 0.1,
            "{} m",
            r.length()
        );
        let (up, down) = r.climb_and_descent();
        assert!((up - down + 26.0).abs() < 1.0, "net rise {} m", up - down);
        assert!(up > 500.0, "a route with hills: {up} m of climb");
    }

    #[test]
    fn every_way_of_giving_the_grade_gives_the_same_road() {
        let dir = tempfile_dir("grades");
        let rows = |f: &dyn Fn(usize) -> String| -> String {
            (0..=60)
                .map(|k| format!("{k},{},{}\n", 10.0, f(k)))
                .collect()
        };
        let write = |name: &str, column: &str, f: &dyn Fn(usize) -> String| {
            let p = dir.join(name);
            std::fs::write(&p, format!("time_s,speed_m_s,{column}\n{}", rows(f))).unwrap();
            DriveCycle::load(p.to_str().unwrap(), &resources()).unwrap()
        };
        let g = |k: usize| -> f64 {
            if (20..40).contains(&k) {
                0.04
            } else {
                0.0
            }
        };
        let cycles = [
            write("a.csv", "grade", &|k| g(k).to_string()),
            write("b.csv", "grade_percent", &|k| (100.0 * g(k)).to_string()),
            write("c.csv", "grade_rad", &|k| g(k).atan().to_string()),
        ];
        // At 10 m/s, sample k ends the stretch from 10(k-1) to 10k m: the climb is 190-390 m.
        for c in &cycles {
            assert!(
                (c.grade_at(195.0) - 0.04f64.atan()).abs() < 1e-12,
                "{}",
                c.name
            );
            assert_eq!(c.grade_at(185.0), 0.0);
            assert_eq!(c.grade_at(395.0), 0.0);
        }
        let rise = 0.04f64.atan().sin() * 200.0;
        let e = write("d.csv", "elevation_m", &|k| {
            (rise * (k.clamp(19, 39) - 19) as f64 / 20.0).to_string()
        });
        assert!((e.grade_at(195.0) - 0.04f64.atan()).abs() < 1e-9);
        let flat = write("e.csv", "grade", &|_| "0".into());
        assert!(flat.route.is_none(), "an all-zero grade is the level road");
        std::fs::remove_dir_all(dir).ok();
    }

    fn tempfile_dir(what: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("hevesim-cycle-{what}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn bad_cycle_files_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("hevesim-cycle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // (file, text, what the refusal must say: the reason, the line, the column).
        let cases = [
            (
                "t1.csv",
                "time_s,speed_m_s\n0,0\n1,x\n",
                "line 3: column \"speed_m_s\": \"x\" is not a number",
            ),
            (
                "t2.csv",
                "time_s,speed_m_s\n0,0\n0,1\n",
                "line 3: column \"time_s\": 0 s does not come after 0 s",
            ),
            (
                "t3.csv",
                "time_s,speed_m_s\n0,0\n1,-2\n",
                "line 3: column \"speed_m_s\": negative speed -2 m/s",
            ),
            (
                "t4.csv",
                "time,speed\n0,0\n1,2\n",
                "column \"time\" is not one a cycle has; the columns are time_s",
            ),
            ("t4b.csv", "speed_m_s\n0\n2\n", "no column \"time_s\""),
            (
                "t5.csv",
                "# a comment\ntime_s,speed_m_s\n5,0\n6,1\n",
                "line 3: column \"time_s\": the cycle starts at 5 s",
            ),
            (
                "t6.csv",
                "time_s,speed_m_s\n0,0\n1,500\n",
                "line 3: column \"speed_m_s\": 500 m/s is above 50 m/s",
            ),
            (
                "t7.csv",
                "time_s,speed_mph\n0,0\n1,20\n2,200\n",
                "line 4: column \"speed_mph\": 200 mph = 89.41 m/s is above 50 m/s",
            ),
            (
                "t8.csv",
                "time_s,speed_m_s\n0,0\n2,1\n1,1\n",
                "line 4: column \"time_s\": 1 s does not come after 2 s",
            ),
            (
                "t9.csv",
                "time_s,speed_m_s\n0,0\n1,inf\n",
                "line 3: column \"speed_m_s\": inf is not finite",
            ),
            (
                "t10.csv",
                "time_s,speed_m_s,timestamp\n0,0,12:00\n1,1,12:01\n",
                "column \"timestamp\" is not one a cycle has; the columns are time_s (",
            ),
            (
                "t11.csv",
                "time_s,speed_m_s,grade\n0,0,0\n1,1,0.02\n2,1,0.35\n",
                "line 4: column \"grade\": a grade of +35.0 % is steeper than ±30 %",
            ),
            (
                "t12.csv",
                "time_s,speed_m_s,grade_percent\n0,0,0\n1,1,-31\n",
                "line 3: column \"grade_percent\": a grade of -31.0 %",
            ),
            (
                "t13.csv",
                "time_s,speed_m_s,grade,elevation_m\n0,0,0,0\n1,1,0,0\n",
                "columns grade and elevation_m say the same thing",
            ),
            (
                "t14.csv",
                "time_s,speed_m_s,elevation_m\n0,0,0\n1,2,0\n2,2,1\n",
                "line 4: column \"elevation_m\": +1.00 m over the 2.00 m of road",
            ),
        ];
        for (file, text, why) in cases {
            let p = dir.join(file);
            std::fs::write(&p, text).unwrap();
            let e = DriveCycle::load(p.to_str().unwrap(), &resources()).unwrap_err();
            assert!(e.contains(why) && e.contains(file), "{e}");
        }
        let e = DriveCycle::load("nowhere", &resources()).unwrap_err();
        assert!(
            e.contains("no such file") && e.contains("udds") && e.contains("time_s"),
            "{e}"
        );
        std::fs::remove_dir_all(dir).ok();
    }
}
