use super::shifts::SYNC_SLIP;
use super::*;
use approx::assert_relative_eq;
use std::path::Path;

pub(crate) fn converter() -> TorqueConverter {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    TorqueConverter::read(
        &data.join("torque_converter_medium_duty.csv"),
        &data.join("torque_converter_medium_duty_coast.csv"),
        1.0,
    )
    .unwrap()
}

fn settle(d: &mut Driveline, u: &DrivelineInputs, seconds: f64) {
    for _ in 0..(seconds / 0.01) as usize {
        d.step(u, 0.01).unwrap();
    }
}

#[test]
fn stall_torque_ratio_and_capacity() {
    let tc = converter();
    assert_relative_eq!(tc.stall_k(), 7.2811, max_relative = 1e-9);
    assert_relative_eq!(tc.stall_torque_ratio(), 1.96);
    let (tp, tt) = tc.torques(200.0, 0.0);
    assert_relative_eq!(tp, (200.0 / tc.stall_k()).powi(2), max_relative = 1e-12);
    assert_relative_eq!(tt, 1.96 * tp, max_relative = 1e-12);
    assert_eq!(
        tc.torques(150.0, 150.0),
        (0.0, 0.0),
        "no torque at coupling"
    );
    let (coast_p, coast_t) = tc.torques(150.0, 160.0);
    assert!(
        coast_p < 0.0 && coast_t < coast_p,
        "coast: the turbine drives the pump"
    );
    let mut d = Driveline::new(DrivelineParams::default(), converter(), 0.0, 1).unwrap();
    let u = DrivelineInputs {
        engine_speed: 200.0,
        wheel_speed: 0.0,
        gear_command: 1,
        ..Default::default()
    };
    settle(&mut d, &u, 2.0);
    let f = d.flows(&u);
    assert_relative_eq!(f.pump_torque, tp, max_relative = 1e-9);
    let expected = 1.96 * tp * 3.45 * 0.9893 * 3.21 * 0.96;
    assert_relative_eq!(f.axle_torque, expected, max_relative = 1e-4);
}

#[test]
fn steady_power_balance_in_every_gear_to_a_tenth_of_a_percent() {
    for gear in 1..=4u8 {
        for motor_torque in [0.0, 80.0, -60.0] {
            let p = DrivelineParams::default();
            let i = p.gearbox.ratio(gear) * p.differential_ratio;
            let engine_speed = 200.0;
            let wheel_speed = 0.8 * engine_speed / i;
            let mut d = Driveline::new(p, converter(), wheel_speed, gear).unwrap();
            let u = DrivelineInputs {
                engine_speed,
                motor_torque,
                wheel_speed,
                gear_command: gear,
            };
            settle(&mut d, &u, 3.0);
            let f = d.flows(&u);
            let input = f.engine_power + f.motor_power;
            let balance = input - f.axle_power - f.losses.total();
            assert!(
                balance.abs() < 1e-3 * input.abs(),
                "gear {gear}, motor {motor_torque}: {balance} W of {input} W"
            );
            assert!(
                f.losses.torque_converter > 0.0
                    && f.losses.churning > 0.0
                    && f.losses.differential > 0.0
            );
        }
    }
}

#[test]
fn shaft_twist_at_steady_torque_is_torque_over_stiffness() {
    let p = DrivelineParams::default();
    let (kp, ks) = (p.propshaft_stiffness, p.driveshaft_stiffness);
    let mut d = Driveline::new(p, converter(), 5.0, 2).unwrap();
    let u = DrivelineInputs {
        engine_speed: 180.0,
        motor_torque: 100.0,
        wheel_speed: 5.0,
        gear_command: 2,
    };
    settle(&mut d, &u, 3.0);
    let f = d.flows(&u);
    let (tp, ts) = d.twists();
    assert_relative_eq!(tp, f.propshaft_torque / kp, max_relative = 1e-6);
    assert_relative_eq!(ts, f.axle_torque / ks, max_relative = 1e-6);
}

#[test]
fn neutral_passes_no_engine_torque() {
    let axle = |engine_speed: f64| {
        let mut d = Driveline::new(DrivelineParams::default(), converter(), 10.0, 0).unwrap();
        let u = DrivelineInputs {
            engine_speed,
            wheel_speed: 10.0,
            gear_command: 0,
            ..Default::default()
        };
        settle(&mut d, &u, 3.0);
        d.flows(&u).axle_torque
    };
    let (slow, fast) = (axle(80.0), axle(250.0));
    assert_relative_eq!(slow, fast, epsilon = 1e-6);
    assert!(
        slow < 0.0 && slow > -30.0,
        "only the axle's own drag: {slow} N.m"
    );
}

