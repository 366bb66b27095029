//! Minimal SVG figures written by hand (no font or system library needed): a heat map of the base
//! reactions (Fig 11) and line plots of time series (Fig 10b).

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

/// Line plot of several series sharing x (`x`, `series[k][i]`), with axis labels.
pub fn line_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    series: &[Vec<f64>],
) -> String {
    let (w, h, m) = (720.0, 420.0, 60.0);
    let (x0, x1) = (
        x.first().copied().unwrap_or(0.0),
        x.last().copied().unwrap_or(1.0),
    );
    let ymax = series
        .iter()
        .flatten()
        .cloned()
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    let px = |v: f64| m + (v - x0) / (x1 - x0).max(1e-300) * (w - 2.0 * m);
    let py = |v: f64| h - m - v / ymax * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<text x="{m}" y="24" font-size="15">{title}</text>"#);
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{m}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        w - 2.0 * m,
        h - 2.0 * m
    );
    for (k, ys) in series.iter().enumerate() {
        let mut pts = String::new();
        for (xi, yi) in x.iter().zip(ys) {
            let _ = write!(pts, "{:.1},{:.1} ", px(*xi), py(*yi));
        }
        let hue = (k * 47) % 360;
        let _ = writeln!(
            s,
            r#"<polyline points="{pts}" fill="none" stroke="hsl({hue},60%,45%)" stroke-width="0.6" opacity="0.6"/>"#
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{x_label}: {x0:.3e} … {x1:.3e}</text>"#,
        w / 2.0,
        h - 20.0
    );
    let _ = writeln!(
        s,
        r#"<text x="14" y="{}" font-size="12" transform="rotate(-90 14 {})" text-anchor="middle">{y_label} (0 … {ymax:.2})</text>"#,
        h / 2.0,
        h / 2.0
    );
    s.push_str("</svg>\n");
    s
}

/// A plot with optional log-y, shaded x-intervals (pass bands) and several polylines.
pub fn xy_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(&[f64], &[f64])],
    shaded: &[[f64; 2]],
    log_y: bool,
) -> String {
    let (w, h, m) = (760.0, 440.0, 64.0);
    let tr = |v: f64| if log_y { v.max(1e-300).log10() } else { v };
    let xs = lines.iter().flat_map(|l| l.0.iter().cloned());
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let ys: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|v| tr(*v)))
        .filter(|v| v.is_finite())
        .collect();
    let (mut y0, y1) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if log_y {
        y0 = y0.max(y1 - 12.0);
    }
    let px = |v: f64| m + (v - x0) / (x1 - x0).max(1e-300) * (w - 2.0 * m);
    let py = |v: f64| h - m - (tr(v).max(y0) - y0) / (y1 - y0).max(1e-300) * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<text x="{m}" y="24" font-size="15">{title}</text>"#);
    for b in shaded {
        let (a, z) = (px(b[0].max(x0)), px(b[1].min(x1)));
        let _ = writeln!(
            s,
            r#"<rect x="{a:.1}" y="{m}" width="{:.1}" height="{}" fill="rgb(200,225,250)"/>"#,
            (z - a).max(0.5),
            h - 2.0 * m
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{m}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        w - 2.0 * m,
        h - 2.0 * m
    );
    for (k, (x, y)) in lines.iter().enumerate() {
        let mut pts = String::new();
        for (xi, yi) in x.iter().zip(y.iter()) {
            if yi.is_finite() {
                let _ = write!(pts, "{:.1},{:.1} ", px(*xi), py(*yi));
            }
        }
        let hue = (k * 67 + 10) % 360;
        let _ = writeln!(
            s,
            r#"<polyline points="{pts}" fill="none" stroke="hsl({hue},70%,40%)" stroke-width="1.2"/>"#
        );
    }
    let ylab = if log_y {
        format!("log10 {y_label}: {y0:.1} … {y1:.1}")
    } else {
        format!("{y_label}: {y0:.3e} … {y1:.3e}")
    };
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{x_label}: {x0:.3e} … {x1:.3e}</text>"#,
        w / 2.0,
        h - 22.0
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" font-size="12" transform="rotate(-90 16 {})" text-anchor="middle">{ylab}</text>"#,
        h / 2.0,
        h / 2.0
    );
    s.push_str("</svg>\n");
    s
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
