//! Linear (1-D) and bilinear (2-D) interpolation on strictly increasing breakpoints.

use serde::{Deserialize, Serialize};

/// Why a table could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// Fewer than two breakpoints on an axis.
    #[error("axis \"{0}\" needs at least two breakpoints")]
    TooShort(&'static str),
    /// Breakpoints not strictly increasing, or not finite.
    #[error("axis \"{axis}\" is not strictly increasing and finite at position {at}")]
    NotIncreasing { axis: &'static str, at: usize },
    /// Value count does not match the grid.
    #[error("table has {got} values, the grid needs {want}")]
    Shape { got: usize, want: usize },
    /// A value is NaN or infinite.
    #[error("table value at position {0} is not finite")]
    NotFinite(usize),
    /// A long-format table gives one combination of its axes' values twice.
    #[error("({x}, {y}) is given twice (rows {first} and {second}): which value is meant?")]
    Repeated {
        x: f64,
        y: f64,
        first: usize,
        second: usize,
    },
    /// A long-format table lacks a combination of its axes' values.
    #[error("no value for ({x}, {y}): the grid needs a row for every pair of the axes' values")]
    Missing { x: f64, y: f64 },
}

fn check_axis(axis: &'static str, x: &[f64]) -> Result<(), TableError> {
    if x.len() < 2 {
        return Err(TableError::TooShort(axis));
    }
    if let Some(at) = x.iter().position(|v| !v.is_finite()) {
        return Err(TableError::NotIncreasing { axis, at });
    }
    if let Some(at) = x.windows(2).position(|w| w[1] <= w[0]) {
        return Err(TableError::NotIncreasing { axis, at: at + 1 });
    }
    Ok(())
}

fn check_values(v: &[f64], want: usize) -> Result<(), TableError> {
    if v.len() != want {
        return Err(TableError::Shape { got: v.len(), want });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(TableError::NotFinite(i)),
        None => Ok(()),
    }
}

/// The segment `i` with `x[i] <= q <= x[i+1]` and the fraction along it, clamped to the ends.
/// `x` must be strictly increasing with at least two points. A NaN `q` gives the first segment
/// with a NaN fraction, so the NaN reaches the result instead of an index out of range.
#[inline]
pub fn locate(x: &[f64], q: f64) -> (usize, f64) {
    let last = x.len() - 1;
    if q.is_nan() {
        return (0, f64::NAN);
    }
    if q <= x[0] {
        return (0, 0.0);
    }
    if q >= x[last] {
        return (last - 1, 1.0);
    }
    // The segment with x[i] <= q < x[i+1]: for a short axis, the count of inner breakpoints
    // at or below q by a binary search without branches (a handful of compares where counting
    // them all cost a hundred instructions on a 30-point axis); for a long one (a drive cycle, beyond 64 points),
    // a first guess as if the breakpoints were evenly spaced, a step either way, and the
    // binary search if that misses. Either way the same segment, so the same value.
    let i = if last <= 64 {
        at_or_below(&x[1..last], q)
    } else {
        let guess = (((q - x[0]) / (x[last] - x[0]) * last as f64) as usize).min(last - 1);
        let near = guess.saturating_sub(1)..(guess + 2).min(last);
        near.into_iter()
            .find(|&i| x[i] <= q && q < x[i + 1])
            .unwrap_or_else(|| x.partition_point(|&b| b <= q) - 1)
    };
    (i, (q - x[i]) / (x[i + 1] - x[i]))
}

/// How many of the rising `b` are at or below `q`, by halving without a branch on the data
/// (the compare becomes a conditional move), so a table look-up never mispredicts.
#[inline]
fn at_or_below(b: &[f64], q: f64) -> usize {
    if b.is_empty() {
        return 0;
    }
    let (mut base, mut n) = (0, b.len());
    while n > 1 {
        let half = n / 2;
        base = if b[base + half] <= q {
            base + half
        } else {
            base
        };
        n -= half;
    }
    base + usize::from(b[base] <= q)
}

/// y(x) by linear interpolation, held constant beyond the first and last breakpoint. A table
/// read back from serialized form (an FMU state) is checked as [`Table1D::new`] checks it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Table1DData")]
pub struct Table1D {
    x: Vec<f64>,
    y: Vec<f64>,
}

/// A [`Table1D`] as serialized, before its checks.
#[derive(Deserialize)]
struct Table1DData {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl TryFrom<Table1DData> for Table1D {
    type Error = TableError;

    fn try_from(d: Table1DData) -> Result<Self, TableError> {
        Table1D::new(d.x, d.y)
    }
}

impl Table1D {
    /// Builds the table; `x` must be strictly increasing with at least two points.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, TableError> {
        check_axis("x", &x)?;
        check_values(&y, x.len())?;
        Ok(Self { x, y })
    }

    /// The interpolated value at `q`.
    #[inline]
    pub fn eval(&self, q: f64) -> f64 {
        self.eval_located(locate(&self.x, q))
    }

    /// The value at a point already [`locate`]d on this table's axis: for tables that share an
    /// axis (a converter's capacity and torque ratio over one speed ratio).
    #[inline]
    pub fn eval_located(&self, (i, f): (usize, f64)) -> f64 {
        self.y[i] + f * (self.y[i + 1] - self.y[i])
    }

    /// dy/dx of the interpolant at `q`: the slope of the segment holding `q`, 0 beyond the
    /// ends (where the table is held constant); NaN for a NaN `q`.
    #[inline]
    pub fn slope(&self, q: f64) -> f64 {
        let (i, f) = locate(&self.x, q);
        if f.is_nan() {
            return f64::NAN;
        }
        if q <= self.x[0] || q >= self.x[self.x.len() - 1] {
            return 0.0;
        }
        (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i])
    }

    /// The largest `q·y(q)` for `q` in [`lo`, `hi`], exactly: on each linear segment the
    /// product is a parabola, so the candidates are the interval's ends, the breakpoints inside
    /// and each segment's vertex inside it (a torque curve's peak power over a speed range).
    /// `None` for an empty interval.
    pub fn peak_product(&self, lo: f64, hi: f64) -> Option<f64> {
        let interval = lo <= hi;
        if !interval {
            return None;
        }
        let mut candidates = vec![lo, hi];
        candidates.extend(self.x.iter().copied().filter(|&b| lo < b && b < hi));
        for (x, y) in self.x.windows(2).zip(self.y.windows(2)) {
            let s = (y[1] - y[0]) / (x[1] - x[0]);
            if s != 0.0 {
                let vertex = -(y[0] - s * x[0]) / (2.0 * s);
                if x[0] < vertex && vertex < x[1] && lo < vertex && vertex < hi {
                    candidates.push(vertex);
                }
            }
        }
        candidates
            .into_iter()
            .map(|q| q * self.eval(q))
            .max_by(f64::total_cmp)
    }

    /// The breakpoints.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The values at the breakpoints.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The same table with every value multiplied by `k` (size scaling of a component).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.iter().map(|v| v * k).collect(),
        }
    }
}