/// An engine as a flywheel at constant brake torque (constant pedal) and a truck as one
/// inertia at the wheels, around the driveline, stepped Gauss–Seidel at 1 ms: what a shift
/// at constant pedal sees.
struct Bench {
    d: Driveline,
    engine_speed: f64,
    engine_torque: f64,
    wheel_speed: f64,
    gear: u8,
}

/// What a bench run measured from the shift command on.
#[derive(Default)]
struct ShiftRun {
    min_axle_torque: f64,
    input_energy: f64,
    output_energy: f64,
    loss_energy: f64,
    clutch_energy: f64,
    stored_change: f64,
    /// Time from the command to the lock of the new gear [s].
    shift_duration: f64,
    engine_speed_before: f64,
    engine_speed_at_lock: f64,
    turbine_slip_at_lock: f64,
}

const ENGINE_INERTIA: f64 = 1.809;
/// 7257 kg at 0.4131 m plus the driven wheels [kg·m²].
const WHEEL_INERTIA: f64 = 7257.0 * 0.4131 * 0.4131 + 18.755;
const H: f64 = 1e-3;

impl Bench {
    fn new(gear: u8, wheel_speed: f64, engine_torque: f64) -> Bench {
        let p = DrivelineParams::default();
        let turbine = p.gearbox.ratio(gear) * p.differential_ratio * wheel_speed;
        Bench {
            d: Driveline::new(p, converter(), wheel_speed, gear).unwrap(),
            engine_speed: turbine / 0.95,
            engine_torque,
            wheel_speed,
            gear,
        }
    }

    fn inputs(&self) -> DrivelineInputs {
        DrivelineInputs {
            engine_speed: self.engine_speed,
            motor_torque: 0.0,
            wheel_speed: self.wheel_speed,
            gear_command: self.gear,
        }
    }

    /// One 1 ms step of all three; returns the driveline's flows at its start and end, both
    /// with the inputs the step held.
    fn step(&mut self) -> (Flows, Flows) {
        let u = self.inputs();
        let start = self.d.flows(&u);
        self.d.step(&u, H).unwrap();
        let end = self.d.flows(&u);
        // The engine, implicit against the converter's stiffness as the engine FMU does.
        let net = self.engine_torque - end.engine_load;
        let slope = self.d.engine_load_slope(&u);
        self.engine_speed += H * net / (ENGINE_INERTIA + H * slope);
        self.wheel_speed += H * end.axle_torque / WHEEL_INERTIA;
        (start, end)
    }

    fn run(&mut self, seconds: f64) {
        for _ in 0..(seconds / H).round() as usize {
            self.step();
        }
    }

    /// Commands `gear` and runs `seconds`, integrating the driveline's energy flows.
    fn shift(&mut self, gear: u8, seconds: f64) -> ShiftRun {
        let mut r = ShiftRun {
            min_axle_torque: f64::INFINITY,
            engine_speed_before: self.engine_speed,
            ..Default::default()
        };
        let stored = self.d.stored_energy();
        let clutch = self.d.shift_loss_energy();
        self.gear = gear;
        let mut t = 0.0;
        for _ in 0..(seconds / H).round() as usize {
            let was_shifting = self.d.gear() != gear;
            let (a, b) = self.step();
            t += H;
            let trapezoid = |f: fn(&Flows) -> f64| 0.5 * H * (f(&a) + f(&b));
            r.input_energy += trapezoid(|f| f.engine_power + f.motor_power);
            r.output_energy += trapezoid(|f| f.axle_power);
            r.loss_energy += trapezoid(|f| f.losses.total());
            r.min_axle_torque = r.min_axle_torque.min(b.axle_torque);
            if was_shifting && matches!(self.d.shift(), Shift::Engaged(g) if g == gear) {
                r.shift_duration = t;
                r.engine_speed_at_lock = self.engine_speed;
                r.turbine_slip_at_lock = self.d.slip(gear);
            }
        }
        r.clutch_energy = self.d.shift_loss_energy() - clutch;
        r.stored_change = self.d.stored_energy() - stored;
        r
    }
}

fn assert_energy_closes(r: &ShiftRun) {
    let out = r.output_energy + r.loss_energy + r.clutch_energy + r.stored_change;
    assert!(
        (r.input_energy - out).abs() < 1e-3 * r.input_energy,
        "in {:.0} J, out {:.0} J (axle {:.0}, losses {:.0}, clutches {:.0}, stored {:.0})",
        r.input_energy,
        out,
        r.output_energy,
        r.loss_energy,
        r.clutch_energy,
        r.stored_change
    );
}

