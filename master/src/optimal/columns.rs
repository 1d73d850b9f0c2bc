//! The DP's SOC loop, one stage and mode at a time: its actions kept as columns (electrical
//! power, stage cost, braking, present) so that the battery's step over all controls is one
//! loop of selects, a square root and a division per control, which the compiler vectorizes
//! (and, on a CPU with AVX, four controls wide). The battery step itself is [`battery_step`],
//! the one function the DP problem's scalar step also uses, so both give the same bits.

use super::PackAt;

/// Fuel-equivalent cost of mechanical energy the truck cannot deliver [kg/J]: 1 kg per 10 MJ,
/// about four times what the engine spends on a joule, so falling short is never a saving.
pub const SHORTFALL_PENALTY: f64 = 1e-7;

/// What a control does during one stage, independent of SOC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// Fuel burnt in the stage [kg].
    pub fuel: f64,
    /// Stage cost: the fuel plus the penalty of any energy the truck falls short by [kg].
    pub cost: f64,
    /// Electrical power the motor draws, negative when generating [W].
    pub electrical_power: f64,
    /// A braking stage: regeneration is capped by the battery, friction brakes take the rest.
    pub braking: bool,
    /// Mechanical energy the truck falls short of the cycle's demand by in the stage, the motor
    /// at its envelope [J] (0 when it meets it).
    pub shortfall: f64,
    /// Engine brake torque and speed [N·m, rad/s] (0 with the engine off).
    pub engine_torque: f64,
    pub engine_speed: f64,
    /// Mechanical power at the motor's shaft, negative generating [W].
    pub motor_shaft_power: f64,
}

impl Action {
    /// The power the engine's and the motor's shafts deliver together [W]: what the
    /// controller's power request settles at while the truck runs this way (its driver's PI
    /// brings the pedal there; measured over FUDS at 1.02–1.06 × the shafts' power).
    pub fn shaft_power(&self) -> f64 {
        self.engine_torque.max(0.0) * self.engine_speed + self.motor_shaft_power
    }
}

/// One table of actions (per stage, gear and control) as columns: each action's electrical
/// power [W] and stage cost [kg], whether it brakes, whether there is one.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    pub power: Vec<f64>,
    pub cost: Vec<f64>,
    pub braking: Vec<bool>,
    pub present: Vec<bool>,
}

impl Columns {
    /// Columns with room for `cells` actions.
    pub(super) fn with_capacity(cells: usize) -> Columns {
        Columns {
            power: Vec::with_capacity(cells),
            cost: Vec::with_capacity(cells),
            braking: Vec::with_capacity(cells),
            present: Vec::with_capacity(cells),
        }
    }

    /// Appends `actions` as the SOC loop's columns, indexed as they are; a missing action
    /// absent.
    pub(super) fn append(&mut self, actions: &[Option<Action>]) {
        for a in actions {
            self.power.push(a.map_or(0.0, |a| a.electrical_power));
            self.cost.push(a.map_or(0.0, |a| a.cost));
            self.braking.push(a.is_some_and(|a| a.braking));
            self.present.push(a.is_some());
        }
    }
}

/// What the battery step of a stage needs besides the action: the pack at this SOC and the
/// stage's constants.
#[derive(Debug, Clone, Copy)]
pub struct StageBattery {
    pub pack: PackAt,
    pub soc: f64,
    pub soc_per_coulomb: f64,
    pub coulombic_efficiency: f64,
    pub dt: f64,
}

/// The pack over one stage of an action drawing `power` [W]: braking, regeneration capped by
/// the pack (friction takes the rest); driving beyond the discharge limit, the motor gives what
/// it can and the rest is unmet.
#[derive(Debug, Clone, Copy)]
pub struct PackStep {
    /// The power the pack gives at its terminals [W] and what it could not give [W].
    pub power: f64,
    pub unmet: f64,
    /// The current [A], and the discriminant of the pack's quadratic (negative: no current
    /// carries that power).
    pub current: f64,
    pub discriminant: f64,
}

/// [`PackStep`] of `power` [W] on the pack `b`.
#[inline(always)]
pub fn pack_step(power: f64, braking: bool, b: &PackAt) -> PackStep {
    let power = if braking {
        power.max(-b.max_charge)
    } else {
        power
    };
    let unmet = (power - b.max_discharge).max(0.0);
    let power = power - unmet;
    let r = if power >= 0.0 {
        b.r_discharge
    } else {
        b.r_charge
    };
    let disc = b.voc * b.voc - 4.0 * r * power;
    PackStep {
        power,
        unmet,
        current: (b.voc - disc.sqrt()) / (2.0 * r),
        discriminant: disc,
    }
}

