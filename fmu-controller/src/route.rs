//! The road under a drive cycle: its elevation over the distance the trace covers. A cycle
//! file gives grade or elevation per second of the trace; the truck meets a hill where the hill
//! is, so the route is kept over distance, and the controller gives the vehicle the grade at
//! the distance the truck has travelled, not at the trace's time.
//!
//! The elevation is piecewise linear between the trace's points at distinct distances (the
//! trace's distance: its speed integrated by the trapezoid rule, exact for a trace linear in
//! time), so the grade is constant over each stretch and the grade work between two distances
//! is exactly m·g times their difference in elevation. A `grade` sample at second k is the
//! grade of the stretch that ends there (FASTSim's convention, whose long-haul route this
//! project ships); where the trace stands still its samples fall on one point of the road and
//! the last one counts.

use serde::{Deserialize, Serialize};

/// The steepest grade a route may have, rise over run [1]: a 30 % road is steeper than any
/// public road a truck drives, so a larger value is a unit mistake (percent given as a
/// fraction, degrees as radians) or a corrupt file.
pub const MAX_GRADE: f64 = 0.30;

/// Elevation over distance along the road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Route {
    /// Distance along the road at each breakpoint, strictly rising, from 0 [m].
    distance: Vec<f64>,
    /// Elevation at each breakpoint, relative to the start [m].
    elevation: Vec<f64>,
}

/// Why a grade sample is refused: the 0-based sample and the reason.
pub type Refusal = (usize, String);

impl Route {
    /// The trace's distance at each of its points [m]: its speed integrated by the
    /// trapezoid rule over `time`.
    pub fn trace_distance(time: &[f64], speed: &[f64]) -> Vec<f64> {
        let mut s = Vec::with_capacity(time.len());
        let mut total = 0.0;
        for k in 0..time.len() {
            if k > 0 {
                total += 0.5 * (speed[k] + speed[k - 1]) * (time[k] - time[k - 1]);
            }
            s.push(total);
        }
        s
    }

    /// The route of a trace at distances `distance` whose sample k gives the grade angle
    /// `angle[k]` [rad] of the stretch ending at that sample.
    pub fn from_grade(distance: &[f64], angle: &[f64]) -> Result<Route, Refusal> {
        if let Some(k) = angle.iter().position(|a| a.tan().abs() > MAX_GRADE) {
            return Err((k, steeper(angle[k].tan())));
        }
        let mut route = Route::start();
        route.distance.reserve_exact(distance.len());
        route.elevation.reserve_exact(distance.len());
        for k in 1..distance.len() {
            let run = distance[k] - route.end();
            if run > 0.0 {
                let h = route.top() + angle[k].sin() * run;
                route.push(distance[k], h);
            }
        }
        Ok(route)
    }

    /// The route of a trace at distances `distance` with elevation `elevation[k]` [m] at
    /// sample k.
    pub fn from_elevation(distance: &[f64], elevation: &[f64]) -> Result<Route, Refusal> {
        // (distance, elevation, sample) of each point of the road; where the trace stands
        // still, the last sample there counts.
        let mut points: Vec<(f64, f64, usize)> = Vec::with_capacity(distance.len());
        for (k, (&s, &h)) in distance.iter().zip(elevation).enumerate() {
            match points.last_mut() {
                Some(p) if s <= p.0 => *p = (p.0, h, k),
                _ => points.push((s, h, k)),
            }
        }
        for w in points.windows(2) {
            let (run, rise) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let sin = rise / run;
            let tan = sin / (1.0 - sin * sin).max(0.0).sqrt();
            if tan.abs() > MAX_GRADE {
                return Err((
                    w[1].2,
                    format!(
                        "{rise:+.2} m over the {run:.2} m of road since the sample before: {}",
                        steeper(tan)
                    ),
                ));
            }
        }
        let base = points[0].1;
        Ok(Route {
            distance: points.iter().map(|p| p.0).collect(),
            elevation: points.iter().map(|p| p.1 - base).collect(),
        })
    }

