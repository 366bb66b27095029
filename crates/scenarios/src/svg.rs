//! Minimal SVG figures written by hand (no font file, plotting crate or system library needed;
//! text is left to the viewer's sans-serif): a heat map of the base reactions (Fig 11), the x–y
//! [`Plot`] (time series, spectra, sweeps, log–log scatter), a colour map (Fig 14b) and polar
//! (stereographic) maps of the hemisphere of contact normals ([`polar_map`], Figs 4–5, 15–16).

use std::fmt::Write;

/// Blue–white–red colour for t ∈ [0, 1].
fn colour(t: f64) -> String {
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

/// A grid of `values[iy][ix]` as coloured squares labelled with their values, iy upwards.
pub fn heat_map(title: &str, values: &[Vec<f64>], lo: f64, hi: f64) -> String {
    let n = values.len();
    let cell = 48.0;
    let (w, h) = (n as f64 * cell + 40.0, n as f64 * cell + 70.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<text x="20" y="22" font-size="15">{title}</text>"#);
    for (iy, row) in values.iter().enumerate() {
        for (ix, &v) in row.iter().enumerate() {
            let x = 20.0 + ix as f64 * cell;
            let y = 40.0 + (n - 1 - iy) as f64 * cell;
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let _ = writeln!(
                s,
                r#"<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="{}" stroke="white"/>"#,
                colour(t)
            );
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{v:.2}</text>"#,
                x + cell / 2.0,
                y + cell / 2.0 + 4.0
            );
        }
    }
    let _ = writeln!(
        s,
        r#"<text x="20" y="{}" font-size="11">x →, y ↑; colour from {lo:.2} (blue) to {hi:.2} (red)</text>"#,
        h - 10.0
    );
    s.push_str("</svg>\n");
    s
}

/// How a series of a [`Plot`] is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Markers only.
    Points,
    /// A solid line with markers.
    LinePoints,
    /// A thin translucent line (for many series, e.g. one per particle).
    Faint,
}

/// One series of a [`Plot`]: `y[i]` against `x[i]`; non-finite points are skipped.
#[derive(Clone, Debug)]
pub struct Series<'a> {
    /// Legend entry; empty for none.
    pub label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub mark: Mark,
    /// Colour (any SVG colour); `None` picks the series' colour from the palette.
    pub colour: Option<String>,
    /// Text written beside each point (empty: none).
    pub point_labels: Vec<String>,
}

impl<'a> Series<'a> {
    pub fn new(label: impl Into<String>, x: &'a [f64], y: &'a [f64], mark: Mark) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            mark,
            colour: None,
            point_labels: vec![],
        }
    }

    pub fn colour(mut self, c: impl Into<String>) -> Self {
        self.colour = Some(c.into());
        self
    }
}

/// A line or scatter plot with numbered ticks, optional log axes, shaded x intervals (e.g. pass
/// bands), horizontal reference lines and a legend: the one x–y plot of this crate.
#[derive(Clone, Debug, Default)]
pub struct Plot<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series<'a>>,
    pub shaded: Vec<[f64; 2]>,
    /// Horizontal reference lines (y, label).
    pub hlines: Vec<(f64, String)>,
    pub log_x: bool,
    pub log_y: bool,
    /// Start a linear y axis at 0.
    pub y_from_zero: bool,
    /// Lowest y shown (data units); smaller values are drawn at the bottom edge.
    pub y_min: Option<f64>,
    /// A y value the axis must reach (data units), e.g. to leave room for the labels under the
    /// lowest points.
    pub y_include: Option<f64>,
    /// Lines of text under the plot (notes).
    pub notes: Vec<String>,
}

/// A distinguishable palette (Tableau 10).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#7f7f7f", "#bcbd22",
];

/// A number written compactly for a tick label.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.2e}");
        // 1.00e-5 → 1e-5, 2.50e3 → 2.5e3
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    }
}

