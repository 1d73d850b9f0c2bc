//! The DP's SOC loop, one stage and mode at a time: its actions kept as columns (electrical
//! power, stage cost, braking, present) so that the battery's step over all controls is one
//! loop of selects, a square root and a division per control, which the compiler vectorizes
//! (and, on a CPU with AVX, four controls wide). The battery step itself is [`battery_step`],
//! the one function the DP problem's scalar step also uses, so both give the same bits.

use super::PackAt;

/// Fuel-equivalent cost of mechanical energy the truck cannot deliver [kg/J]: 1 kg per 10 MJ,
/// about four times what the engine spends on a joule, so falling short is never a saving.
pub const SHORTFALL_PENALTY: f64 = 1e-7;

/// One table of actions (per stage, gear and control) as columns: each action's electrical
/// power [W] and stage cost [kg], whether it brakes, whether there is one.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    pub power: Vec<f64>,
    pub cost: Vec<f64>,
    pub braking: Vec<bool>,
    pub present: Vec<bool>,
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

/// The battery over one stage of an action drawing `power` [W] (braking: regeneration capped
/// by the battery, friction taking the rest; driving beyond the discharge limit: the motor
/// gives what it can, the shortfall at its penalty) with stage cost `cost` [kg]: the next SOC,
/// the stage's cost with the penalty, and whether the battery can do it at all.
#[inline(always)]
pub fn battery_step(power: f64, braking: bool, cost: f64, s: &StageBattery) -> (f64, f64, bool) {
    let b = &s.pack;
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
    let current = (b.voc - disc.sqrt()) / (2.0 * r);
    let stored = if current < 0.0 {
        s.coulombic_efficiency * current
    } else {
        current
    };
    // `&`, not `&&`: no branch in the vectorized loop.
    let possible = (-power <= b.max_charge) & (disc >= 0.0);
    let total = cost + SHORTFALL_PENALTY * unmet * s.dt;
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