/// A [`Table2D`] at one x: the x segment and fraction found once.
#[derive(Debug, Clone, Copy)]
pub struct AtX<'a> {
    table: &'a Table2D,
    i: usize,
    fx: f64,
}

impl AtX<'_> {
    /// The breakpoints of the second axis: between them z is linear in y at this x.
    pub fn breakpoints(&self) -> &[f64] {
        &self.table.y
    }

    /// z at this x and the second axis' breakpoint `j`, without locating it.
    #[inline]
    pub fn at_breakpoint(&self, j: usize) -> f64 {
        let t = self.table;
        let ny = t.y.len();
        let (low, high) = (t.z[self.i * ny + j], t.z[(self.i + 1) * ny + j]);
        low + self.fx * (high - low)
    }

    /// z(x, qy), exactly as [`Table2D::eval`] computes it.
    #[inline]
    pub fn eval(&self, qy: f64) -> f64 {
        let t = self.table;
        let ny = t.y.len();
        let (i, fx) = (self.i, self.fx);
        let (j, fy) = locate(&t.y, qy);
        let z00 = t.z[i * ny + j];
        let z01 = t.z[i * ny + j + 1];
        let z10 = t.z[(i + 1) * ny + j];
        let z11 = t.z[(i + 1) * ny + j + 1];
        let low = z00 + fy * (z01 - z00);
        let high = z10 + fy * (z11 - z10);
        low + fx * (high - low)
    }
}

/// z(x, y) by bilinear interpolation on a rectangular grid, clamped at the edges.
/// Values are stored row-major: `z[i * ny + j]` belongs to `(x[i], y[j])`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Table2DData")]
pub struct Table2D {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

/// A [`Table2D`] as serialized, before its checks.
#[derive(Deserialize)]
struct Table2DData {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl TryFrom<Table2DData> for Table2D {
    type Error = TableError;