/// Ticks at 1, 2 or 5 × 10^k covering [lo, hi] (about `target` of them).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Axis range and ticks (in plotted, i.e. possibly log10, coordinates).
fn axis(
    values: impl Iterator<Item = f64>,
    log: bool,
    from_zero: bool,
    floor: Option<f64>,
) -> (f64, f64, Vec<(f64, String)>) {
    let vs: Vec<f64> = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .map(|v| if log { v.log10() } else { v })
        .collect();
    let (mut lo, mut hi) = vs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if from_zero && !log {
        lo = lo.min(0.0);
    }
    if let Some(f) = floor.filter(|f| !log || *f > 0.0) {
        let f = if log { f.log10() } else { f };
        lo = lo.max(f);
        hi = hi.max(lo);
    }
    if log {
        lo = lo.max(hi - 14.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1e-300) || hi == lo {
        let d = if log { 0.5 } else { 0.5 * hi.abs().max(1e-300) };
        lo -= d;
        hi += d;
    }
    if log {
        if hi - lo >= 1.5 {
            (lo, hi) = (lo.floor(), hi.ceil());
            let step = ((hi - lo) / 8.0).ceil().max(1.0) as usize;
            let ticks = (lo as i64..=hi as i64)
                .step_by(step)
                .map(|t| (t as f64, format!("1e{t}")))
                .collect();
            return (lo, hi, ticks);
        }
        let ticks = nice_ticks(10f64.powf(lo), 10f64.powf(hi), 5)
            .into_iter()
            .filter(|t| *t > 0.0)
            .map(|t| (t.log10(), tick_label(t)))
            .collect();
        return (lo, hi, ticks);
    }
    let pad = 0.04 * (hi - lo);
    if !(from_zero && lo == 0.0) {
        lo -= pad;
    }
    hi += pad;
    let ticks = nice_ticks(lo, hi, 6)
        .into_iter()
        .map(|t| (t, tick_label(t)))
        .collect();
    (lo, hi, ticks)
}

/// Escapes text for SVG.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Plot<'_> {
    /// The figure as a self-contained SVG document.
    pub fn render(&self) -> String {
        let legend: Vec<(usize, &Series)> = self
            .series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.label.is_empty())
            .collect();
        let legend_w = if legend.is_empty() {
            0.0
        } else {
            let chars = legend
                .iter()
                .map(|(_, s)| s.label.chars().count())
                .max()
                .unwrap_or(0);
            40.0 + 6.6 * chars as f64
        };
        let (pw, ph) = (640.0, 380.0);
        let (ml, mt, mb) = (78.0, 44.0, 58.0);
        let w = ml + pw + 20.0 + legend_w;
        let h = mt + ph + mb + 16.0 * self.notes.len() as f64;
        let (x0, x1, xt) = axis(
            self.series.iter().flat_map(|s| s.x.iter().cloned()),
            self.log_x,
            false,
            None,
        );
        let (y0, y1, yt) = axis(
            self.series
                .iter()
                .flat_map(|s| s.y.iter().cloned())
                .chain(self.hlines.iter().map(|l| l.0))
                .chain(self.y_include),
            self.log_y,
            self.y_from_zero,
            self.y_min,
        );
        let tx = |v: f64| if self.log_x { v.log10() } else { v };
        let ty = |v: f64| if self.log_y { v.log10() } else { v };
        let px = |v: f64| ml + (v - x0) / (x1 - x0) * pw;
        let py = |v: f64| {
            mt + ph - (v.clamp(y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0)) - y0) / (y1 - y0) * ph
        };
        let ok = |x: f64, y: f64| {
            x.is_finite() && y.is_finite() && (!self.log_x || x > 0.0) && (!self.log_y || y > 0.0)
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" font-family="sans-serif">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{ml}" y="24" font-size="15">{}</text>"#,
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            r#"<clipPath id="plotarea"><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}"/></clipPath>"#
        );
        for b in &self.shaded {
            let (a, z) = (px(tx(b[0])).max(ml), px(tx(b[1])).min(ml + pw));
            if z > a {
                let _ = writeln!(
                    s,
                    r#"<rect x="{a:.1}" y="{mt}" width="{:.1}" height="{ph}" fill="rgb(200,225,250)"/>"#,
                    (z - a).max(0.5)
                );
            }
        }
        // Grid and ticks.
        for (t, l) in &xt {
            let x = px(*t);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{mt}" x2="{x:.1}" y2="{}" stroke="#e4e4e4"/><text x="{x:.1}" y="{}" font-size="11" text-anchor="middle">{l}</text>"##,
                mt + ph,
                mt + ph + 15.0
            );
        }
        for (t, l) in &yt {
            let y = py(*t);
            let _ = writeln!(
                s,
                r##"<line x1="{ml}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{}" y="{:.1}" font-size="11" text-anchor="end">{l}</text>"##,
                ml + pw,
                ml - 4.0,
                y + 4.0
            );
        }
        let _ = writeln!(
            s,
            r#"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        for (v, label) in &self.hlines {
            if !ok(1.0, *v) {
                continue;
            }
            let y = py(ty(*v));
            let _ = writeln!(
                s,
                r##"<line x1="{ml}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#555" stroke-dasharray="2,3"/><text x="{}" y="{:.1}" font-size="10" fill="#555" text-anchor="end">{}</text>"##,
                ml + pw,
                ml + pw - 4.0,
                y - 3.0,
                esc(label)
            );
        }
        let _ = writeln!(s, r#"<g clip-path="url(#plotarea)">"#);
        let mut placed: Vec<(f64, f64, f64)> = vec![];
        for (k, ser) in self.series.iter().enumerate() {
            let colour = ser.colour.clone().unwrap_or_else(|| {
                if ser.mark == Mark::Faint {
                    format!("hsl({},60%,45%)", (k * 47) % 360)
                } else {
                    PALETTE[k % PALETTE.len()].to_string()
                }
            });
            let pts: Vec<(f64, f64, usize)> = ser
                .x
                .iter()
                .zip(ser.y)
                .enumerate()
                .filter(|(_, (x, y))| ok(**x, **y))
                .map(|(i, (x, y))| (px(tx(*x)), py(ty(*y)), i))
                .collect();
            let stroke = match ser.mark {
                Mark::Line | Mark::LinePoints => format!(r#"stroke="{colour}" stroke-width="1.5""#),
                Mark::Dashed => {
                    format!(r#"stroke="{colour}" stroke-width="1.2" stroke-dasharray="5,3""#)
                }
                Mark::Faint => format!(r#"stroke="{colour}" stroke-width="0.6" opacity="0.6""#),
                Mark::Points => String::new(),
            };
            if !stroke.is_empty() && pts.len() > 1 {
                let mut p = String::new();
                for (x, y, _) in &pts {
                    let _ = write!(p, "{x:.1},{y:.1} ");
                }
                let _ = writeln!(s, r#"<polyline points="{p}" fill="none" {stroke}/>"#);
            }
            if matches!(ser.mark, Mark::Points | Mark::LinePoints) {
                for (x, y, _) in &pts {
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{x:.1}" cy="{y:.1}" r="3.5" fill="{colour}" stroke="white" stroke-width="0.5"/>"#
                    );
                }
            }
            for (x, y, i) in &pts {
                if let Some(l) = ser.point_labels.get(*i).filter(|l| !l.is_empty()) {
                    // Greedy placement: move down past labels already written where they overlap.
                    let (lx, lw) = (x + 6.0, 5.6 * l.chars().count() as f64);
                    let mut ly = y - 5.0;
                    while placed
                        .iter()
                        .any(|(px, py, pw)| (ly - py).abs() < 11.0 && lx < px + pw && *px < lx + lw)
                    {
                        ly += 11.0;
                    }
                    placed.push((lx, ly, lw));
                    let _ = writeln!(
                        s,
                        r#"<text x="{lx:.1}" y="{ly:.1}" font-size="10" fill="{colour}">{}</text>"#,
                        esc(l)
                    );
                }
            }
        }
        s.push_str("</g>\n");
        // Legend.
        for (row, (k, ser)) in legend.iter().enumerate() {
            let colour = ser
                .colour
                .clone()
                .unwrap_or_else(|| PALETTE[k % PALETTE.len()].to_string());
            let (lx, ly) = (ml + pw + 16.0, mt + 8.0 + 18.0 * row as f64);
            let dash = if ser.mark == Mark::Dashed {
                r#" stroke-dasharray="5,3""#
            } else {
                ""
            };
            if ser.mark != Mark::Points {
                let _ = writeln!(
                    s,
                    r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="1.5"{dash}/>"#,
                    lx + 24.0
                );
            }
            if matches!(ser.mark, Mark::Points | Mark::LinePoints) {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{}" cy="{ly}" r="3.5" fill="{colour}"/>"#,
                    lx + 12.0
                );
            }
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" font-size="11">{}</text>"#,
                lx + 30.0,
                ly + 4.0,
                esc(&ser.label)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{}</text>"#,
            ml + pw / 2.0,
            mt + ph + 36.0,
            esc(&self.x_label)
        );
        let yc = mt + ph / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="18" y="{yc}" font-size="12" transform="rotate(-90 18 {yc})" text-anchor="middle">{}</text>"#,
            esc(&self.y_label)
        );
        for (i, n) in self.notes.iter().enumerate() {
            let _ = writeln!(
                s,
                r##"<text x="{ml}" y="{}" font-size="11" fill="#333">{}</text>"##,
                mt + ph + 56.0 + 16.0 * i as f64,
                esc(n)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

/// A plot of several unlabelled lines with optional log-y and shaded x intervals (pass bands): a
/// shorthand for [`Plot`].
pub fn xy_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(&[f64], &[f64])],
    shaded: &[[f64; 2]],
    log_y: bool,
) -> String {
    Plot {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series: lines
            .iter()
            .map(|(x, y)| Series::new("", x, y, Mark::Line))
            .collect(),
        shaded: shaded.to_vec(),
        log_y,
        ..Plot::default()
    }
    .render()
}

/// The stereographic projection of §5.2.1: the direction (α, β) is drawn at
/// tan(β/2) (cos α, sin α), so the hemisphere β ≤ π/2 fills the unit disk.
pub fn stereographic(alpha: f64, beta: f64) -> (f64, f64) {
    let r = (0.5 * beta).tan();
    (r * alpha.cos(), r * alpha.sin())
}

/// The inverse of [`stereographic`]: (α, β) of the point (x, y), α ∈ (−π, π].
pub fn inverse_stereographic(x: f64, y: f64) -> (f64, f64) {
    (y.atan2(x), 2.0 * x.hypot(y).atan())
}

/// One square of a polar raster: column `ix` and row `iy` (upwards) of an n × n grid over
/// [−1, 1]², and the direction sampled for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarCell {
    pub ix: usize,
    pub iy: usize,
    pub alpha: f64,
    pub beta: f64,
}

/// The squares of an n × n raster over [−1, 1]² that meet the unit disk, each sampled at its
/// centre, or, for a centre outside the disk, at a point of the square on the rim (β = π/2). The
/// squares cover the closed disk.
pub fn polar_raster(n: usize) -> Vec<PolarCell> {
    let h = 2.0 / n as f64;
    let mut cells = vec![];
    for iy in 0..n {
        for ix in 0..n {
            let (cx, cy) = (-1.0 + (ix as f64 + 0.5) * h, -1.0 + (iy as f64 + 0.5) * h);
            // Nearest point of the square to the origin: inside the disk iff the square meets it.
            let nx = cx.abs() - 0.5 * h;
            let ny = cy.abs() - 0.5 * h;
            if nx.max(0.0).hypot(ny.max(0.0)) > 1.0 {
                continue;
            }
            let (x, y) = if cx.hypot(cy) > 1.0 {
                // Where the segment from the centre to the square's point nearest the origin
                // (inside the disk) crosses the rim: a point of the square with β = π/2.
                let (qx, qy) = (cx.signum() * nx.max(0.0), cy.signum() * ny.max(0.0));
                let (dx, dy) = (qx - cx, qy - cy);
                let (a, b, c) = (
                    dx * dx + dy * dy,
                    2.0 * (cx * dx + cy * dy),
                    cx * cx + cy * cy - 1.0,
                );
                let t = (-b - (b * b - 4.0 * a * c).max(0.0).sqrt()) / (2.0 * a);
                let (x, y) = (cx + t * dx, cy + t * dy);
                let r = x.hypot(y);
                (x / r, y / r)
            } else {
                (cx, cy)
            };
            let (alpha, beta) = inverse_stereographic(x, y);
            cells.push(PolarCell {
                ix,
                iy,
                alpha,
                beta: beta.min(std::f64::consts::FRAC_PI_2),
            });
        }
    }
    cells
}

/// A colour scale of a polar figure.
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

/// One disk of a polar figure: a value per cell of `raster` (`NaN`: failed, drawn grey).
#[derive(Clone, Debug)]
pub struct PolarPanel<'a> {
    pub title: String,
    pub raster: &'a [PolarCell],
    pub values: Vec<f64>,
    /// Index into the figure's scales.
    pub scale: usize,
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

/// Polar (stereographic) maps of the hemisphere of contact normals (§5.2.1, Figs 4–5, 15–16):
/// the panels side by side, each a raster of squares clipped to the unit disk, with the α = 0
/// and α = π/2 directions marked. With one scale, one vertical colour bar on the right is shared
/// by all panels; with several, each panel has a horizontal bar under it. n is the raster size
/// (squares per diameter).
pub fn polar_map(title: &str, panels: &[PolarPanel], scales: &[ColourScale], n: usize) -> String {
    let d = 230.0;
    let gap = 34.0;
    let shared = scales.len() == 1;
    let top = 60.0;
    let w = 20.0 + panels.len() as f64 * (d + gap) + if shared { 110.0 } else { 0.0 };
    let h = top + d + if shared { 40.0 } else { 90.0 };
    let cell = d / n as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="20" y="24" font-size="15">{}</text>"#,
        esc(title)
    );
    let _ = writeln!(
        s,
        r#"<defs><rect id="px" width="1.03" height="1.03"/></defs>"#
    );
    let t_of = |sc: &ColourScale, v: f64| {
        if sc.hi > sc.lo {
            (v - sc.lo) / (sc.hi - sc.lo)
        } else {
            0.5
        }
    };
    for (k, p) in panels.iter().enumerate() {
        let ox = 20.0 + k as f64 * (d + gap);
        let (cx, cy) = (ox + d / 2.0, top + d / 2.0);
        let _ = writeln!(
            s,
            r#"<text x="{cx}" y="{}" font-size="13" text-anchor="middle">{}</text>"#,
            top - 10.0,
            esc(&p.title)
        );
        let _ = writeln!(
            s,
            r#"<clipPath id="disk{k}"><circle cx="{cx}" cy="{cy}" r="{}"/></clipPath><g clip-path="url(#disk{k})"><g transform="translate({ox} {top}) scale({cell:.4})">"#,
            d / 2.0
        );
        let sc = &scales[p.scale.min(scales.len() - 1)];
        // Squares in raster units, one shared (slightly oversized, seamless) square reused.
        for (c, v) in p.raster.iter().zip(&p.values) {
            let fill = if v.is_finite() {
                viridis(t_of(sc, *v))
            } else {
                FAILED.into()
            };
            let _ = writeln!(
                s,
                r##"<use href="#px" x="{}" y="{}" fill="{fill}"/>"##,
                c.ix,
                n - 1 - c.iy
            );
        }
        s.push_str("</g></g>\n");
        let _ = writeln!(
            s,
            r#"<circle cx="{cx}" cy="{cy}" r="{}" fill="none" stroke="black"/>"#,
            d / 2.0
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="10">α=0</text><text x="{}" y="{}" font-size="10" text-anchor="middle">α=π/2</text>"#,
            ox + d + 2.0,
            cy + 4.0,
            cx,
            top - 0.5
        );
        if !shared {
            colour_bar_h(&mut s, sc, ox + 15.0, top + d + 20.0, d - 30.0);
        }
    }
    if shared {
        colour_bar_v(&mut s, &scales[0], w - 100.0, top, d);
    }
    let _ = writeln!(
        s,
        r#"<text x="20" y="{}" font-size="10" fill="gray">stereographic: direction (α, β) at tan(β/2)(cos α, sin α); centre β = 0, rim β = π/2; grey: no solution</text>"#,
        h - 6.0
    );
    s.push_str("</svg>\n");
    s
}

