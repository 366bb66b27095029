//! Contact moduli of one body along a contact normal n: the truncated plane-strain modulus
//! Ẽ* = 1/(π a₀(n)) (eqs 36–37), the ad hoc modulus Ẽ* = E_n/(1 − ν_n²) (eqs 43–48), the composite
//! modulus of two bodies (eq 40), and the direction helpers (α, β) ↔ n of eq 35.

use glam::DVec3;

use crate::error::ElasticError;
use crate::green::{unit, HalfSpace, Quadrature};
use crate::stiffness::{Stiffness, Tensor4};

/// n = (cos α sin β, sin α sin β, cos β) (eq 35a); α, β in radians.
pub fn normal_from_angles(alpha: f64, beta: f64) -> DVec3 {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    DVec3::new(ca * sb, sa * sb, cb)
}

/// (α, β) = (atan2(n2, n1), arccos n3) (eq 35b) for a unit vector n; α ∈ (−π, π], β ∈ [0, π].
pub fn angles_from_normal(n: DVec3) -> (f64, f64) {
    (n.y.atan2(n.x), n.z.clamp(-1.0, 1.0).acos())
}

/// The azimuthal and polar unit vectors e_α = (−sin α, cos α, 0) and
/// e_β = (cos α cos β, sin α cos β, −sin β) at (α, β): with n of eq 35a, (e_β, e_α, n) is
/// right-handed and e_α × n = e_β.
pub fn polar_axes(alpha: f64, beta: f64) -> (DVec3, DVec3) {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    (DVec3::new(-sa, ca, 0.0), DVec3::new(ca * cb, sa * cb, -sb))
}

/// `count` quasi-uniform unit directions on the sphere (a Fibonacci lattice), with the azimuth
/// shifted by `phase` (rad) so that none falls on a crystal axis: the sample of directions the
/// convergence and interpolation studies use.
pub fn fibonacci_sphere(count: usize, phase: f64) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64 + phase;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// The composite modulus (eq 40) of two bodies; `None` is a rigid body (zero compliance).
pub fn composite_modulus(e1: f64, e2: Option<f64>) -> f64 {
    match e2 {
        Some(e2) => 1.0 / (1.0 / e1 + 1.0 / e2),
        None => e1,
    }
}

/// The ad hoc modulus of §4.2 and its ingredients.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AdHoc {
    /// Effective Young's modulus E_n along n (Pa), eq 48.
    pub young_n: f64,
    /// Effective Poisson's ratio ν_n, eq 48.
    pub poisson_n: f64,
    /// Ẽ* = E_n/(1 − ν_n²) (Pa), eq 43.
    pub e_star: f64,
}

/// E_n and ν_n from the compliance tensor under uniaxial stress σ n⊗n (eqs 44–48):
/// ε_n = 𝕊_nnnn σ and ε_t = ½ (𝕊_kknn − 𝕊_nnnn) σ (eq 47 with u⊗u + v⊗v = I − n⊗n).
pub fn adhoc_from_compliance(s: &Tensor4, n: DVec3) -> AdHoc {
    let n = n.to_array();
    let mut s_nnnn = 0.0;
    let mut s_kknn = 0.0;
    for i in 0..3 {
        for k in 0..3 {
            for l in 0..3 {
                let skl = n[k] * n[l];
                s_kknn += s[i][i][k][l] * skl;
                for j in 0..3 {
                    s_nnnn += s[i][j][k][l] * n[i] * n[j] * skl;
                }
            }
        }
    }
    let young_n = 1.0 / s_nnnn;
    let eps_t = 0.5 * (s_kknn - s_nnnn);
    let poisson_n = -eps_t / s_nnnn;
    AdHoc {
        young_n,
        poisson_n,
        e_star: young_n / (1.0 - poisson_n * poisson_n),
    }
}

/// The elastic body data needed for its contact moduli: stiffness and compliance in dense form.
#[derive(Clone, Debug)]
pub struct Body {
    half_space: HalfSpace,
    compliance: Tensor4,
}

impl Body {
    pub fn new(stiffness: &Stiffness) -> Self {
        Self {
            half_space: HalfSpace::new(stiffness),
            compliance: stiffness.compliance_tensor(),
        }
    }

    /// The half-space whose Green's function this body uses.
    pub fn half_space(&self) -> &HalfSpace {
        &self.half_space
    }

    /// Truncated plane-strain modulus Ẽ*(n) = 1/(π a₀(n)) (Pa), eq 37. `n` is in the crystal frame
    /// and need not be normalised.
    pub fn truncated_modulus(&self, n: DVec3, quad: Quadrature) -> Result<f64, ElasticError> {
        Ok(1.0 / (std::f64::consts::PI * self.half_space.a0(n, quad)?))
    }

    /// Ad hoc modulus along `n` (crystal frame, need not be normalised), eqs 43–48.
    pub fn adhoc(&self, n: DVec3) -> Result<AdHoc, ElasticError> {
        Ok(adhoc_from_compliance(&self.compliance, unit(n)?))
    }
}
