//! Polar maps: rasters of squares clipped to the unit disk, side by side, with colour bars.

use std::fmt::Write;

use crate::axes::{nice_ticks, tick_label};
use crate::colour::{viridis, ColourScale, FAILED};
use crate::esc;

/// One disk of a polar figure: a value per square of `squares` (`NaN`: failed, drawn grey).
#[derive(Clone, Debug)]
pub struct PolarPanel<'a> {
    pub title: String,
    /// The squares drawn, as (column `ix`, row `iy` counted upwards) of the figure's n × n raster
    /// over [−1, 1]²; squares outside the unit disk are clipped.
    pub squares: &'a [(usize, usize)],
    /// One value per square.
    pub values: Vec<f64>,
    /// Index into the figure's scales.
    pub scale: usize,
}

/// Polar maps of the hemisphere of directions, drawn in its stereographic projection onto the unit
/// disk (the caption says so; the projection and the raster's sampling belong to the caller): the
/// panels side by side, each a raster of squares clipped to the unit disk, with the α = 0 and
/// α = π/2 directions marked. With one scale, one vertical colour bar on the right is shared by
/// all panels; with several, each panel has a horizontal bar under it. n is the raster size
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
        for (&(ix, iy), v) in p.squares.iter().zip(&p.values) {
            let fill = if v.is_finite() {
                viridis(t_of(sc, *v))
            } else {
                FAILED.into()
            };
            let _ = writeln!(
                s,
                r##"<use href="#px" x="{}" y="{}" fill="{fill}"/>"##,
                ix,
                n - 1 - iy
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::well_formed;

    /// The squares of an n × n raster over [−1, 1]² whose centres lie in the unit disk.
    fn disk(n: usize) -> Vec<(usize, usize)> {
        let c = |i: usize| -1.0 + (i as f64 + 0.5) * 2.0 / n as f64;
        (0..n)
            .flat_map(|iy| (0..n).map(move |ix| (ix, iy)))
            .filter(|&(ix, iy)| c(ix).hypot(c(iy)) <= 1.0)
            .collect()
    }

    #[test]
    fn polar_maps_are_well_formed_svg() {
        let n = 9;
        let squares = disk(n);
        let values: Vec<f64> = (0..squares.len()).map(|k| k as f64).collect();
        let mut with_nan = values.clone();
        with_nan[0] = f64::NAN;
        let panels = [
            PolarPanel {
                title: "values <&>".into(),
                squares: &squares,
                values: values.clone(),
                scale: 0,
            },
            PolarPanel {
                title: "with a failure".into(),
                squares: &squares,
                values: with_nan,
                scale: 0,
            },
        ];
        let one = [ColourScale::spanning(values.iter().cloned(), "F (mN)")];
        let svg = polar_map("test & check", &panels, &one, n);
        well_formed(&svg).unwrap();
        assert_eq!(svg.matches("<svg").count(), 1);
        // One square per raster cell and panel, and the 64 steps of the colour bar.
        assert_eq!(svg.matches("<use ").count(), 2 * squares.len());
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
        well_formed(&polar_map("two scales", &panels2, &two, n)).unwrap();
    }
}
