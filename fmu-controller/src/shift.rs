//! The shift schedule of the 4-speed automatic: ADVISOR's generic speed/load schedule
//! (PTC_CONVAT, evaluated for the 7.3 L), read on the transmission input speed the engine would
//! turn at in each gear, with the pedal as load. Its full-load upshift points are moved from
//! ADVISOR's 278.5 rad/s (2660 rpm, which the engine reaches only above its measured map through
//! the converter's slip) to [`FULL_LOAD_UPSHIFT`] of input speed. The same schedule serves both trucks, as in the
//! paper. Hysteresis comes from the separate up- and downshift lines, a check that an upshift
//! does not land below the downshift line, and a minimum time between shifts.

use lookup::Table1D;
use serde::{Deserialize, Serialize};

/// Input speed of the full-load upshifts [rad/s]: 2350 rpm, so that the engine, turning
/// 3–10 % faster than the turbine through the converter, shifts below the 2700 rpm end of its
/// measured map (docs/assumptions.md).
pub const FULL_LOAD_UPSHIFT: f64 = 2350.0 * std::f64::consts::PI / 30.0;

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

impl Default for ShiftSchedule {
    /// ADVISOR PTC_CONVAT for the 7.3 L map range (data/shift_schedule_advisor_generic.json),
    /// tabulated over load.
    fn default() -> Self {
        let line = |load: &[f64], speed: &[f64]| {
            Table1D::new(load.to_vec(), speed.to_vec()).expect("valid line")
        };
        let up_load = [0.0, 0.3, 1.0];
        ShiftSchedule {
            downshift_speed: line(&[0.0, 0.6, 0.9, 1.0], &[75.394, 83.77, 94.24, 104.71]),
            upshift_speed: [
                line(&up_load, &[129.838, 161.248, FULL_LOAD_UPSHIFT]),
                line(&up_load, &[146.59, 171.718, FULL_LOAD_UPSHIFT]),
                line(&up_load, &[150.778, 171.718, FULL_LOAD_UPSHIFT]),
            ],
            min_interval: 2.0,
        }
    }
}

impl ShiftSchedule {
    /// The same schedule with its full-load upshifts at input speed `speed` [rad/s]; refused
    /// unless every upshift line still rises with load.
    pub fn with_full_load_upshift(&self, speed: f64) -> Result<Self, String> {
        let mut s = self.clone();
        for line in &mut s.upshift_speed {
            let (x, mut y) = (line.x().to_vec(), line.y().to_vec());
            if speed.is_nan() || speed <= y[1] {
                return Err(format!(
                    "upshift_full_load_speed {speed} rad/s must exceed the part-load upshift speed {} rad/s",
                    y[1]
                ));
            }
            y[2] = speed;
            *line = Table1D::new(x, y).map_err(|e| e.to_string())?;
        }
        Ok(s)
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
mod tests {
    use super::*;

    const RATIOS: [f64; 4] = [3.45, 2.24, 1.41, 1.0];

    #[test]
    fn shift_points_follow_the_lines_with_hysteresis() {
        let mut s = Shifter::new(ShiftSchedule::default(), 1);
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
        let mut s = Shifter::new(ShiftSchedule::default(), 1);
        assert_eq!(s.update(10.0, 245.0 / 3.45, &RATIOS, 1.0, 8.0), 1);
        assert_eq!(s.update(11.0, 247.0 / 3.45, &RATIOS, 1.0, 8.0), 2);
        assert_eq!(s.update(20.0, 0.0, &RATIOS, 0.0, 0.1), 1);
    }
}
