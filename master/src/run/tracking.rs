//! What a run tracks step by step besides the energy flows: how well the truck follows its
//! cycle, where full pedal fell short, the shifts, engagements and engine starts, the time the
//! engine runs and the time in each gear, the engine's time above its governed speed (its
//! map's end) and above its high idle, and a launch's time to its target speed.

use super::probes::TruckProbes;
use super::summary::Shortfall;
use crate::units::MPH;
use cosim::simulate::Simulation;

/// The run's tracking so far.
pub(super) struct Tracking {
    /// Largest speed error, and the largest where full pedal was enough [m/s].
    pub(super) max_err: f64,
    pub(super) max_tracked: f64,
    /// Integral of the squared speed error [m²/s].
    pub(super) sq_err: f64,
    shortfall: Option<Shortfall>,
    saturated_time: f64,
    /// Gear-to-gear shifts (the engaged gear changing from one gear to another), engagements
    /// from neutral, and engine starts (the controller's engine-on command rising).
    pub(super) shifts: u32,
    pub(super) engagements: u32,
    pub(super) starts: u32,
    gear: f64,
    engine_on: f64,
    /// Time with the engine commanded on, and in each engaged gear (0: neutral) [s].
    pub(super) engine_on_time: f64,
    pub(super) gear_time: [f64; 5],
    /// The engine's governed and high-idle speeds, as the run sets them [rad/s], and the time
    /// above each [s] (none for an engine unit that declares no such speed).
    pub(super) engine_limits: [Option<(f64, f64)>; 2],
    launch: Option<fmu_controller::Launch>,
    pub(super) launch_time: Option<f64>,
}

impl Tracking {
    /// Tracking from the initialized `sim`, over a `launch` cycle or another.
    pub(super) fn new(
        sim: &Simulation,
        p: &TruckProbes,
        launch: Option<fmu_controller::Launch>,
    ) -> Tracking {
        Tracking {
            max_err: 0.0,
            max_tracked: 0.0,
            sq_err: 0.0,
            shortfall: None,
            saturated_time: 0.0,
            shifts: 0,
            engagements: 0,
            starts: 0,
            gear: sim.value(p.gear),
            engine_on: sim.value(p.engine_on),
            engine_on_time: 0.0,
            gear_time: [0.0; 5],
            engine_limits: p
                .engine_limits
                .map(|l| l.map(|probe| (sim.value(probe), 0.0))),
            launch,
            launch_time: None,
        }
    }

    /// Takes the communication point `sim` has just reached, a `step` [s] after the last, where
    /// the cycle asks `cycle_speed` [m/s].
    pub(super) fn observe(
        &mut self,
        sim: &Simulation,
        p: &TruckProbes,
        cycle_speed: f64,
        step: f64,
    ) {
        let err = (cycle_speed - sim.value(p.speed)).abs();
        self.max_err = self.max_err.max(err);
        if sim.value(p.saturated) == 0.0 {
            self.max_tracked = self.max_tracked.max(err);
        } else if self.launch.is_none() {
            // A launch asks full pedal by design: nothing falls short of it.
            self.saturated_time += step;
            if self.shortfall.is_none_or(|f| err > f.mph * MPH) {
                self.shortfall = Some(Shortfall {
                    mph: err / MPH,
                    time_s: sim.time,
                    cycle_speed_mph: cycle_speed / MPH,
                    full_pedal_seconds: 0.0,
                });
            }
        }
        self.sq_err += err * err * step;
        let g = sim.value(p.gear);
        if g != self.gear && g != 0.0 {
            if self.gear == 0.0 {
                self.engagements += 1;
            } else {
                self.shifts += 1;
            }
        }
        self.gear = g;
        self.gear_time[(g.clamp(0.0, 4.0) as usize).min(4)] += step;
        let on = sim.value(p.engine_on);
        if on > self.engine_on {
            self.starts += 1;
        }
        if on > 0.0 {
            self.engine_on_time += step;
        }
        self.engine_on = on;
        let engine_speed = sim.value(p.engine_speed);
        for (limit, above) in self.engine_limits.iter_mut().flatten() {
            if engine_speed > *limit {
                *above += step;
            }
        }
        if let Some(l) = self.launch.filter(|_| self.launch_time.is_none()) {
            if sim.time > l.start && sim.value(p.speed) >= l.target {
                self.launch_time = Some(sim.time - l.start);
            }
        }
    }

    /// Where full pedal fell short at worst, with the time spent at full pedal short of the
    /// cycle (none if full pedal always sufficed).
    pub(super) fn shortfall(&self) -> Option<Shortfall> {
        self.shortfall.map(|f| Shortfall {
            full_pedal_seconds: self.saturated_time,
            ..f
        })
    }
}
