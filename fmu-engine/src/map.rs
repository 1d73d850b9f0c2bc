//! Brake torque per cylinder as a function of (engine speed, fuel per cylinder per cycle),
//! built by inverting a steady-state fuel-rate map T → ṁ at each measured speed.
//!
//! Four-stroke: each cylinder fires once per two revolutions, so at speed ω a cylinder runs
//! ω/(4π) cycles per second and `fuel per cycle = ṁ / (cylinders · ω/(4π))`. Zero fuel gives the
//! closed-throttle (motoring) torque. Where the measured fuel falls while torque rises (the map
//! is not smooth in four places), the fuel sequence is made monotone by pool-adjacent-violators
//! (its least-squares monotone fit) and each pooled block becomes one point at its mean; those
//! points are listed in [`CylinderMap::pooled`].

use lookup::{locate, DataError, DataFile, Table1D, Table2D};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// Cycles per second of one cylinder of a four-stroke engine at `speed` [rad/s].
pub fn cycles_per_second(speed: f64) -> f64 {
    speed.max(0.0) / (4.0 * PI)
}

/// A measured engine map as read: fuel rate over (speed, torque), full-load and closed-throttle
/// torque over speed, for an engine of `cylinders` cylinders.
#[derive(Debug, Clone)]
pub struct MapData {
    pub fuel_rate: Table2D,
    pub wot_torque: Table1D,
    pub closed_throttle_torque: Table1D,
    pub cylinders: u32,
}

impl MapData {
    /// Reads the fuel map (`speed_rad_s`, `torque_Nm`, `fuel_g_s`; g/s is converted to kg/s
    /// here) and the torque curves (`speed_rad_s`, `max_torque_Nm`, `closed_throttle_torque_Nm`).
    pub fn read(fuel_map: &Path, torque_curves: &Path, cylinders: u32) -> Result<Self, DataError> {
        let f = DataFile::read(fuel_map)?;
        let kg_s: Vec<f64> = f.column("fuel_g_s")?.iter().map(|g| g * 1e-3).collect();
        if kg_s.iter().any(|&v| v <= 0.0) {
            return Err(f.table_error("fuel_g_s must be positive"));
        }
        let fuel_rate = Table2D::from_long(f.column("speed_rad_s")?, f.column("torque_Nm")?, &kg_s)
            .map_err(|e| f.table_error(e))?;
        let c = DataFile::read(torque_curves)?;
        let speed = c.column("speed_rad_s")?.to_vec();
        let wot = Table1D::new(speed.clone(), c.column("max_torque_Nm")?.to_vec())
            .map_err(|e| c.table_error(e))?;
        let ct = Table1D::new(speed, c.column("closed_throttle_torque_Nm")?.to_vec())
            .map_err(|e| c.table_error(e))?;
        if ct.y().iter().any(|&t| t > 0.0) || wot.y().iter().any(|&t| t <= 0.0) {
            return Err(c.table_error("need max_torque_Nm > 0 and closed_throttle_torque_Nm <= 0"));
        }
        Ok(MapData {
            fuel_rate,
            wot_torque: wot,
            closed_throttle_torque: ct,
            cylinders,
        })
    }
}

impl MapData {
    /// The map of an engine that burns `k` times the measured fuel for the same torque (an
    /// efficiency 1/k as high): the one knob on the stand-in map's level, for sensitivity and
    /// calibration; the torque curves stay as measured.
    pub fn with_fuel_scale(mut self, k: f64) -> MapData {
        self.fuel_rate = self.fuel_rate.scaled(k);
        self
    }
}

/// One speed of the map: torque per cylinder over fuel per cycle, and its inverse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Row {
    torque_of_fuel: Table1D,
}

/// Brake torque of one cylinder over (speed, fuel per cycle), with the full-load fuel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CylinderMap {
    speeds: Vec<f64>,
    rows: Vec<Row>,
    /// For each pair of adjacent speeds, the union of both rows' fuel breakpoints with both
    /// rows' torques there, `(fuel, torque low row, torque high row)`: between them the
    /// speed-interpolated torque is linear in fuel, so it inverts exactly by bisection.
    merged: Vec<Vec<(f64, f64, f64)>>,
    wot_torque: Table1D,
    friction: Table1D,
    /// (speed [rad/s], torque [N·m, whole engine]) of the map points merged by the monotone fit.
    pooled: Vec<(f64, f64)>,
}