/// The current of a pack step that changes the SOC [A]: all of a discharging current, the
/// coulombic efficiency's share of a charging one.
#[inline(always)]
pub fn stored_current(current: f64, s: &StageBattery) -> f64 {
    if current < 0.0 {
        s.coulombic_efficiency * current
    } else {
        current
    }
}

/// The battery over one stage of an action drawing `power` [W] ([`pack_step`]) with stage cost
/// `cost` [kg]: the next SOC, the stage's cost with the shortfall's penalty, and whether the
/// battery can do it at all.
#[inline(always)]
pub fn battery_step(power: f64, braking: bool, cost: f64, s: &StageBattery) -> (f64, f64, bool) {
    let b = &s.pack;
    let step = pack_step(power, braking, b);
    let stored = stored_current(step.current, s);
    // `&`, not `&&`: no branch in the vectorized loop.
    let possible = (-step.power <= b.max_charge) & (step.discriminant >= 0.0);
    let total = cost + SHORTFALL_PENALTY * step.unmet * s.dt;
    (s.soc - stored * s.soc_per_coulomb, total, possible)
}

/// Controls stepped per batch (the stack buffers' length).
const BATCH: usize = 64;

/// Steps the battery for the controls `controls` of the row starting at `row` in `columns`
/// and calls `each(control, next SOC, cost)` for each the battery can do, in control order.
#[inline]
pub fn for_each(
    columns: &Columns,
    row: usize,
    controls: std::ops::Range<usize>,
    s: &StageBattery,
    mut each: impl FnMut(usize, f64, f64),
) {
    let mut next = [0.0; BATCH];
    let mut total = [0.0; BATCH];
    let mut ok = [false; BATCH];
    let mut first = controls.start;
    while first < controls.end {
        let n = (controls.end - first).min(BATCH);
        let at = row + first..row + first + n;
        let batch = Batch {
            power: &columns.power[at.clone()],
            cost: &columns.cost[at.clone()],
            braking: &columns.braking[at.clone()],
            present: &columns.present[at],
        };
        step_batch(&batch, s, &mut next[..n], &mut total[..n], &mut ok[..n]);
        for i in 0..n {
            if ok[i] {
                each(first + i, next[i], total[i]);
            }
        }
        first += n;
    }
}

/// Many packs side by side, field by field (one entry per SOC), and the stage's constants:
/// what [`for_each_over`] steps in one loop the compiler vectorizes.
#[derive(Debug, Clone, Default)]
pub struct Packs {
    voc: Vec<f64>,
    r_discharge: Vec<f64>,
    r_charge: Vec<f64>,
    max_discharge: Vec<f64>,
    max_charge: Vec<f64>,
    soc: Vec<f64>,
    /// The stage's constants ([`StageBattery`]'s), the same for every pack.
    soc_per_coulomb: f64,
    coulombic_efficiency: f64,
    dt: f64,
}

impl Packs {
    /// The packs of `batteries` (one stage's: their constants are the first's).
    pub fn of(batteries: impl Iterator<Item = StageBattery>) -> Packs {
        let mut p = Packs::default();
        for b in batteries {
            p.voc.push(b.pack.voc);
            p.r_discharge.push(b.pack.r_discharge);
            p.r_charge.push(b.pack.r_charge);
            p.max_discharge.push(b.pack.max_discharge);
            p.max_charge.push(b.pack.max_charge);
            p.soc.push(b.soc);
            (p.soc_per_coulomb, p.coulombic_efficiency, p.dt) =
                (b.soc_per_coulomb, b.coulombic_efficiency, b.dt);
        }
        p
    }

    /// How many packs.
    pub fn len(&self) -> usize {
        self.soc.len()
    }

    /// The packs `range`, borrowed.
    pub fn slice(&self, range: std::ops::Range<usize>) -> PackSlice<'_> {
        PackSlice {
            voc: &self.voc[range.clone()],
            r_discharge: &self.r_discharge[range.clone()],
            r_charge: &self.r_charge[range.clone()],
            max_discharge: &self.max_discharge[range.clone()],
            max_charge: &self.max_charge[range.clone()],
            soc: &self.soc[range],
            constants: (self.soc_per_coulomb, self.coulombic_efficiency, self.dt),
        }
    }
}

