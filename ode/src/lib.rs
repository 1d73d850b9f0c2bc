//! One integration method for the stiff parts of the truck (compliant shafts, tyre slip, the
//! torque converter's turbine): the linearly implicit (Rosenbrock) Euler step
//!
//! `x_{n+1} = x_n + h · (I − h·J)⁻¹ · f(x_n)`,  `J = ∂f/∂x` at `x_n` (by finite differences),
//!
//! which is L-stable (stiff modes are damped, never amplified, at any step) and keeps steady
//! states exact, so power balances and static deflections come out right whatever the step.

use nalgebra::{Const, DimMin, SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// A right-hand side `dx/dt = f(x)` of `N` states (inputs held over the step).
pub trait System<const N: usize> {
    fn derivative(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
}

impl<const N: usize, F: Fn(&SVector<f64, N>) -> SVector<f64, N>> System<N> for F {
    fn derivative(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        self(x)
    }
}

/// The Jacobian `∂f/∂x` at `x` by forward differences, each state perturbed relative to its
/// own magnitude and to `scale` (the typical magnitude of that state).
pub fn jacobian<const N: usize>(
    f: &impl System<N>,
    x: &SVector<f64, N>,
    fx: &SVector<f64, N>,
    scale: &SVector<f64, N>,
) -> SMatrix<f64, N, N> {
    let mut j = SMatrix::<f64, N, N>::zeros();
    for k in 0..N {
        let dx = 1e-7 * x[k].abs().max(scale[k]);
        let mut xp = *x;
        xp[k] += dx;
        j.set_column(k, &((f.derivative(&xp) - fx) / dx));
    }
    j
}

/// One linearly implicit Euler step of size `h` from `x`, for a system whose Jacobian `j` and
/// derivative `fx` at `x` are given (exact, or [`jacobian`]'s finite differences), and whether
/// it fell back to an explicit step (`true`): only if `I − h·J` is singular, which an L-stable
/// system does not produce, so the caller counts and reports it.
#[inline]
pub fn step_with_jacobian<const N: usize>(
    x: &SVector<f64, N>,
    fx: &SVector<f64, N>,
    j: &SMatrix<f64, N, N>,
    h: f64,
) -> (SVector<f64, N>, bool)
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    match solve(SMatrix::<f64, N, N>::identity() - j * h, *fx) {
        Some(dx) => (x + dx * h, false),
        None => (x + fx * h, true),
    }
}

/// `A⁻¹·b` by Gaussian elimination with partial pivoting, in place on the stack; `None` if
/// `A` is singular. Hand-written because nalgebra's general LU, built for any dimension, costs
/// about 1300 instructions at 6 × 6 where this, unrolled for the fixed `N`, costs a fifth
/// (callgrind, the vehicle's FUDS run); it pivots the same way, so it is as robust.
#[inline]
pub fn solve<const N: usize>(
    mut a: SMatrix<f64, N, N>,
    mut b: SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    for k in 0..N {
        let mut p = k;
        for r in k + 1..N {
            if a[(r, k)].abs() > a[(p, k)].abs() {
                p = r;
            }
        }
        let pivot = a[(p, k)];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        if p != k {
            a.swap_rows(p, k);
            b.swap_rows(p, k);
        }
        for r in k + 1..N {
            let m = a[(r, k)] / pivot;
            if m != 0.0 {
                for c in k + 1..N {
                    a[(r, c)] -= m * a[(k, c)];
                }
                b[r] -= m * b[k];
            }
        }
    }
    for k in (0..N).rev() {
        let mut v = b[k];
        for c in k + 1..N {
            v -= a[(k, c)] * b[c];
        }
        b[k] = v / a[(k, k)];
    }
    Some(b)
}

/// Linearly implicit Euler steps of one size `h` that share the inverted `I − h·J` of the
/// first state (a W-method): later steps cost one evaluation of `f` instead of `N + 1`. Still
/// first order and, for a Jacobian that changes little over the shared steps, as stable;
/// steady states stay exact whatever the Jacobian.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stepper<const N: usize> {
    h: f64,
    /// `(I − h·J)⁻¹`: a shared step is then one evaluation and one matrix-vector product.
    inverse: Option<SMatrix<f64, N, N>>,
}

impl<const N: usize> Stepper<N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    /// Factorizes `I − h·J(x)`.
    pub fn new(f: &impl System<N>, x: &SVector<f64, N>, h: f64, scale: &SVector<f64, N>) -> Self {
        let fx = f.derivative(x);
        let j = jacobian(f, x, &fx, scale);
        let a = SMatrix::<f64, N, N>::identity() - j * h;
        Stepper {
            h,
            inverse: a.try_inverse(),
        }
    }

    /// Whether `I − h·J` was singular, so that [`Self::step`] steps explicitly: the caller
    /// counts and reports such steps.
    pub fn is_explicit(&self) -> bool {
        self.inverse.is_none()
    }

    /// One step from `x` with the shared factorization (explicit when [`Self::is_explicit`]).
    #[inline]
    pub fn step(&self, f: &impl System<N>, x: &SVector<f64, N>) -> SVector<f64, N> {
        let fx = f.derivative(x);
        match &self.inverse {
            Some(inv) => x + inv * fx * self.h,
            None => x + fx * self.h,
        }
    }
}

/// A [`Stepper`] kept from one call to the next and rebuilt when the step size changes, the
/// caller reports a change of the system (a gear engaged), or it is `max_age` of simulated time
/// old: for systems whose stiff part is linear and constant (shaft stiffness and damping), the
/// Jacobian of the rest only needs to be roughly right for the method to stay first order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CachedStepper<const N: usize> {
    stepper: Option<Stepper<N>>,
    /// Simulated time since the stepper was built [s].
    age: f64,
}