/// Pool-adjacent-violators: the non-decreasing sequence closest to `y` in least squares, as
/// blocks of (start index, length, mean).
fn monotone_blocks(y: &[f64]) -> Vec<(usize, usize, f64)> {
    let mut blocks: Vec<(usize, usize, f64)> = Vec::new();
    for (i, &v) in y.iter().enumerate() {
        blocks.push((i, 1, v));
        while blocks.len() > 1 && blocks[blocks.len() - 2].2 >= blocks[blocks.len() - 1].2 {
            let (_, n2, m2) = blocks.pop().expect("two blocks");
            let last = blocks.last_mut().expect("two blocks");
            last.2 = (last.2 * last.1 as f64 + m2 * n2 as f64) / (last.1 + n2) as f64;
            last.1 += n2;
        }
    }
    blocks
}

/// Torque of the highest map point is extended along the last segment to this multiple, so a
/// full-load curve a little above the map's top torque row stays reachable.
const TOP_EXTENSION: f64 = 1.15;

impl CylinderMap {
    /// The map of the fuel-map and torque-curve files measured on an engine of `cylinders`,
    /// its fuel scaled by `fuel_scale` ([`MapData::with_fuel_scale`]): how the engine FMU builds
    /// its map, so every other model of the same engine (a controller's) is built the same way.
    pub fn read(
        fuel_map: &Path,
        torque_curves: &Path,
        cylinders: u32,
        fuel_scale: f64,
    ) -> Result<Self, String> {
        let data = MapData::read(fuel_map, torque_curves, cylinders)
            .map_err(|e| e.to_string())?
            .with_fuel_scale(fuel_scale);
        CylinderMap::from_data(&data)
    }

    /// Inverts the measured map into torque per cylinder over fuel per cycle.
    pub fn from_data(d: &MapData) -> Result<Self, String> {
        let n = d.cylinders as f64;
        let speeds = d.fuel_rate.x().to_vec();
        let torques = d.fuel_rate.y();
        let mut rows = Vec::new();
        let mut pooled = Vec::new();
        for (i, &w) in speeds.iter().enumerate() {
            let per_cycle = n * cycles_per_second(w);
            let fuel: Vec<f64> = (0..torques.len())
                .map(|j| d.fuel_rate.at(i, j) / per_cycle)
                .collect();
            let mut m = vec![0.0];
            let mut t = vec![d.closed_throttle_torque.eval(w) / n];
            for (start, len, mean) in monotone_blocks(&fuel) {
                let block = &torques[start..start + len];
                if len > 1 {
                    pooled.extend(block.iter().map(|&tq| (w, tq)));
                }
                m.push(mean);
                t.push(block.iter().sum::<f64>() / len as f64 / n);
            }
            let k = m.len() - 1;
            let slope = (t[k] - t[k - 1]) / (m[k] - m[k - 1]);
            let t_top = t[k] * TOP_EXTENSION;
            m.push(m[k] + (t_top - t[k]) / slope);
            t.push(t_top);
            let torque_of_fuel = Table1D::new(m, t)
                .map_err(|e| format!("engine map at {w} rad/s is not invertible: {e}"))?;
            if torque_of_fuel.y().windows(2).any(|p| p[1] <= p[0]) {
                return Err(format!(
                    "engine map at {w} rad/s: torque does not rise with fuel"
                ));
            }
            rows.push(Row { torque_of_fuel });
        }
        let merged = rows
            .windows(2)
            .map(|pair| {
                let mut x: Vec<f64> = pair
                    .iter()
                    .flat_map(|r| r.torque_of_fuel.x().iter().copied())
                    .collect();
                x.sort_by(f64::total_cmp);
                x.dedup();
                x.into_iter()
                    .map(|m| {
                        let (lo, hi) = (&pair[0].torque_of_fuel, &pair[1].torque_of_fuel);
                        (m, lo.eval(m), hi.eval(m))
                    })
                    .collect()
            })
            .collect();
        let per_cyl = |t: &Table1D| t.scaled(1.0 / n);
        Ok(CylinderMap {
            speeds,
            rows,
            merged,
            wot_torque: per_cyl(&d.wot_torque),
            friction: per_cyl(&d.closed_throttle_torque),
            pooled,
        })
    }

    /// The map points merged by the monotone fit, as (speed [rad/s], engine torque [N·m]).
    pub fn pooled(&self) -> &[(f64, f64)] {
        &self.pooled
    }

    /// The measured speeds [rad/s].
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// Brake torque of one cylinder at `speed` [rad/s] with `fuel` per cycle [kg] [N·m].
    pub fn torque(&self, speed: f64, fuel: f64) -> f64 {
        let (i, f) = locate(&self.speeds, speed);
        let a = self.rows[i].torque_of_fuel.eval(fuel);
        let b = self.rows[i + 1].torque_of_fuel.eval(fuel);
        a + f * (b - a)
    }