    fn start() -> Route {
        Route {
            distance: vec![0.0],
            elevation: vec![0.0],
        }
    }

    fn end(&self) -> f64 {
        *self.distance.last().expect("a route has its start")
    }

    fn top(&self) -> f64 {
        *self.elevation.last().expect("a route has its start")
    }

    fn push(&mut self, s: f64, h: f64) {
        self.distance.push(s);
        self.elevation.push(h);
    }

    /// Whether the road is level everywhere.
    pub fn is_flat(&self) -> bool {
        self.elevation.iter().all(|&h| h == 0.0)
    }

    /// The stretch holding distance `s`: the one ahead at a breakpoint, the first before the
    /// start and the last past the end (the road goes on as it was).
    fn stretch(&self, s: f64) -> usize {
        let n = self.distance.len();
        if n < 2 {
            return 0;
        }
        self.distance[1..n - 1].partition_point(|&d| d <= s)
    }

    /// Sine of the grade of stretch `j` [1].
    fn slope(&self, j: usize) -> f64 {
        (self.elevation[j + 1] - self.elevation[j]) / (self.distance[j + 1] - self.distance[j])
    }

    /// Sine of the grade angle at distance `s` [1], positive uphill.
    pub fn sin_grade_at(&self, s: f64) -> f64 {
        if self.distance.len() < 2 {
            return 0.0;
        }
        self.slope(self.stretch(s))
    }

    /// Grade angle at distance `s` [rad], positive uphill.
    pub fn grade_at(&self, s: f64) -> f64 {
        self.sin_grade_at(s).asin()
    }

    /// Elevation at distance `s` relative to the start [m].
    pub fn elevation_at(&self, s: f64) -> f64 {
        if self.distance.len() < 2 {
            return 0.0;
        }
        let j = self.stretch(s);
        self.elevation[j] + self.slope(j) * (s - self.distance[j])
    }

    /// Mean sine of the grade between distances `s0` and `s1` [1]: the rise over the road
    /// between them, so m·g times it times the distance is the grade work there exactly; the
    /// grade at `s0` when the two are one point.
    pub fn mean_sin_grade(&self, s0: f64, s1: f64) -> f64 {
        if s1 > s0 {
            (self.elevation_at(s1) - self.elevation_at(s0)) / (s1 - s0)
        } else {
            self.sin_grade_at(s0)
        }
    }

    /// Total climb and total descent over the route, both ≥ 0 [m].
    pub fn climb_and_descent(&self) -> (f64, f64) {
        self.elevation
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold((0.0, 0.0), |(up, down), d| {
                (up + d.max(0.0), down + (-d).max(0.0))
            })
    }

    /// Length of the road the route describes [m].
    pub fn length(&self) -> f64 {
        self.end()
    }
}