impl<const N: usize> CachedStepper<N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    /// The stepper for a step of `h` from `x`, rebuilt if `changed`, too old or of another size;
    /// counts the step towards its age.
    pub fn get(
        &mut self,
        f: &impl System<N>,
        x: &SVector<f64, N>,
        h: f64,
        scale: &SVector<f64, N>,
        max_age: f64,
        changed: bool,
    ) -> &Stepper<N> {
        let stale =
            changed || self.age >= max_age || self.stepper.as_ref().is_some_and(|s| s.h != h);
        if stale {
            self.stepper = None;
            self.age = 0.0;
        }
        self.age += h;
        self.stepper
            .get_or_insert_with(|| Stepper::new(f, x, h, scale))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step with the finite-difference Jacobian, as the tests drive the method.
    fn step<const N: usize>(
        f: &impl System<N>,
        x: &SVector<f64, N>,
        h: f64,
        scale: &SVector<f64, N>,
    ) -> SVector<f64, N>
    where
        Const<N>: DimMin<Const<N>, Output = Const<N>>,
    {
        let fx = f.derivative(x);
        step_with_jacobian(x, &fx, &jacobian(f, x, &fx, scale), h).0
    }

    /// A singular `I − h·J` falls back to the explicit step, and says so for the caller to
    /// count: never a silent change of method.
    #[test]
    fn a_singular_matrix_steps_explicitly_and_says_so() {
        let x = SVector::<f64, 2>::new(1.0, 2.0);
        let fx = SVector::<f64, 2>::new(3.0, -1.0);
        let h = 0.5;
        let j = SMatrix::<f64, 2, 2>::identity() / h;
        assert_eq!(step_with_jacobian(&x, &fx, &j, h), (x + fx * h, true));
        let (_, explicit) = step_with_jacobian(&x, &fx, &(j * 0.5), h);
        assert!(!explicit);
    }

    #[test]
    fn a_very_stiff_decay_is_damped_at_a_huge_step() {
        let f = |x: &SVector<f64, 1>| SVector::<f64, 1>::new(-1e6 * (x[0] - 2.0));
        let mut x = SVector::<f64, 1>::new(10.0);
        for _ in 0..5 {
            x = step(&f, &x, 1.0, &SVector::<f64, 1>::new(1.0));
        }
        assert!((x[0] - 2.0).abs() < 1e-9, "{}", x[0]);
    }

    #[test]
    fn an_undamped_oscillator_never_grows() {
        // x'' = -w² x with w = 1000 rad/s stepped at h = 10 ms (w·h = 10): amplitude decays.
        let w2 = 1e6;
        let f = move |x: &SVector<f64, 2>| SVector::<f64, 2>::new(x[1], -w2 * x[0]);
        let mut x = SVector::<f64, 2>::new(1.0, 0.0);
        let energy = |x: &SVector<f64, 2>| w2 * x[0] * x[0] + x[1] * x[1];
        let e0 = energy(&x);
        for _ in 0..100 {
            let next = step(&f, &x, 0.01, &SVector::<f64, 2>::new(1.0, 1000.0));
            assert!(energy(&next) <= energy(&x) * (1.0 + 1e-9));
            x = next;
        }
        assert!(energy(&x) < e0);
    }

    #[test]
    fn the_small_solver_agrees_with_nalgebra_and_refuses_singular_matrices() {
        let a = SMatrix::<f64, 4, 4>::from_row_slice(&[
            1e-3, 2.0, 0.0, 1.0, //
            4.0, 1.0, -1.0, 0.0, //
            0.0, 3.0, 5.0, -2.0, //
            1.0, 0.0, 2.0, 7.0,
        ]);
        let b = SVector::<f64, 4>::new(1.0, -2.0, 3.0, 0.5);
        let ours = solve(a, b).unwrap();
        let theirs = a.lu().solve(&b).unwrap();
        assert!(
            (ours - theirs).norm() < 1e-12 * theirs.norm(),
            "{ours} vs {theirs}"
        );
        let mut singular = a;
        singular.set_row(3, &(a.row(0) * 2.0));
        assert_eq!(solve(singular, b), None);
    }

    #[test]
    fn steady_states_are_exact_and_small_steps_converge() {
        let f = |x: &SVector<f64, 1>| SVector::<f64, 1>::new(3.0 - 0.5 * x[0] * x[0]);
        let mut x = SVector::<f64, 1>::new(0.0);
        for _ in 0..10_000 {
            x = step(&f, &x, 1e-3, &SVector::<f64, 1>::new(1.0));
        }
        assert!((x[0] - 6f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn a_shared_jacobian_tracks_fresh_steps_and_keeps_steady_states() {
        let f = |x: &SVector<f64, 1>| SVector::<f64, 1>::new(3.0 - 0.5 * x[0] * x[0]);
        let scale = SVector::<f64, 1>::new(1.0);
        let (mut shared, mut fresh) = (SVector::<f64, 1>::new(0.0), SVector::<f64, 1>::new(0.0));
        for k in 0..1000 {
            // Ten 1 ms steps per Jacobian, as in a 10 ms communication step.
            let s = Stepper::new(&f, &shared, 1e-3, &scale);
            for _ in 0..10 {
                shared = s.step(&f, &shared);
                fresh = step(&f, &fresh, 1e-3, &scale);
            }
            if k < 200 {
                assert!(
                    (shared[0] - fresh[0]).abs() < 1e-4,
                    "{k}: {shared} vs {fresh}"
                );
            }
        }
        assert!((shared[0] - 6f64.sqrt()).abs() < 1e-9, "{}", shared[0]);
    }
}
