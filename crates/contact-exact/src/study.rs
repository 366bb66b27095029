//! The paper's accuracy measure (eq 50): the mean relative error of a simplified law against the
//! exact law over the hemisphere of contact normals, for one body on a rigid flat (§5.2), and the
//! force statistics of Fig 6.
//!
//! Hemisphere quadrature: `n_alpha` midpoints in α ∈ [0, 2π) times `n_mu` Gauss–Legendre nodes in
//! μ = cos β ∈ [0, 1] — eq 50's weight sin β dβ is dμ. The gap's x axis is e_α (the convention
//! fixed for the whole project, see docs).

use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Quadrature, Stiffness};
use glam::DVec3;

use crate::elliptic::{elliptic_hertz, Gap};
use crate::error::ContactError;
use crate::exact::{exact_law, ContactBody, ExactSettings};

/// Gauss–Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence, to 1e-15).
pub fn gauss_legendre01(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (0.5 * (x + 1.0), 1.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Statistics of one law over the hemisphere.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LawStats {
    /// Mean relative error against the exact law (eq 50), a fraction.
    pub mean_rel_error: f64,
    /// Largest relative error at a single direction.
    pub max_rel_error: f64,
    /// Mean, minimum and maximum force over the hemisphere (N).
    pub mean_force: f64,
    pub min_force: f64,
    pub max_force: f64,
}

/// The exact, truncated and ad hoc laws over the hemisphere.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct HemisphereStudy {
    pub exact: LawStats,
    pub truncated: LawStats,
    pub adhoc: LawStats,
}

/// Runs the study for one material (rigid flat), gap and overlap δ (m).
pub fn hemisphere_study(
    stiffness: &Stiffness,
    gap: Gap,
    delta: f64,
    n_alpha: usize,
    n_mu: usize,
) -> Result<HemisphereStudy, ContactError> {
    let hs = HalfSpace::new(stiffness);
    let body = Body::new(stiffness);
    let nodes = gauss_legendre01(n_mu);
    let mut acc = [LawStats {
        min_force: f64::INFINITY,
        ..Default::default()
    }; 3];
    for i in 0..n_alpha {
        let alpha = std::f64::consts::TAU * (i as f64 + 0.5) / n_alpha as f64;
        for &(mu, w) in &nodes {
            let beta = mu.acos();
            let n = DVec3::new(alpha.cos() * beta.sin(), alpha.sin() * beta.sin(), mu);
            let basis = ContactBasis::new(n, polar_axes(alpha, beta).0)?;
            let fe = exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis,
                }],
                gap,
                delta,
                ExactSettings::default(),
            )?
            .contact
            .force;
            let ft =
                elliptic_hertz(body.truncated_modulus(n, Quadrature::DEFAULT)?, gap, delta)?.force;
            let fa = elliptic_hertz(body.adhoc(n)?.e_star, gap, delta)?.force;
            let weight = w / n_alpha as f64;
            for (s, f) in acc.iter_mut().zip([fe, ft, fa]) {
                let err = ((f - fe) / fe).abs();
                s.mean_rel_error += weight * err;
                s.max_rel_error = s.max_rel_error.max(err);
                s.mean_force += weight * f;
                s.min_force = s.min_force.min(f);
                s.max_force = s.max_force.max(f);
            }
        }
    }
    Ok(HemisphereStudy {
        exact: acc[0],
        truncated: acc[1],
        adhoc: acc[2],
    })
}
