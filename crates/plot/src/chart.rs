//! The x–y [`Plot`]: line charts, scatter plots and log–log charts.

use std::fmt::Write;

use crate::axes::axis;
use crate::colour::PALETTE;
use crate::esc;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::well_formed;

    #[test]
    fn plots_are_well_formed_svg() {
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
}
