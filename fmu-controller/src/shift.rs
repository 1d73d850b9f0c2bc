//! The shift schedule of the 4-speed automatic: ADVISOR's generic speed/load schedule
//! (PTC_CONVAT), which places every line point at a fixed fraction of the engine map's speed
//! range, evaluated on the truck's own engine map and read on the transmission input speed the
//! engine would turn at in each gear, with the pedal as load. Its full-load upshift points are
//! moved from ADVISOR's 98 % of the range (278.5 rad/s = 2660 rpm for the 7.3 L, which the
//! engine reaches only above its measured map through the converter's slip) to
//! [`FULL_LOAD_UPSHIFT`] of input speed. Both trucks' engines share the 7.3 L map's speeds
//! (700–2700 rpm), so they share one schedule, as in the paper. Hysteresis comes from the
//! separate up- and downshift lines, a check that an upshift does not land below the downshift
//! line, and a minimum time between shifts.

use lookup::Table1D;
use serde::{Deserialize, Serialize};

/// Input speed of the full-load upshifts [rad/s]: 2350 rpm, so that the engine, turning
/// 3–10 % faster than the turbine through the converter, shifts below the 2700 rpm end of its
/// measured map (docs/assumptions.md).
pub const FULL_LOAD_UPSHIFT: f64 = 2350.0 * std::f64::consts::PI / 30.0;

/// Shortest time between two shifts [s] (docs/assumptions.md, shift hysteresis).
pub const MIN_INTERVAL: f64 = 2.0;

/// ADVISOR PTC_CONVAT's downshift line: loads [1] and the speeds' fractions of the engine map's
/// speed range [1], the same for every gear (data/shift_schedule_advisor_generic.json).
const DOWNSHIFT_LOADS: [f64; 4] = [0.0, 0.6, 0.9, 1.0];
const DOWNSHIFT_FRACTIONS: [f64; 4] = [0.01, 0.05, 0.10, 0.15];

/// Its upshift lines from gears 1, 2 and 3: at loads 0 and 0.3 the speeds' fractions of the
/// range; at full load, the full-load upshift speed.
const UPSHIFT_LOADS: [f64; 3] = [0.0, 0.3, 1.0];
const UPSHIFT_FRACTIONS: [[f64; 2]; 3] = [[0.27, 0.42], [0.35, 0.47], [0.37, 0.47]];

/// The schedule's lines over load (0–1) and speed [rad/s].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShiftSchedule {
    /// Downshift when the input speed falls below this line at the present load.
    pub downshift_speed: Table1D,
    /// Upshift from gears 1, 2, 3 when the input speed rises above these lines.
    pub upshift_speed: [Table1D; 3],
    /// Shortest time between two shifts [s].
    pub min_interval: f64,
}

impl ShiftSchedule {
    /// ADVISOR PTC_CONVAT's schedule for an engine whose map spans `map_speeds` (its lowest
    /// and highest speed) [rad/s], as ADVISOR scales it: each point the lowest speed plus its
    /// fraction of the span; the full-load upshifts at input speed `full_load_upshift`
    /// [rad/s]; at least `min_interval` between shifts [s]. Refused unless every upshift line
    /// rises with load.
    pub fn advisor(
        map_speeds: (f64, f64),
        full_load_upshift: f64,
        min_interval: f64,
    ) -> Result<Self, String> {
        let (low, high) = map_speeds;
        if !(low.is_finite() && high > low && high.is_finite()) {
            return Err(format!(
                "the engine map's speeds {low}..{high} rad/s are not a range"
            ));
        }
        let at = |f: f64| low + f * (high - low);
        let line = |load: &[f64], speed: Vec<f64>| {
            Table1D::new(load.to_vec(), speed).map_err(|e| e.to_string())
        };
        let part_load = UPSHIFT_FRACTIONS.iter().map(|f| f[1]).fold(0.0, f64::max);
        if full_load_upshift.is_nan() || full_load_upshift <= at(part_load) {
            return Err(format!(
                "upshift_full_load_speed {full_load_upshift} rad/s must exceed the part-load upshift speed {} rad/s",
                at(part_load)
            ));
        }
        let upshift = |[zero, part]: [f64; 2]| {
            line(&UPSHIFT_LOADS, vec![at(zero), at(part), full_load_upshift])
        };
        Ok(ShiftSchedule {
            downshift_speed: line(&DOWNSHIFT_LOADS, DOWNSHIFT_FRACTIONS.map(at).to_vec())?,
            upshift_speed: [
                upshift(UPSHIFT_FRACTIONS[0])?,
                upshift(UPSHIFT_FRACTIONS[1])?,
                upshift(UPSHIFT_FRACTIONS[2])?,
            ],
            min_interval,
        })
    }
}

/// The schedule's memory: the gear it asks for and when it last shifted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shifter {
    pub schedule: ShiftSchedule,
    gear: u8,
    last_shift: f64,
}

/// Below this vehicle speed the truck starts off in first [m/s].
const LAUNCH_SPEED: f64 = 0.5;

impl Shifter {
    /// Starts in `gear` (1–4).
    pub fn new(schedule: ShiftSchedule, gear: u8) -> Self {
        Shifter {
            schedule,
            gear: gear.clamp(1, 4),
            last_shift: f64::NEG_INFINITY,
        }
    }

    /// The gear the schedule asks for.
    pub fn gear(&self) -> u8 {
        self.gear
    }

    /// The schedule's memory: the gear and the time of the last shift.
    pub(crate) fn memory(&self) -> (u8, f64) {
        (self.gear, self.last_shift)
    }

