//! What every hevesim figure shares: the embedded font (so no system font library is needed),
//! tick labels with only the decimals their axis needs, and writing one drawing as PNG and SVG.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The family name the figures' text uses: DejaVu Sans, embedded.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font under [`FONT`].
pub fn register_font() -> Result<(), String> {
    static DEJAVU: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
    plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU)
        .map_err(|_| "the embedded font is not a valid TrueType font".to_string())
}

/// A tick label with as many decimals as a tenth of the axis span needs.
pub fn tick(v: f64, span: f64) -> String {
    let step = span.abs() / 10.0;
    let decimals = if step > 0.0 {
        (-step.log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        2
    };
    format!("{v:.decimals$}")
}

/// A figure that can be drawn on any plotters backend.
pub trait Drawing {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A plotters error as text.
pub fn plot_err<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing failed: {e:?}")
}

/// Draws `figure` into `<stem>.png` and `<stem>.svg` of `size` pixels; returns both paths.
pub fn both(stem: &Path, size: (u32, u32), figure: &impl Drawing) -> Result<Vec<PathBuf>, String> {
    register_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    figure.draw(BitMapBackend::new(&png, size).into_drawing_area())?;
    figure.draw(SVGBackend::new(&svg, size).into_drawing_area())?;
    Ok(vec![png, svg])
}

/// The axes of every chart: f64 against f64.
pub type Axes = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// The legend every figure draws: white, framed, its labels at `size` pt, at `position`.
pub fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Axes>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, size))
        .position(position)
        .draw()
        .map_err(plot_err)
}

/// The corner (or edge middle) of the plot `x` × `y` where a legend box — about a third wide,
/// a quarter high — covers the fewest of `points`.
pub fn emptiest_corner<'p>(
    points: impl Iterator<Item = &'p (f64, f64)> + Clone,
    x: &Range<f64>,
    y: &Range<f64>,
) -> SeriesLabelPosition {
    use SeriesLabelPosition::*;
    let boxes = [
        (UpperLeft, (0.0, 0.38), (0.72, 1.0)),
        (UpperRight, (0.62, 1.0), (0.72, 1.0)),
        (LowerRight, (0.62, 1.0), (0.0, 0.28)),
        (LowerLeft, (0.0, 0.38), (0.0, 0.28)),
        (UpperMiddle, (0.31, 0.69), (0.72, 1.0)),
        (LowerMiddle, (0.31, 0.69), (0.0, 0.28)),
    ];
    let (w, h) = (x.end - x.start, y.end - y.start);
    let inside = |(fx, fy): ((f64, f64), (f64, f64)), p: &(f64, f64)| {
        let (u, v) = ((p.0 - x.start) / w, (p.1 - y.start) / h);
        (fx.0..=fx.1).contains(&u) && (fy.0..=fy.1).contains(&v)
    };
    boxes
        .into_iter()
        .min_by_key(|(_, fx, fy)| points.clone().filter(|p| inside((*fx, *fy), p)).count())
        .map_or(UpperLeft, |(position, ..)| position)
}
