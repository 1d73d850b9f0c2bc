//! What every hevesim figure shares: the embedded font (so no system font library is needed),
//! tick labels with only the decimals their axis needs, and writing one drawing as PNG and SVG.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The family name the figures' text uses: DejaVu Sans, embedded.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font under [`FONT`].
pub fn register_font() -> Result<(), String> {
    static DEJAVU: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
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