/// Some of [`Packs`], borrowed.
#[derive(Debug, Clone, Copy)]
pub struct PackSlice<'a> {
    voc: &'a [f64],
    r_discharge: &'a [f64],
    r_charge: &'a [f64],
    max_discharge: &'a [f64],
    max_charge: &'a [f64],
    soc: &'a [f64],
    constants: (f64, f64, f64),
}

impl PackSlice<'_> {
    /// Pack `i` as a [`StageBattery`].
    #[inline(always)]
    fn at(&self, i: usize) -> StageBattery {
        let (soc_per_coulomb, coulombic_efficiency, dt) = self.constants;
        StageBattery {
            pack: PackAt {
                voc: self.voc[i],
                r_discharge: self.r_discharge[i],
                r_charge: self.r_charge[i],
                max_discharge: self.max_discharge[i],
                max_charge: self.max_charge[i],
            },
            soc: self.soc[i],
            soc_per_coulomb,
            coulombic_efficiency,
            dt,
        }
    }

    fn len(&self) -> usize {
        self.soc.len()
    }
}

/// [`for_each`] from many SOCs at once, a control at a time: each control of `controls` in
/// the row starting at `row` stepped from every pack of `packs` in one loop, then handed to
/// `each(control, next SOCs, costs, possible)`, one entry per pack. The same [`battery_step`],
/// so the same bits as [`for_each`] gives at each SOC.
#[inline]
pub fn for_each_over(
    columns: &Columns,
    row: usize,
    controls: std::ops::Range<usize>,
    packs: &PackSlice,
    mut each: impl FnMut(usize, &[f64], &[f64], &[bool]),
) {
    let n = packs.len();
    let (mut next, mut total, mut ok) = (vec![0.0; n], vec![0.0; n], vec![false; n]);
    for u in controls {
        let at = row + u;
        if !columns.present[at] {
            continue;
        }
        let action = (columns.power[at], columns.braking[at], columns.cost[at]);
        step_over(action, packs, &mut next, &mut total, &mut ok);
        each(u, &next, &total, &ok);
    }
}

/// [`battery_step`] of one action (power, braking, cost) from every pack of `packs`, with AVX
/// where the CPU has it (the same operations either way).
#[inline]
fn step_over(
    action: (f64, bool, f64),
    packs: &PackSlice,
    next: &mut [f64],
    total: &mut [f64],
    ok: &mut [bool],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { step_over_avx(action, packs, next, total, ok) };
    }
    step_over_portable(action, packs, next, total, ok);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn step_over_avx(
    action: (f64, bool, f64),
    packs: &PackSlice,
    next: &mut [f64],
    total: &mut [f64],
    ok: &mut [bool],
) {
    step_over_portable(action, packs, next, total, ok);
}

#[inline(always)]
fn step_over_portable(
    (power, braking, cost): (f64, bool, f64),
    packs: &PackSlice,
    next: &mut [f64],
    total: &mut [f64],
    ok: &mut [bool],
) {
    let n = packs.len();
    let (next, total, ok) = (&mut next[..n], &mut total[..n], &mut ok[..n]);
    for i in 0..n {
        let (x, c, possible) = battery_step(power, braking, cost, &packs.at(i));
        next[i] = x;
        total[i] = c;
        ok[i] = possible;
    }
}

/// One batch of a row's columns.
struct Batch<'a> {
    power: &'a [f64],
    cost: &'a [f64],
    braking: &'a [bool],
    present: &'a [bool],
}

/// [`battery_step`] over a batch, with AVX where the CPU has it (same operations, four lanes:
/// IEEE square root and division are exact either way).
#[inline]
fn step_batch(b: &Batch, s: &StageBattery, next: &mut [f64], total: &mut [f64], ok: &mut [bool]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { step_batch_avx(b, s, next, total, ok) };
    }
    step_batch_portable(b, s, next, total, ok);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn step_batch_avx(
    b: &Batch,
    s: &StageBattery,
    next: &mut [f64],
    total: &mut [f64],
    ok: &mut [bool],
) {
    step_batch_portable(b, s, next, total, ok);
}