fn steeper(tan: f64) -> String {
    format!(
        "a grade of {:+.1} % is steeper than ±{:.0} %, beyond any road a truck drives (a percentage given as a fraction?)",
        100.0 * tan,
        100.0 * MAX_GRADE
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0 → 10 m/s over 10 s, then 10 m/s for 90 s: 50 m, then 900 m.
    fn trace() -> (Vec<f64>, Vec<f64>) {
        let time: Vec<f64> = (0..=100).map(f64::from).collect();
        let speed = time.iter().map(|&t| t.min(10.0)).collect();
        (time, speed)
    }

    #[test]
    fn the_trace_distance_is_the_trapezoid_of_its_speed() {
        let (time, speed) = trace();
        let s = Route::trace_distance(&time, &speed);
        assert_eq!(s[10], 50.0);
        assert_eq!(s[100], 950.0);
    }

    #[test]
    fn a_constant_grade_rises_by_its_sine_over_the_road() {
        let (time, speed) = trace();
        let s = Route::trace_distance(&time, &speed);
        let angle = vec![0.03f64.atan(); s.len()];
        let r = Route::from_grade(&s, &angle).unwrap();
        let sin = 0.03f64.atan().sin();
        assert!((r.elevation_at(950.0) - sin * 950.0).abs() < 1e-9);
        assert!((r.grade_at(500.0) - 0.03f64.atan()).abs() < 1e-12);
        assert!((r.mean_sin_grade(100.0, 300.0) - sin).abs() < 1e-12);
        let (up, down) = r.climb_and_descent();
        assert!((up - sin * 950.0).abs() < 1e-9 && down == 0.0);
    }

    #[test]
    fn a_grade_sample_is_the_grade_of_the_stretch_that_ends_there() {
        // Standing for 3 s at the start (samples 0-3 stand on one point), then 2 m/s: the
        // stretches end at 1, 3, 5 and 7 m, with the grades of samples 4, 5, 6 and 7.
        let time: Vec<f64> = (0..8).map(f64::from).collect();
        let speed = vec![0.0, 0.0, 0.0, 0.0, 2.0, 2.0, 2.0, 2.0];
        let s = Route::trace_distance(&time, &speed);
        assert_eq!(s, [0.0, 0.0, 0.0, 0.0, 1.0, 3.0, 5.0, 7.0]);
        let grade = [0.25, 0.25, 0.25, 0.25, 0.1, 0.1, -0.2, 0.0];
        let angle: Vec<f64> = grade.iter().map(|g: &f64| g.atan()).collect();
        let r = Route::from_grade(&s, &angle).unwrap();
        assert!(
            (r.grade_at(0.0) - 0.1f64.atan()).abs() < 1e-12,
            "the first stretch"
        );
        assert!((r.grade_at(2.0) - 0.1f64.atan()).abs() < 1e-12);
        assert!(
            (r.grade_at(3.0) + 0.2f64.atan()).abs() < 1e-12,
            "at a breakpoint: ahead"
        );
        assert_eq!(r.grade_at(6.0), 0.0);
        assert_eq!(
            r.grade_at(1e6),
            0.0,
            "past the end the road goes on as it was"
        );
    }

    #[test]
    fn an_elevation_profile_is_followed_over_distance_and_nets_to_zero_back_at_the_start() {
        let (time, speed) = trace();
        let s = Route::trace_distance(&time, &speed);
        // Up 50 m over the road from 150 m to 550 m, down again to 950 m.
        let h: Vec<f64> = s
            .iter()
            .map(|&d| {
                if d <= 150.0 {
                    0.0
                } else if d <= 550.0 {
                    50.0 * (d - 150.0) / 400.0
                } else {
                    50.0 * (950.0 - d) / 400.0
                }
            })
            .collect();
        let r = Route::from_elevation(&s, &h).unwrap();
        assert!((r.elevation_at(550.0) - 50.0).abs() < 1e-9);
        assert!((r.sin_grade_at(300.0) - 0.125).abs() < 1e-12);
        assert!((r.mean_sin_grade(150.0, 550.0) - 0.125).abs() < 1e-12);
        let (up, down) = r.climb_and_descent();
        assert!((up - 50.0).abs() < 1e-9 && (down - 50.0).abs() < 1e-9);
    }

    #[test]
    fn a_grade_beyond_thirty_percent_is_refused_at_its_sample() {
        let (time, speed) = trace();
        let s = Route::trace_distance(&time, &speed);
        let mut angle = vec![0.0; s.len()];
        angle[42] = 0.31f64.atan();
        let (k, why) = Route::from_grade(&s, &angle).unwrap_err();
        assert_eq!(k, 42);
        assert!(why.contains("+31.0 %") && why.contains("30 %"), "{why}");
        let mut h = vec![0.0; s.len()];
        h[60] = 4.0;
        let (k, why) = Route::from_elevation(&s, &h).unwrap_err();
        assert_eq!(k, 60, "4 m in 10 m of road: {why}");
        assert!(why.contains("+4.00 m over the 10.00 m"), "{why}");
    }
}