    /// Whether the memory is one the schedule can step from: a gear of the gearbox (1–4) and a
    /// last shift that is a time or "never" (−∞).
    pub(crate) fn check(&self) -> Result<(), String> {
        if !(1..=4).contains(&self.gear) {
            return Err(format!(
                "the shift schedule's gear {} is not one of 1-4",
                self.gear
            ));
        }
        if self.last_shift.is_nan() || self.last_shift == f64::INFINITY {
            return Err(format!("the last shift's time is {}", self.last_shift));
        }
        Ok(())
    }

    /// Puts back a memory [`Self::memory`] gave.
    pub(crate) fn restore(&mut self, (gear, last_shift): (u8, f64)) {
        self.gear = gear;
        self.last_shift = last_shift;
    }

    /// Updates the gear at time `t` for transmission output speed `output_speed` [rad/s],
    /// gear `ratios`, pedal `load` and vehicle speed [m/s].
    pub fn update(
        &mut self,
        t: f64,
        output_speed: f64,
        ratios: &[f64; 4],
        load: f64,
        vehicle_speed: f64,
    ) -> u8 {
        if vehicle_speed < LAUNCH_SPEED {
            if self.gear != 1 {
                self.gear = 1;
                self.last_shift = t;
            }
            return 1;
        }
        if t - self.last_shift < self.schedule.min_interval {
            return self.gear;
        }
        let load = load.clamp(0.0, 1.0);
        let input = |g: u8| ratios[g as usize - 1] * output_speed;
        let down_line = self.schedule.downshift_speed.eval(load);
        let g = self.gear;
        if g < 4
            && input(g) >= self.schedule.upshift_speed[g as usize - 1].eval(load)
            && input(g + 1) > down_line
        {
            self.gear = g + 1;
            self.last_shift = t;
        } else if g > 1 && input(g) <= down_line {
            self.gear = g - 1;
            self.last_shift = t;
        }
        self.gear
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    const RATIOS: [f64; 4] = [3.45, 2.24, 1.41, 1.0];

    /// The schedule on the 7.3 L map's speeds (700–2700 rpm).
    pub(crate) fn v8() -> ShiftSchedule {
        ShiftSchedule::advisor((73.3, 282.7), FULL_LOAD_UPSHIFT, MIN_INTERVAL).unwrap()
    }

    #[test]
    fn the_lines_are_advisors_fractions_of_the_engines_map_range() {
        // ADVISOR's own numbers for the 7.3 L (data/shift_schedule_advisor_generic.json).
        let s = v8();
        let near = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
        assert!(near(s.downshift_speed.y(), &[75.394, 83.77, 94.24, 104.71]));
        assert!(near(
            s.upshift_speed[0].y(),
            &[129.838, 161.248, FULL_LOAD_UPSHIFT]
        ));
        assert!(near(
            s.upshift_speed[1].y(),
            &[146.59, 171.718, FULL_LOAD_UPSHIFT]
        ));
        assert!(near(
            s.upshift_speed[2].y(),
            &[150.778, 171.718, FULL_LOAD_UPSHIFT]
        ));
        // An engine turning 20 % faster over its map shifts 20 % faster at every point.
        let fast =
            ShiftSchedule::advisor((1.2 * 73.3, 1.2 * 282.7), FULL_LOAD_UPSHIFT, 2.0).unwrap();
        assert!((fast.downshift_speed.eval(0.0) - 1.2 * 75.394).abs() < 1e-9);
        assert!((fast.upshift_speed[0].eval(0.3) - 1.2 * 161.248).abs() < 1e-9);
        // Refused: a full-load upshift below the part-load one, a map without a range.
        assert!(ShiftSchedule::advisor((73.3, 282.7), 150.0, 2.0).is_err());
        assert!(ShiftSchedule::advisor((282.7, 73.3), FULL_LOAD_UPSHIFT, 2.0).is_err());
    }

    #[test]
    fn shift_points_follow_the_lines_with_hysteresis() {
        let mut s = Shifter::new(v8(), 1);
        // Light load (0.3): first to second at 161.2 rad/s input, i.e. output 161.2/3.45.
        assert_eq!(s.update(10.0, 161.0 / 3.45, &RATIOS, 0.3, 5.0), 1);
        assert_eq!(s.update(11.0, 161.3 / 3.45, &RATIOS, 0.3, 5.0), 2);
        // Right after the upshift the input is 104.8 rad/s: above the downshift line, and the
        // minimum interval holds the gear anyway.
        assert_eq!(s.update(11.5, 70.0 / 2.24, &RATIOS, 0.3, 5.0), 2);
        // Downshift at load 0.3 below 79.6 rad/s input, once the interval has passed.
        assert_eq!(s.update(14.0, 80.0 / 2.24, &RATIOS, 0.3, 5.0), 2);
        assert_eq!(s.update(14.1, 79.0 / 2.24, &RATIOS, 0.3, 5.0), 1);
    }

    #[test]
    fn full_load_holds_the_gear_to_high_speed_and_standstill_is_first() {
        let mut s = Shifter::new(v8(), 1);
        assert_eq!(s.update(10.0, 245.0 / 3.45, &RATIOS, 1.0, 8.0), 1);
        assert_eq!(s.update(11.0, 247.0 / 3.45, &RATIOS, 1.0, 8.0), 2);
        assert_eq!(s.update(20.0, 0.0, &RATIOS, 0.0, 0.1), 1);
    }
}