#[test]
fn a_2_3_power_upshift_keeps_torque_on_the_axle_and_pulls_the_engine_down() {
    let mut b = Bench::new(2, 33.0, 550.0);
    b.run(1.0);
    let r = b.shift(3, 1.5);
    let gb = GearboxParams::default();
    assert!(
        r.min_axle_torque > 0.0,
        "axle torque fell to {}",
        r.min_axle_torque
    );
    assert!(r.clutch_energy > 0.0);
    // Torque phase, then an inertia phase that synchronizes on its ramp.
    let nominal = gb.torque_phase + gb.inertia_phase;
    assert!(
        (r.shift_duration - nominal).abs() < 0.05,
        "the shift took {} s",
        r.shift_duration
    );
    assert!(r.turbine_slip_at_lock.abs() < SYNC_SLIP + 1e-9);
    // The engine follows the input through the converter (no lock-up on the AT-545): by the
    // lock it has made a good part of its fall to the new gear's operating point, and it
    // falls the rest of the way within a second, before the truck's acceleration lifts it.
    let mut lowest = f64::INFINITY;
    for _ in 0..3000 {
        b.step();
        lowest = lowest.min(b.engine_speed);
    }
    let (fall_at_lock, fall) = (
        r.engine_speed_before - r.engine_speed_at_lock,
        r.engine_speed_before - lowest,
    );
    assert!(
        fall_at_lock > 0.4 * fall && fall > 0.0,
        "the engine fell {fall_at_lock:.1} rad/s by the lock, {fall:.1} in all"
    );
    assert_energy_closes(&r);
}

#[test]
fn a_kick_down_3_2_keeps_torque_on_the_axle_and_closes_its_energy() {
    let mut b = Bench::new(3, 25.0, 300.0);
    b.run(1.0);
    b.engine_torque = 650.0;
    let r = b.shift(2, 1.5);
    assert!(
        r.min_axle_torque > 0.0,
        "axle torque fell to {}",
        r.min_axle_torque
    );
    assert!(
        r.shift_duration > 0.0 && r.shift_duration < 1.2,
        "took {} s",
        r.shift_duration
    );
    assert!(r.clutch_energy > 0.0);
    assert!(
        r.engine_speed_at_lock > r.engine_speed_before,
        "the engine speeds up"
    );
    assert_energy_closes(&r);
}

#[test]
fn a_shift_is_recorded_with_its_duration_and_clutch_energy() {
    let mut b = Bench::new(1, 15.0, 400.0);
    b.run(0.5);
    let r = b.shift(2, 1.5);
    let rec = b.d.last_shift().expect("a finished shift");
    assert_eq!((rec.from, rec.to), (1, 2));
    assert_relative_eq!(rec.duration, r.shift_duration, epsilon = 2.0 * H);
    assert_relative_eq!(rec.clutch_energy, r.clutch_energy, max_relative = 1e-9);
    assert_relative_eq!(b.d.shift_time_total(), rec.duration, epsilon = 2.0 * H);
}

#[test]
fn a_20_ms_communication_step_is_stable_and_matches_1_ms() {
    // A launch in first gear with the motor assisting and the wheel speed rising, stepped at
    // 20 ms and at 1 ms communication steps: same trajectory, no blow-up.
    let run = |h: f64| {
        let mut d = Driveline::new(DrivelineParams::default(), converter(), 0.0, 1).unwrap();
        let mut axle = Vec::new();
        let every = (0.2 / h).round() as usize;
        for k in 0..(4.0 / h).round() as usize {
            let t = k as f64 * h;
            let u = DrivelineInputs {
                engine_speed: 150.0 + 20.0 * t,
                motor_torque: 150.0,
                wheel_speed: 1.5 * t,
                gear_command: 1,
            };
            d.step(&u, h).unwrap();
            if (k + 1) % every == 0 {
                axle.push(d.flows(&u).axle_torque);
            }
        }
        axle
    };
    let (coarse, fine) = (run(0.02), run(0.001));
    assert_eq!(coarse.len(), fine.len());
    for (c, f) in coarse.iter().zip(&fine).skip(2) {
        assert!(
            (c - f).abs() < 0.01 * f.abs().max(100.0),
            "20 ms {c} vs 1 ms {f}"
        );
    }
}