#[inline(always)]
fn step_batch_portable(
    b: &Batch,
    s: &StageBattery,
    next: &mut [f64],
    total: &mut [f64],
    ok: &mut [bool],
) {
    let n = next.len();
    let (power, cost, braking, present) = (
        &b.power[..n],
        &b.cost[..n],
        &b.braking[..n],
        &b.present[..n],
    );
    let (total, ok) = (&mut total[..n], &mut ok[..n]);
    for i in 0..n {
        let (x, c, possible) = battery_step(power[i], braking[i], cost[i], s);
        next[i] = x;
        total[i] = c;
        ok[i] = possible & present[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pack at mid SOC: 300 V, 0.3 / 0.35 Ω, 60 kW out, 40 kW in.
    fn stage() -> StageBattery {
        StageBattery {
            pack: PackAt {
                voc: 300.0,
                r_discharge: 0.3,
                r_charge: 0.35,
                max_discharge: 60e3,
                max_charge: 40e3,
            },
            soc: 0.6,
            soc_per_coulomb: 1.0 / (3600.0 * 25.0),
            coulombic_efficiency: 0.9,
            dt: 1.0,
        }
    }

    /// 150 controls from 80 kW drawn to 80 kW regenerated, every third braking, every seventh
    /// absent: beyond both limits, braking and not.
    fn columns() -> Columns {
        let n = 150;
        Columns {
            power: (0..n)
                .map(|k| 80e3 - k as f64 * 160e3 / (n - 1) as f64)
                .collect(),
            cost: (0..n).map(|k| 1e-3 * k as f64).collect(),
            braking: (0..n).map(|k| k % 3 == 0).collect(),
            present: (0..n).map(|k| k % 7 != 0).collect(),
        }
    }

    #[test]
    fn the_batched_step_gives_the_scalar_steps_bits_and_skips_what_cannot_be() {
        let (c, s) = (columns(), stage());
        let mut seen = Vec::new();
        // A row starting past the first control, several batches long.
        for_each(&c, 3, 2..140, &s, |u, next, cost| {
            seen.push((u, next, cost))
        });
        let expected: Vec<(usize, f64, f64)> = (2..140)
            .filter_map(|u| {
                let k = 3 + u;
                let (next, cost, possible) = battery_step(c.power[k], c.braking[k], c.cost[k], &s);
                (possible && c.present[k]).then_some((u, next, cost))
            })
            .collect();
        assert_eq!(seen.len(), expected.len());
        for (a, b) in seen.iter().zip(&expected) {
            assert_eq!(a.0, b.0);
            assert_eq!(a.1.to_bits(), b.1.to_bits(), "control {}", a.0);
            assert_eq!(a.2.to_bits(), b.2.to_bits(), "control {}", a.0);
        }
        // Regenerating beyond the charge limit without braking cannot be; braking, friction
        // takes the rest; drawing beyond the discharge limit pays the shortfall.
        let over_charge = |k: usize| c.power[k] < -s.pack.max_charge;
        assert!(
            (0..150).any(|k| over_charge(k) && !c.braking[k] && !seen.iter().any(|e| e.0 + 3 == k))
        );
        assert!(seen
            .iter()
            .any(|e| over_charge(e.0 + 3) && c.braking[e.0 + 3]));
        let short = seen
            .iter()
            .find(|e| c.power[e.0 + 3] > s.pack.max_discharge)
            .unwrap();
        assert!(short.2 > c.cost[short.0 + 3]);
    }

    #[test]
    fn the_avx_and_portable_loops_agree_bit_for_bit() {
        let (c, s) = (columns(), stage());
        let batch = Batch {
            power: &c.power[..BATCH],
            cost: &c.cost[..BATCH],
            braking: &c.braking[..BATCH],
            present: &c.present[..BATCH],
        };
        let mut a = ([0.0; BATCH], [0.0; BATCH], [false; BATCH]);
        let mut b = a;
        step_batch(&batch, &s, &mut a.0, &mut a.1, &mut a.2);
        step_batch_portable(&batch, &s, &mut b.0, &mut b.1, &mut b.2);
        for i in 0..BATCH {
            assert_eq!(a.2[i], b.2[i]);
            if a.2[i] {
                assert_eq!(a.0[i].to_bits(), b.0[i].to_bits());
                assert_eq!(a.1[i].to_bits(), b.1[i].to_bits());
            }
        }
    }
}