    fn try_from(d: Table2DData) -> Result<Self, TableError> {
        Table2D::new(d.x, d.y, d.z)
    }
}

impl Table2D {
    /// Builds the table from axes and row-major values.
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: Vec<f64>) -> Result<Self, TableError> {
        check_axis("x", &x)?;
        check_axis("y", &y)?;
        check_values(&z, x.len() * y.len())?;
        Ok(Self { x, y, z })
    }

    /// Builds the table from long-format columns (one grid point per row, any row order).
    pub fn from_long(xs: &[f64], ys: &[f64], zs: &[f64]) -> Result<Self, TableError> {
        let axis = |v: &[f64]| {
            let mut a = v.to_vec();
            a.sort_by(f64::total_cmp);
            a.dedup();
            a
        };
        let (x, y) = (axis(xs), axis(ys));
        let mut z = vec![f64::NAN; x.len() * y.len()];
        // The data row (0-based) that gave each grid point.
        let mut given: Vec<Option<usize>> = vec![None; z.len()];
        for (row, ((&xi, &yj), &v)) in xs.iter().zip(ys).zip(zs).enumerate() {
            let i = x.partition_point(|&b| b < xi);
            let j = y.partition_point(|&b| b < yj);
            let k = i * y.len() + j;
            if let Some(first) = given[k] {
                return Err(TableError::Repeated {
                    x: xi,
                    y: yj,
                    first: first + 1,
                    second: row + 1,
                });
            }
            z[k] = v;
            given[k] = Some(row);
        }
        if let Some(k) = given.iter().position(Option::is_none) {
            return Err(TableError::Missing {
                x: x[k / y.len()],
                y: y[k % y.len()],
            });
        }
        Self::new(x, y, z)
    }

    /// The interpolated value at `(qx, qy)`.
    #[inline]
    pub fn eval(&self, qx: f64, qy: f64) -> f64 {
        self.at_x(qx).eval(qy)
    }

    /// The table at a fixed `qx`, located once: for many look-ups at one x (a motor's
    /// efficiency at one speed over several torques).
    #[inline]
    pub fn at_x(&self, qx: f64) -> AtX<'_> {
        let (i, fx) = locate(&self.x, qx);
        AtX { table: self, i, fx }
    }

