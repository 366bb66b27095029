//! The figures of §5.2 over the hemisphere of contact normals, one body on a rigid flat at
//! δ = 100 nm (M = 1 µm⁻¹, N = M/(1 − e_g²); the gap's x axis is e_α):
//!
//! - polar (stereographic) maps of the force of the exact, truncated and ad hoc laws (Figs 4–5)
//!   and of the exact law's e, φ and a1 (Figs 15–16), on a raster of squares in the unit disk;
//! - the force statistics and eq 50's mean relative error against e_g (Figs 6–7);
//! - the same against the cubic anisotropy ratio AR = 2C44/(C11 − C12) (eq 51) of a cubic
//!   material with iron's C11 and C12 and C44 = AR (C11 − C12)/2 (Figs 8–9).

use aniso_elastic::modulus::{normal_from_angles, polar_axes};
use aniso_elastic::{Body, ContactBasis, HalfSpace, Quadrature, Stiffness};
use contact_exact::elliptic::elliptic_hertz;
use contact_exact::sampling::PolarCell;
use contact_exact::study::{hemisphere_study, HemisphereStudy};
use contact_exact::{exact_law, ContactBody, ExactSettings, Gap};
use rayon::prelude::*;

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

/// The cubic material of eq 51: iron's C11 and C12, C44 = AR (C11 − C12)/2.
pub fn cubic_of_ratio(iron: &Stiffness, ar: f64) -> Stiffness {
    let (c11, c12) = (iron.c(1, 1), iron.c(1, 2));
    Stiffness::cubic(c11, c12, 0.5 * ar * (c11 - c12)).expect("stable for AR > 0")
}

/// Eq 50's study for each (stiffness, e_g) case, in parallel.
pub fn studies(
    cases: &[(Stiffness, f64)],
    grid: (usize, usize),
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<HemisphereStudy>> {
    Ok(cases
        .par_iter()
        .map(|(st, eg)| {
            let r = hemisphere_study(st, gap(*eg), DELTA, grid.0, grid.1);
            tick();
            r
        })
        .collect::<Result<_, _>>()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aniso_elastic::Material;

    /// At AR = 1 the cubic material is isotropic: E = (C11 − C12)(C11 + 2C12)/(C11 + C12),
    /// ν = C12/(C11 + C12), and every law is Hertz's with E* = E/(1 − ν²) (closed forms), for a
    /// circular and an elliptic gap; so eq 50's error vanishes.
    #[test]
    fn isotropic_ratio_gives_zero_error_and_the_hertz_force() {
        let iron = Material::builtin("iron").unwrap().stiffness;
        let iso = cubic_of_ratio(&iron, 1.0);
        let (c11, c12) = (iron.c(1, 1), iron.c(1, 2));
        let e = (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12);
        let nu = c12 / (c11 + c12);
        let e_star = e / (1.0 - nu * nu);
        let r = studies(&[(iso.clone(), 0.0), (iso, 0.7)], (12, 6), &|| {}).unwrap();
        for s in &r {
            assert!(s.truncated.mean_rel_error < 1e-9, "{:?}", s.truncated);
            assert!(s.adhoc.mean_rel_error < 1e-9, "{:?}", s.adhoc);
            assert!(s.truncated.max_rel_error < 1e-9 && s.adhoc.max_rel_error < 1e-9);
            // No dependence on the direction.
            assert!((s.exact.max_force - s.exact.min_force) < 1e-9 * s.exact.mean_force);
        }
        // Sphere on a flat, R = 1/(2M): F = (4/3) E* R^½ δ^{3/2}.
        let hertz = 4.0 / 3.0 * e_star * (0.5 / M).sqrt() * DELTA.powf(1.5);
        assert!((r[0].exact.mean_force / hertz - 1.0).abs() < 1e-9);
        // Away from AR = 1 the laws differ: the error is not identically zero.
        let r = studies(&[(cubic_of_ratio(&iron, 1.5), 0.0)], (12, 6), &|| {}).unwrap();
        assert!(r[0].adhoc.mean_rel_error > 1e-3);
        assert!(r[0].truncated.mean_rel_error > 1e-6);
    }

    #[test]
    fn iron_has_the_papers_anisotropy_ratio() {
        let iron = Material::builtin("iron").unwrap().stiffness;
        let ar = 2.0 * iron.c(4, 4) / (iron.c(1, 1) - iron.c(1, 2));
        assert!((ar - 2.41).abs() < 0.01, "{ar}");
        let back = cubic_of_ratio(&iron, ar);
        assert!((back.c(4, 4) / iron.c(4, 4) - 1.0).abs() < 1e-12);
    }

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