    /// The fuel per cycle [kg] that gives `torque` per cylinder at `speed`: the exact inverse of
    /// [`Self::torque`], 0 below the motoring torque, the map's top beyond it.
    pub fn fuel_for_torque(&self, speed: f64, torque: f64) -> f64 {
        let (i, f) = locate(&self.speeds, speed);
        let g = |p: &(f64, f64, f64)| p.1 + f * (p.2 - p.1);
        let points = &self.merged[i];
        // The torque rises strictly with fuel, so the first point at or above it bounds it.
        match points.partition_point(|p| g(p) < torque) {
            0 => points[0].0,
            k if k == points.len() => points[k - 1].0,
            k => {
                let (lo, hi) = (&points[k - 1], &points[k]);
                lo.0 + (hi.0 - lo.0) * (torque - g(lo)) / (g(hi) - g(lo))
            }
        }
    }

    /// The full-load (wide-open-throttle) torque of one cylinder over speed [N·m].
    pub fn wot_curve(&self) -> &Table1D {
        &self.wot_torque
    }

    /// Full-load torque of one cylinder at `speed` [N·m].
    pub fn wot_torque(&self, speed: f64) -> f64 {
        self.wot_torque.eval(speed)
    }

    /// Fuel per cycle at full load at `speed` [kg].
    pub fn wot_fuel(&self, speed: f64) -> f64 {
        self.fuel_for_torque(speed, self.wot_torque(speed))
    }

    /// Closed-throttle (motoring) torque of one cylinder at `speed`, ≤ 0 [N·m].
    pub fn friction(&self, speed: f64) -> f64 {
        self.friction.eval(speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    pub(crate) fn v8_data() -> MapData {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        MapData::read(
            &data.join("engine_7p3L_fuel_map.csv"),
            &data.join("engine_7p3L_max_torque.csv"),
            8,
        )
        .unwrap()
    }

    #[test]
    fn a_fuel_scale_burns_that_much_more_for_every_torque_and_leaves_full_load_alone() {
        let (plain, lean) = (
            CylinderMap::from_data(&v8_data()).unwrap(),
            CylinderMap::from_data(&v8_data().with_fuel_scale(1.1)).unwrap(),
        );
        for speed in [90.0, 150.0, 220.0] {
            for torque in [5.0, 20.0, 50.0] {
                assert_relative_eq!(
                    lean.fuel_for_torque(speed, torque),
                    1.1 * plain.fuel_for_torque(speed, torque),
                    max_relative = 1e-12
                );
            }
            assert_eq!(lean.wot_torque(speed), plain.wot_torque(speed));
        }
    }

    #[test]
    fn pav_pools_only_decreasing_pairs() {
        let b = monotone_blocks(&[1.0, 3.0, 2.0, 4.0]);
        assert_eq!(b, vec![(0, 1, 1.0), (1, 2, 2.5), (3, 1, 4.0)]);
    }

    #[test]
    fn the_inverse_reproduces_every_unpooled_map_point() {
        let d = v8_data();
        let map = CylinderMap::from_data(&d).unwrap();
        assert_eq!(
            map.pooled().len(),
            8,
            "four decreasing pairs in the ADVISOR map"
        );
        for (i, &w) in d.fuel_rate.x().iter().enumerate() {
            for (j, &t) in d.fuel_rate.y().iter().enumerate() {
                if map.pooled().contains(&(w, t)) {
                    continue;
                }
                let m = map.fuel_for_torque(w, t / 8.0);
                let rate = 8.0 * m * cycles_per_second(w);
                assert_relative_eq!(rate, d.fuel_rate.at(i, j), max_relative = 1e-9);
                assert_relative_eq!(8.0 * map.torque(w, m), t, max_relative = 1e-9);
            }
        }
    }

    #[test]
    fn zero_fuel_gives_the_motoring_torque_and_inverse_is_exact_between_speeds() {
        let map = CylinderMap::from_data(&v8_data()).unwrap();
        assert_relative_eq!(8.0 * map.torque(73.3, 0.0), -59.1119, max_relative = 1e-9);
        for &(w, t) in &[(90.0, 20.0), (160.0, 70.0), (240.0, 5.0), (280.0, 81.0)] {
            let m = map.fuel_for_torque(w, t);
            assert_relative_eq!(map.torque(w, m), t, max_relative = 1e-12);
        }
        assert_eq!(map.fuel_for_torque(200.0, -50.0), 0.0);
        assert_relative_eq!(
            8.0 * map.torque(178.0, map.wot_fuel(178.0)),
            672.934,
            max_relative = 1e-9
        );
    }
}