    /// The first axis.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The second axis.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The value stored at grid point `(i, j)`.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.z[i * self.y.len() + j]
    }

    /// The same table with every value multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.clone(),
            z: self.z.iter().map(|v| v * k).collect(),
        }
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_peak_product_is_the_parabolas_vertex_or_an_end() {
        // y = 10 - x on [0, 10]: x·y peaks at x = 5 (25), inside the segment.
        let t = Table1D::new(vec![0.0, 10.0], vec![10.0, 0.0]).unwrap();
        assert_eq!(t.peak_product(0.0, 10.0), Some(25.0));
        assert_eq!(
            t.peak_product(0.0, 4.0),
            Some(4.0 * 6.0),
            "the interval's end"
        );
        // Held constant beyond the table: the product rises to the interval's end.
        let flat = Table1D::new(vec![0.0, 1.0], vec![2.0, 2.0]).unwrap();
        assert_eq!(flat.peak_product(0.0, 3.0), Some(6.0));
        assert_eq!(flat.peak_product(2.0, 1.0), None);
    }

    use super::*;

    #[test]
    fn one_d_interpolates_and_holds_the_ends() {
        let t = Table1D::new(vec![0.0, 1.0, 3.0], vec![10.0, 20.0, 0.0]).unwrap();
        assert_eq!(t.eval(0.5), 15.0);
        assert_eq!(t.eval(2.0), 10.0);
        assert_eq!(t.eval(-5.0), 10.0);
        assert_eq!(t.eval(9.0), 0.0);
        assert_eq!(t.eval(1.0), 20.0);
    }

    #[test]
    fn short_axes_of_every_length_locate_as_the_counting_search_did() {
        for len in 2..=66 {
            let x: Vec<f64> = (0..len).map(|k| (k as f64).powf(1.5)).collect();
            let last = x[len - 1];
            for k in -10..=(10 * len as i32 + 10) {
                let q = last * k as f64 / (10.0 * len as f64);
                for q in [q, x[(k.max(0) as usize / 10).min(len - 1)]] {
                    let counted = x[1..len - 1].iter().filter(|&&b| b <= q).count();
                    assert_eq!(at_or_below(&x[1..len - 1], q), counted, "{len} points, {q}");
                }
            }
        }
    }

    #[test]
    fn location_finds_the_segment_on_even_and_uneven_axes() {
        let even: Vec<f64> = (0..50).map(|k| k as f64 * 0.1).collect();
        let uneven: Vec<f64> = (0..50).map(|k| (k as f64).powi(3)).collect();
        for x in [even, uneven] {
            let last = *x.last().unwrap();
            for k in 0..=1000 {
                let q = last * k as f64 / 1000.0;
                let (i, f) = locate(&x, q);
                let want = (x.partition_point(|&b| b <= q) - 1).min(x.len() - 2);
                assert_eq!(i, want, "q = {q}");
                assert!((0.0..=1.0).contains(&f));
            }
            for &b in &x[..x.len() - 1] {
                assert_eq!(locate(&x, b).1, 0.0, "a breakpoint starts its segment");
            }
        }
    }

    #[test]
    fn slopes_are_the_segments_and_nan_arguments_give_nan_not_a_panic() {
        let t = Table1D::new(vec![0.0, 1.0, 3.0], vec![10.0, 20.0, 0.0]).unwrap();
        assert_eq!(t.slope(0.5), 10.0);
        assert_eq!(t.slope(2.0), -10.0);
        assert_eq!(t.slope(-1.0), 0.0);
        assert_eq!(t.slope(4.0), 0.0);
        assert!(t.eval(f64::NAN).is_nan());
        assert!(t.slope(f64::NAN).is_nan());
        let grid = Table2D::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!(grid.eval(f64::NAN, 0.5).is_nan());
        assert!(grid.eval(0.5, f64::NAN).is_nan());
    }

    #[test]
    fn two_d_is_exact_on_bilinear_functions() {
        let x = vec![0.0, 1.0, 4.0];
        let y = vec![-1.0, 2.0];
        let f = |a: f64, b: f64| 3.0 + 2.0 * a - b + 0.5 * a * b;
        let z: Vec<f64> = x
            .iter()
            .flat_map(|&a| y.iter().map(move |&b| f(a, b)))
            .collect();
        let t = Table2D::new(x, y, z).unwrap();
        for (a, b) in [(0.3, 0.0), (2.5, 1.9), (1.0, -1.0), (3.99, 1.5)] {
            assert!((t.eval(a, b) - f(a, b)).abs() < 1e-12);
        }
        assert_eq!(t.eval(10.0, 10.0), f(4.0, 2.0));
    }

    #[test]
    fn long_format_builds_the_same_grid_in_any_row_order() {
        let rows = [
            (1.0, 5.0, 3.0),
            (0.0, 5.0, 1.0),
            (1.0, 6.0, 4.0),
            (0.0, 6.0, 2.0),
        ];
        let xs: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let ys: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let zs: Vec<f64> = rows.iter().map(|r| r.2).collect();
        let t = Table2D::from_long(&xs, &ys, &zs).unwrap();
        assert_eq!(t.at(0, 0), 1.0);
        assert_eq!(t.at(1, 1), 4.0);
        let missing = Table2D::from_long(&xs[..3], &ys[..3], &zs[..3]);
        assert_eq!(missing, Err(TableError::Missing { x: 0.0, y: 6.0 }));
        // A point given twice is refused, not the last row kept.
        let twice = |v: &[f64]| [v, &v[3..]].concat();
        let repeated = Table2D::from_long(&twice(&xs), &twice(&ys), &twice(&zs));
        assert_eq!(
            repeated,
            Err(TableError::Repeated {
                x: 0.0,
                y: 6.0,
                first: 4,
                second: 5
            })
        );
    }

    #[test]
    fn refuses_bad_axes() {
        assert_eq!(
            Table1D::new(vec![0.0], vec![1.0]),
            Err(TableError::TooShort("x"))
        );
        assert!(matches!(
            Table1D::new(vec![0.0, 0.0], vec![1.0, 2.0]),
            Err(TableError::NotIncreasing { at: 1, .. })
        ));
        assert!(matches!(
            Table1D::new(vec![0.0, 1.0], vec![1.0]),
            Err(TableError::Shape { .. })
        ));
    }
}
