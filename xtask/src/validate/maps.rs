//! The figures of §5.2 over the hemisphere of contact normals, one body on a rigid flat at
//! δ = 100 nm (M = 1 µm⁻¹, N = M/(1 − e_g²); the gap's x axis is e_α):
//!
//! - polar (stereographic) maps of the force of the exact, truncated and ad hoc laws (Figs 4–5)
//!   and of the exact law's e, φ and a1 (Figs 15–16), on a raster of squares in the unit disk;
//! - the setting shared with the eq 50 sweeps of [`super::sweeps`] (Figs 6–9): [`DELTA`], [`M`]
//!   and [`gap`].
//!
//! [`figures`] writes Figs 4, 5 (`fig4_<material>.svg` for M = N = 1 µm⁻¹, `fig5_…` for M = 1,
//! N = 2 µm⁻¹), 15 and 16 and `polar_<gap>_<material>.csv`, on the raster of
//! [`contact_exact::sampling::polar_raster`] (41 squares per diameter, `--quick` 17).

use aniso_elastic::modulus::{normal_from_angles, polar_axes};
use aniso_elastic::Material;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Quadrature, Stiffness};
use anyhow::Result;
use contact_exact::elliptic::elliptic_hertz;
use contact_exact::sampling::{polar_raster, stereographic, PolarCell};
use contact_exact::{exact_law, ContactBody, ExactSettings, Gap};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use svg_plot::{polar_map, ColourScale, PolarPanel};

use super::{bar, Output, MATS};

/// Overlap of §5.2 (m).
pub const DELTA: f64 = 1e-7;
/// Smaller gap curvature M (1/m).
pub const M: f64 = 1e6;

/// The gap of eccentricity e_g (eq 49): M = 1 µm⁻¹, N = M/(1 − e_g²).
pub fn gap(eg: f64) -> Gap {
    Gap::new(M, M / (1.0 - eg * eg)).expect("0 ≤ e_g < 1")
}

/// The laws at one direction; NaN where a law has no solution.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct CellResult {
    pub alpha: f64,
    pub beta: f64,
    /// Forces (N).
    pub exact: f64,
    pub truncated: f64,
    pub adhoc: f64,
    /// The exact law's contact ellipse: eccentricity, angle from e_α (rad), semi-major axis (m).
    pub e: f64,
    pub phi: f64,
    pub a1: f64,
}

/// The three laws and the exact ellipse at each cell of a polar raster (in parallel).
pub fn polar_data(
    stiffness: &Stiffness,
    gap: Gap,
    cells: &[PolarCell],
    tick: &(dyn Fn() + Sync),
) -> Vec<CellResult> {
    let hs = HalfSpace::new(stiffness);
    let body = Body::new(stiffness);
    cells
        .par_iter()
        .map(|c| {
            let n = normal_from_angles(c.alpha, c.beta);
            let basis = ContactBasis::new(n, polar_axes(c.alpha, c.beta).0);
            let exact = basis.ok().and_then(|basis| {
                exact_law(
                    &[ContactBody {
                        half_space: &hs,
                        basis,
                    }],
                    gap,
                    DELTA,
                    ExactSettings::default(),
                )
                .ok()
            });
            let force = |e: Option<f64>| {
                e.and_then(|e| elliptic_hertz(e, gap, DELTA).ok())
                    .map_or(f64::NAN, |c| c.force)
            };
            let truncated = force(body.truncated_modulus(n, Quadrature::DEFAULT).ok());
            let adhoc = force(body.adhoc(n).ok().map(|a| a.e_star));
            tick();
            let ex = exact.map(|e| e.contact);
            CellResult {
                alpha: c.alpha,
                beta: c.beta,
                exact: ex.map_or(f64::NAN, |c| c.force),
                truncated,
                adhoc,
                e: ex.map_or(f64::NAN, |c| c.e),
                phi: ex.map_or(f64::NAN, |c| c.phi),
                a1: ex.map_or(f64::NAN, |c| c.a1),
            }
        })
        .collect()
}

