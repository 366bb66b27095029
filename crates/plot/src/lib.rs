//! # svg-plot
//!
//! Minimal SVG figures written by hand: no font file, plotting crate or system library is needed,
//! and text is left to the viewer's sans-serif. Every function returns a self-contained SVG
//! document as a `String`; the output depends only on the inputs, so figures are reproducible
//! byte for byte.
//!
//! - [`chart`]: the x–y [`Plot`] (time series, spectra, sweeps, log–log scatter) and its
//!   shorthand [`xy_plot`];
//! - [`axes`]: axis ranges and round tick values;
//! - [`grid`]: a labelled [`heat_map`] and a log-scale [`colour_map`] with overlaid lines;
//! - [`polar`]: [`polar_map`], rasters of squares clipped to the unit disk (e.g. a hemisphere of
//!   directions in stereographic projection);
//! - [`colour`]: the palette, viridis and the diverging map, and [`ColourScale`].
//!
//! This crate knows nothing of the physics: callers pass numbers and labels.
//!
//! ```
//! use svg_plot::{Mark, Plot, Series};
//!
//! let t = [0.0, 1.0, 2.0, 3.0];
//! let y = [0.0, 1.0, 4.0, 9.0];
//! let svg: String = Plot {
//!     title: "y = t²".into(),
//!     x_label: "t (s)".into(),
//!     y_label: "y (m)".into(),
//!     series: vec![Series::new("data", &t, &y, Mark::LinePoints)],
//!     ..Default::default()
//! }
//! .render();
//! assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
//! ```

pub mod axes;
pub mod chart;
pub mod colour;
pub mod grid;
pub mod polar;

#[cfg(test)]
mod check;

pub use axes::{nice_ticks, tick_label};
pub use chart::{xy_plot, Mark, Plot, Series};
pub use colour::{blue_white_red, viridis, ColourScale, FAILED, PALETTE};
pub use grid::{colour_map, heat_map, MapLabels};
pub use polar::{polar_map, PolarPanel};

/// Escapes text for SVG.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
