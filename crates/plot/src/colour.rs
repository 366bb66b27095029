//! Colours: a diverging map, a palette for series, viridis for values, and the scale a colour
//! bar shows.

/// A diverging blue–white–red colour for t ∈ [0, 1] (clamped), as `rgb(r,g,b)`.
pub fn blue_white_red(t: f64) -> String {
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 0.5 {
        let s = t / 0.5;
        (40.0 + 215.0 * s, 90.0 + 165.0 * s, 200.0 + 55.0 * s)
    } else {
        let s = (t - 0.5) / 0.5;
        (255.0, 255.0 - 175.0 * s, 255.0 - 195.0 * s)
    };
    format!("rgb({:.0},{:.0},{:.0})", r, g, b)
}

/// A distinguishable palette (Tableau 10).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#7f7f7f", "#bcbd22",
];

/// A colour scale: the range of values a colour bar spans, and its label.
#[derive(Clone, Debug)]
pub struct ColourScale {
    pub lo: f64,
    pub hi: f64,
    /// Quantity and unit, written on the colour bar.
    pub label: String,
}

impl ColourScale {
    /// The range of the finite values given.
    pub fn spanning(values: impl Iterator<Item = f64>, label: impl Into<String>) -> Self {
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        Self {
            lo,
            hi,
            label: label.into(),
        }
    }
}

/// The colour of a cell without a value.
pub const FAILED: &str = "#a0a0a0";

/// A sequential colour map (viridis, piecewise linear through 6 of its colours) for t ∈ [0, 1].
pub fn viridis(t: f64) -> String {
    const C: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let u = t * 5.0;
    let k = (u.floor() as usize).min(4);
    let f = u - k as f64;
    let c: Vec<f64> = (0..3)
        .map(|i| C[k][i] + f * (C[k + 1][i] - C[k][i]))
        .collect();
    format!(
        "#{:02x}{:02x}{:02x}",
        c[0].round() as u8,
        c[1].round() as u8,
        c[2].round() as u8
    )
}