/// The polar maps of Figs 4–5 and 15–16 for iron, quartz and zirconia, a circular and an
/// elliptic gap.
pub fn figures(o: &mut Output, quick: bool) -> Result<()> {
    let n_raster = if quick { 17 } else { 41 };
    let raster = polar_raster(n_raster);
    let squares: Vec<(usize, usize)> = raster.iter().map(|c| (c.ix, c.iy)).collect();
    let gaps = [
        ("circular", "M = N = 1 µm⁻¹", Gap::new(1e6, 1e6)?, 4, 15),
        ("elliptic", "M = 1, N = 2 µm⁻¹", Gap::new(1e6, 2e6)?, 5, 16),
    ];
    let b = bar(
        (raster.len() * MATS.len() * gaps.len()) as u64,
        "polar maps (Figs 4-5, 15-16)",
    );
    let mut polar_json = Map::new();
    o.report.push_str(&format!(
        "\n## Polar maps (Figs 4, 5, 15, 16), {n_raster} squares per diameter, {} directions\n\n| gap | material | exact F min … max (mN) | truncated max rel. error | ad hoc max rel. error | unsolved |\n|---|---|---|---|---|---|\n",
        raster.len()
    ));
    for (gname, gdesc, gap, fig_f, fig_g) in gaps {
        for m in MATS {
            let st = Material::builtin(m).expect("built-in").stiffness;
            let cells = polar_data(&st, gap, &raster, &|| b.inc(1));
            let mut csv = String::from("alpha_rad,beta_rad,x,y,force_exact_n,force_truncated_n,force_adhoc_n,e,phi_rad,a1_m\n");
            for c in &cells {
                let (x, y) = stereographic(c.alpha, c.beta);
                csv.push_str(&format!(
                    "{:.6},{:.6},{x:.6},{y:.6},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6e}\n",
                    c.alpha, c.beta, c.exact, c.truncated, c.adhoc, c.e, c.phi, c.a1
                ));
            }
            o.write(&format!("polar_{gname}_{m}.csv"), &csv)?;
            let mn = |v: Vec<f64>| v.into_iter().map(|f| 1e3 * f).collect::<Vec<_>>();
            let fe = mn(cells.iter().map(|c| c.exact).collect());
            let ft = mn(cells.iter().map(|c| c.truncated).collect());
            let fa = mn(cells.iter().map(|c| c.adhoc).collect());
            let scale = ColourScale::spanning(fe.iter().chain(&ft).chain(&fa).cloned(), "F (mN)");
            let panels: Vec<PolarPanel> = [
                ("exact", fe.clone()),
                ("truncated", ft.clone()),
                ("ad hoc", fa.clone()),
            ]
            .into_iter()
            .map(|(t, v)| PolarPanel {
                title: t.into(),
                squares: &squares,
                values: v,
                scale: 0,
            })
            .collect();
            o.write(
                &format!("fig{fig_f}_{m}.svg"),
                &polar_map(
                    &format!("Fig {fig_f} ({m}): normal force, rigid flat, {gdesc}, δ = 100 nm"),
                    &panels,
                    &[scale],
                    n_raster,
                ),
            )?;
            let e: Vec<f64> = cells.iter().map(|c| c.e).collect();
            let phi: Vec<f64> = cells.iter().map(|c| c.phi.to_degrees()).collect();
            let a1: Vec<f64> = cells.iter().map(|c| 1e9 * c.a1).collect();
            let scales = [
                ColourScale::spanning(e.iter().cloned(), "e"),
                ColourScale::spanning(phi.iter().cloned(), "φ (degrees, from e_α)"),
                ColourScale::spanning(a1.iter().cloned(), "a1 (nm)"),
            ];
            let panels: Vec<PolarPanel> = [
                ("eccentricity e", e),
                ("orientation φ", phi),
                ("semi-major axis a1", a1),
            ]
            .into_iter()
            .enumerate()
            .map(|(k, (t, v))| PolarPanel {
                title: t.into(),
                squares: &squares,
                values: v,
                scale: k,
            })
            .collect();
            o.write(
                &format!("fig{fig_g}_{m}.svg"),
                &polar_map(
                    &format!(
                        "Fig {fig_g} ({m}): exact contact ellipse, rigid flat, {gdesc}, δ = 100 nm"
                    ),
                    &panels,
                    &scales,
                    n_raster,
                ),
            )?;
            let unsolved = cells.iter().filter(|c| !c.exact.is_finite()).count();
            let rel = |f: &dyn Fn(&CellResult) -> f64| {
                cells
                    .iter()
                    .map(|c| ((f(c) - c.exact) / c.exact).abs())
                    .filter(|v| v.is_finite())
                    .fold(0.0, f64::max)
            };
            let (tmax, amax) = (rel(&|c| c.truncated), rel(&|c| c.adhoc));
            let (lo, hi) = fe
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            o.report.push_str(&format!(
                "| {gdesc} | {m} | {lo:.3} … {hi:.3} | {:.2}% | {:.1}% | {unsolved} |\n",
                100.0 * tmax,
                100.0 * amax
            ));
            polar_json.insert(
                format!("{gname}/{m}"),
                json!({"exact_force_min_n": lo / 1e3, "exact_force_max_n": hi / 1e3,
                       "truncated_max_rel_error": tmax, "adhoc_max_rel_error": amax,
                       "unsolved": unsolved, "cells": cells.len()}),
            );
        }
    }
    b.finish_and_clear();
    o.summary
        .insert("polar_maps".into(), Value::Object(polar_json));
    o.summary.insert("polar_raster".into(), json!(n_raster));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell of a coarse zirconia map is solved, with a proper ellipse and φ in range.
    #[test]
    fn polar_cells_are_all_solved() {
        let zr = Material::builtin("zirconia").unwrap().stiffness;
        let cells = contact_exact::sampling::polar_raster(9);
        for g in [gap(0.0), Gap::new(1e6, 2e6).unwrap()] {
            let r = polar_data(&zr, g, &cells, &|| {});
            for c in &r {
                assert!(c.exact.is_finite() && c.truncated.is_finite() && c.adhoc.is_finite());
                assert!((0.0..1.0).contains(&c.e) && c.a1 > 0.0);
                assert!(
                    (-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2).contains(&c.phi)
                );
                // Truncated within 2% of exact at every direction (accuracy.md: 0.46% at worst
                // for spheres, ≤ 1% at e_g = 0.7).
                assert!((c.truncated / c.exact - 1.0).abs() < 0.02);
            }
        }
    }
}