fn bar_ticks(sc: &ColourScale) -> Vec<f64> {
    nice_ticks(sc.lo, sc.hi, 4)
}

fn colour_bar_v(s: &mut String, sc: &ColourScale, x: f64, y: f64, len: f64) {
    let k = 64;
    for i in 0..k {
        let t = (i as f64 + 0.5) / k as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{:.2}" width="16" height="{:.2}" fill="{}"/>"#,
            y + len * (1.0 - (i + 1) as f64 / k as f64),
            len / k as f64 + 0.3,
            viridis(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{x}" y="{y}" width="16" height="{len}" fill="none" stroke="black"/>"#
    );
    for t in bar_ticks(sc) {
        let yy = y + len * (1.0 - (t - sc.lo) / (sc.hi - sc.lo));
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{yy:.1}" x2="{}" y2="{yy:.1}" stroke="black"/><text x="{}" y="{:.1}" font-size="10">{}</text>"#,
            x + 16.0,
            x + 20.0,
            x + 22.0,
            yy + 3.5,
            tick_label(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{}</text>"#,
        x + 8.0,
        y + len + 18.0,
        esc(&sc.label)
    );
}

fn colour_bar_h(s: &mut String, sc: &ColourScale, x: f64, y: f64, len: f64) {
    let k = 64;
    for i in 0..k {
        let t = (i as f64 + 0.5) / k as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{y}" width="{:.2}" height="12" fill="{}"/>"#,
            x + len * i as f64 / k as f64,
            len / k as f64 + 0.3,
            viridis(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{x}" y="{y}" width="{len}" height="12" fill="none" stroke="black"/>"#
    );
    for t in bar_ticks(sc) {
        let xx = x + len * (t - sc.lo) / (sc.hi - sc.lo);
        let _ = writeln!(
            s,
            r#"<line x1="{xx:.1}" y1="{}" x2="{xx:.1}" y2="{}" stroke="black"/><text x="{xx:.1}" y="{}" font-size="10" text-anchor="middle">{}</text>"#,
            y + 12.0,
            y + 16.0,
            y + 27.0,
            tick_label(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{}</text>"#,
        x + len / 2.0,
        y + 42.0,
        esc(&sc.label)
    );
}

/// A colour map of `z[col][row]` (log10 shown) over x columns and y rows (y upwards), with
/// polylines drawn over it (e.g. analytic band edges): Fig 14b.
pub fn colour_map(
    title: &str,
    x: &[f64],
    y: &[f64],
    z: &[Vec<f64>],
    overlay: &[Vec<f64>],
) -> String {
    let (w, h, m) = (760.0, 460.0, 64.0);
    let lz: Vec<Vec<f64>> = z
        .iter()
        .map(|c| c.iter().map(|v| v.max(1e-300).log10()).collect())
        .collect();
    let zmax = lz
        .iter()
        .flatten()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    let zmin = zmax - 8.0;
    let (x0, x1) = (x[0], *x.last().unwrap());
    let (y0, y1) = (y[0], *y.last().unwrap());
    let cw = (w - 2.0 * m) / x.len() as f64;
    let ch = (h - 2.0 * m) / y.len() as f64;
    let px = |v: f64| m + (v - x0) / (x1 - x0).max(1e-300) * (w - 2.0 * m - cw) + 0.5 * cw;
    let py = |v: f64| h - m - (v - y0) / (y1 - y0).max(1e-300) * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<text x="{m}" y="24" font-size="15">{title}</text>"#);
    for (i, col) in lz.iter().enumerate() {
        for (j, v) in col.iter().enumerate() {
            let t = ((v - zmin) / (zmax - zmin)).clamp(0.0, 1.0);
            let g = (255.0 * (1.0 - t)) as u8;
            let _ = writeln!(
                s,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.2}" fill="rgb({g},{g},255)"/>"#,
                m + i as f64 * cw,
                h - m - (j + 1) as f64 * ch,
                cw + 0.5,
                ch + 0.3
            );
        }
    }
    for line in overlay {
        let mut pts = String::new();
        for (xi, yi) in x.iter().zip(line) {
            if yi.is_finite() {
                let _ = write!(pts, "{:.1},{:.1} ", px(*xi), py(*yi));
            }
        }
        let _ = writeln!(
            s,
            r#"<polyline points="{pts}" fill="none" stroke="orange" stroke-width="1.5"/>"#
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">ψ/π: {x0:.2} … {x1:.2}; colour log10 PSD over 8 decades; lines: analytic band edges</text>"#,
        w / 2.0,
        h - 22.0
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" font-size="12" transform="rotate(-90 16 {})" text-anchor="middle">f (Hz): {y0:.0} … {y1:.0}</text>"#,
        h / 2.0,
        h / 2.0
    );
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Checks that every element opened is closed, in order (a minimal XML well-formedness check:
    /// tags balance, attributes are quoted, no stray '<' or '&').
    fn well_formed(svg: &str) -> Result<(), String> {
        let mut stack: Vec<String> = vec![];
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            let text = &rest[..i];
            if text.contains('>') {
                return Err(format!("stray '>' in text {text:?}"));
            }
            for (k, _) in text.match_indices('&') {
                let t = &text[k..];
                if !["&amp;", "&lt;", "&gt;"].iter().any(|e| t.starts_with(e)) {
                    return Err(format!("unescaped '&' in {text:?}"));
                }
            }
            let j = rest[i..].find('>').ok_or("unterminated tag")? + i;
            let tag = &rest[i + 1..j];
            if tag.contains('<') {
                return Err(format!("'<' inside tag {tag:?}"));
            }
            if tag.matches('"').count() % 2 != 0 {
                return Err(format!("unbalanced quotes in {tag:?}"));
            }
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack
                    .pop()
                    .ok_or(format!("closing {name} with nothing open"))?;
                if open != name.trim() {
                    return Err(format!("closing {name} but {open} is open"));
                }
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().ok_or("empty tag")?;
                stack.push(name.to_string());
            }
            rest = &rest[j + 1..];
        }
        if !rest.trim().is_empty() {
            return Err(format!("text after the root: {rest:?}"));
        }
        match stack.as_slice() {
            [] => Ok(()),
            s => Err(format!("unclosed {s:?}")),
        }
    }

    #[test]
    fn the_checker_rejects_broken_svg() {
        assert!(well_formed("<svg><g></svg>").is_err());
        assert!(well_formed("<svg><text>a < b</text></svg>").is_err());
        assert!(well_formed("<svg><text>a & b</text></svg>").is_err());
        assert!(well_formed(r#"<svg a="1><rect/></svg>"#).is_err());
        assert!(well_formed("<svg><g><rect/></g><text>a &amp; b</text></svg>").is_ok());
    }

    #[test]
    fn stereographic_projection_maps_the_hemisphere_onto_the_unit_disk() {
        // Closed forms: β = 0 → centre, β = π/2 → radius tan(π/4) = 1, β = π/3 → tan(π/6) = 1/√3.
        assert_eq!(stereographic(1.0, 0.0), (0.0, 0.0));
        for k in 0..12 {
            let a = -PI + 0.3 + TAU_12 * k as f64;
            let (x, y) = stereographic(a, FRAC_PI_2);
            assert!((x.hypot(y) - 1.0).abs() < 1e-15);
            assert!((y.atan2(x) - a).abs() < 1e-12);
            let (x, y) = stereographic(a, PI / 3.0);
            assert!((x.hypot(y) - 1.0 / 3f64.sqrt()).abs() < 1e-15);
            let (a2, b2) = inverse_stereographic(x, y);
            assert!((a2 - a).abs() < 1e-12 && (b2 - PI / 3.0).abs() < 1e-12);
        }
    }
    const TAU_12: f64 = std::f64::consts::TAU / 12.0;

    #[test]
    fn the_raster_covers_the_disk_and_only_meets_it() {
        for n in [7, 21, 41] {
            let cells = polar_raster(n);
            let h = 2.0 / n as f64;
            let mut have = vec![false; n * n];
            for c in &cells {
                have[c.iy * n + c.ix] = true;
                assert!(c.beta >= 0.0 && c.beta <= FRAC_PI_2);
                // The sampled direction lies in (or on the rim nearest to) the square.
                let (x, y) = stereographic(c.alpha, c.beta);
                let (cx, cy) = (
                    -1.0 + (c.ix as f64 + 0.5) * h,
                    -1.0 + (c.iy as f64 + 0.5) * h,
                );
                assert!((x - cx).abs() <= 0.5 * h + 1e-12 && (y - cy).abs() <= 0.5 * h + 1e-12);
            }
            // Points of the closed disk, on a fine grid and on the rim, all fall in a raster square.
            let m = 400;
            for i in 0..=m {
                for j in 0..=m {
                    let (x, y) = (
                        -1.0 + 2.0 * i as f64 / m as f64,
                        -1.0 + 2.0 * j as f64 / m as f64,
                    );
                    if x.hypot(y) > 1.0 {
                        continue;
                    }
                    let ix = (((x + 1.0) / h) as usize).min(n - 1);
                    let iy = (((y + 1.0) / h) as usize).min(n - 1);
                    assert!(have[iy * n + ix], "n = {n}: ({x}, {y}) uncovered");
                }
            }
            // The disk's area is π; the squares' total is at least that and, for n = 41, close.
            let area = cells.len() as f64 * h * h;
            assert!(area >= PI, "{area}");
            if n == 41 {
                assert!(area < PI * 1.12, "{area}");
            }
        }
    }

    #[test]
    fn polar_map_and_plot_are_well_formed_svg() {
        let raster = polar_raster(9);
        let values: Vec<f64> = raster.iter().map(|c| c.beta.cos()).collect();
        let mut with_nan = values.clone();
        with_nan[0] = f64::NAN;
        let panels = [
            PolarPanel {
                title: "cos β <&>".into(),
                raster: &raster,
                values: values.clone(),
                scale: 0,
            },
            PolarPanel {
                title: "with a failure".into(),
                raster: &raster,
                values: with_nan,
                scale: 0,
            },
        ];
        let one = [ColourScale::spanning(values.iter().cloned(), "F (mN)")];
        let svg = polar_map("test & check", &panels, &one, 9);
        well_formed(&svg).unwrap();
        assert_eq!(svg.matches("<svg").count(), 1);
        // One square per raster cell and panel, and the 64 steps of the colour bar.
        assert_eq!(svg.matches("<use ").count(), 2 * raster.len());
        assert!(svg.matches("<rect").count() >= 64);
        assert!(svg.contains(FAILED), "the failed cell is grey");
        let two = [
            one[0].clone(),
            ColourScale {
                lo: 0.0,
                hi: 2.0,
                label: "e".into(),
            },
        ];
        let panels2 = [
            panels[0].clone(),
            PolarPanel {
                scale: 1,
                ..panels[1].clone()
            },
        ];
        well_formed(&polar_map("two scales", &panels2, &two, 9)).unwrap();
        let x = [1.0, 10.0, 100.0];
        let y = [1e-5, f64::NAN, 1e-2];
        let p = Plot {
            title: "log & log".into(),
            series: vec![
                Series {
                    point_labels: vec!["a<b".into(), String::new(), "c".into()],
                    ..Series::new("first", &x, &y, Mark::Points)
                },
                Series::new("", &x, &[3.0, 2.0, 1.0], Mark::Dashed),
            ],
            hlines: vec![(1e-3, "0.1%".into())],
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        well_formed(&p.render()).unwrap();
        well_formed(&xy_plot("t", "x", "y", &[(&x, &x)], &[[2.0, 5.0]], false)).unwrap();
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = nice_ticks(3.7, 9.2, 6);
        assert_eq!(t, vec![4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(2.5e-5), "2.5e-5");
        assert_eq!(tick_label(120.0), "120");
    }
}
