//! Rectangular rasters: a labelled heat map and a colour map with overlaid lines.

use std::fmt::Write;

use crate::colour::blue_white_red;
use crate::esc;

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
    let _ = writeln!(
        s,
        r#"<text x="20" y="22" font-size="15">{}</text>"#,
        esc(title)
    );
    for (iy, row) in values.iter().enumerate() {
        for (ix, &v) in row.iter().enumerate() {
            let x = 20.0 + ix as f64 * cell;
            let y = 40.0 + (n - 1 - iy) as f64 * cell;
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let _ = writeln!(
                s,
                r#"<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="{}" stroke="white"/>"#,
                blue_white_red(t)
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

/// What the axes, the colour and the overlaid lines of a [`colour_map`] show; written in its
/// captions as `"{x}: x0 … x1; colour log10 {z} over 8 decades; lines: {lines}"` under the map
/// (x range to 2 decimals) and `"{y}: y0 … y1"` along its left edge (y range to integers).
#[derive(Clone, Copy, Debug)]
pub struct MapLabels<'a> {
    pub x: &'a str,
    pub y: &'a str,
    pub z: &'a str,
    pub lines: &'a str,
}

/// A colour map of `z[col][row]` (log10 shown, over the 8 decades below its largest value) over
/// x columns and y rows (y upwards), with polylines `overlay[k][col]` drawn over it (e.g. a
/// spectrum against a parameter, with the analytic band edges).
pub fn colour_map(
    title: &str,
    labels: MapLabels,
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
    let _ = writeln!(
        s,
        r#"<text x="{m}" y="24" font-size="15">{}</text>"#,
        esc(title)
    );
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
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{}: {x0:.2} … {x1:.2}; colour log10 {} over 8 decades; lines: {}</text>"#,
        w / 2.0,
        h - 22.0,
        esc(labels.x),
        esc(labels.z),
        esc(labels.lines)
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" font-size="12" transform="rotate(-90 16 {})" text-anchor="middle">{}: {y0:.0} … {y1:.0}</text>"#,
        h / 2.0,
        h / 2.0,
        esc(labels.y)
    );
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::well_formed;

    #[test]
    fn heat_and_colour_maps_are_well_formed_svg() {
        let v = vec![vec![1.0, 2.0], vec![3.0, 4.0]];
        let svg = heat_map("a & b", &v, 1.0, 4.0);
        well_formed(&svg).unwrap();
        assert_eq!(svg.matches("<rect").count(), 4);
        let (x, y) = ([0.0, 0.5, 1.0], [10.0, 20.0]);
        let z = vec![vec![1.0, 1e-3]; 3];
        let labels = MapLabels {
            x: "a",
            y: "b (m)",
            z: "c & d",
            lines: "e",
        };
        let svg = colour_map("map <&>", labels, &x, &y, &z, &[vec![12.0, f64::NAN, 15.0]]);
        well_formed(&svg).unwrap();
        assert_eq!(svg.matches("<rect").count(), 6);
    }
}
