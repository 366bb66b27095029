//! The surface Green's function of an anisotropic half-space after Barnett & Lothe (eqs 22–25,
//! Algorithm 1 of Appendix B): ŵ(r, θ) = h(θ)/r with h(θ) = n·G⁻¹(t(θ))·n and
//! G(t) = ∫₀^{2π} ({rr} − {rs}{ss}⁻¹{sr}) dγ.
//!
//! # Normalisation
//!
//! No extra constant: with G as in eq 23 the isotropic limit gives h = (1 − ν)/(2πμ) =
//! 1/(π E*), E* = E/(1 − ν²), as §3.2.2 states. In Stroh's language G = 2π L, where
//! L = (1/π)∫₀^π ({rr} − {rs}{ss}⁻¹{sr}) dγ is the Barnett–Lothe tensor L (Ting 1996, §7.5) — the
//! independent route used in the tests.
//!
//! # Quadrature
//!
//! The γ-integrand has period π (r, s → −r, −s leaves it unchanged) and so does h(θ)
//! (h(θ + π) = h(θ), Maxwell reciprocity). Both are smooth and periodic, so the trapezoid rule on
//! one period converges exponentially; [`Quadrature::DEFAULT`] was chosen from the convergence study
//! in `docs/green-convergence.md` (test `tests/convergence.rs`).
//!
//! # Frames
//!
//! All vectors are components in the crystal frame (X1, X2, X3) of the body. The contact frame is
//! (x, y, z) with z = −n (Appendix B), x the gap's first principal axis and y = x × n, so that
//! (x, y, −n) is right-handed. θ is measured in the tangent plane from x towards y.

use glam::{DMat3, DVec3};

use crate::error::ElasticError;
use crate::stiffness::{ab_matrix, Stiffness, Tensor4};

/// Numbers of trapezoid points per period π in θ (the polar angle of the Green's function) and γ
/// (the angle in the plane perpendicular to t of eq 23).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Quadrature {
    pub n_theta: usize,
    pub n_gamma: usize,
}

impl Quadrature {
    /// The default, from the measured convergence study (docs/green-convergence.md): relative error
    /// of Ẽ* below 1e-11 for iron, quartz and zirconia in random directions.
    pub const DEFAULT: Quadrature = Quadrature { n_theta: 24, n_gamma: 24 };

    /// A reference rule far beyond convergence, for tests.
    pub const REFERENCE: Quadrature = Quadrature { n_theta: 128, n_gamma: 128 };

    /// A quadrature with at least 4 points in each angle (and at most 100 000).
    pub fn new(n_theta: usize, n_gamma: usize) -> Result<Self, ElasticError> {
        for (name, n) in [("n_theta", n_theta), ("n_gamma", n_gamma)] {
            if !(4..=100_000).contains(&n) {
                return Err(ElasticError::InvalidQuadrature(format!(
                    "{name} = {n} is outside 4..=100000"
                )));
            }
        }
        Ok(Self { n_theta, n_gamma })
    }

    /// The sample angles θ_j = jπ/N_θ, j = 0 … N_θ − 1 (rad).
    pub fn thetas(&self) -> impl Iterator<Item = f64> + '_ {
        let d = std::f64::consts::PI / self.n_theta as f64;
        (0..self.n_theta).map(move |j| j as f64 * d)
    }
}

impl Default for Quadrature {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The contact frame of a body in its own crystal components: tangent axes x, y and the normal n
/// (pointing from body 1 to body 2), with y = x × n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactBasis {
    pub x: DVec3,
    pub y: DVec3,
    pub n: DVec3,
}

impl ContactBasis {
    /// The basis with normal `n` (normalised) and first tangent axis `x_hint` projected on the
    /// tangent plane and normalised. Errors if either is non-finite or degenerate.
    pub fn new(n: DVec3, x_hint: DVec3) -> Result<Self, ElasticError> {
        let n = unit(n)?;
        let xp = x_hint - n * n.dot(x_hint);
        if !xp.is_finite() || xp.length() < 1e-9 * x_hint.length().max(f64::MIN_POSITIVE) {
            return Err(ElasticError::InvalidDirection(
                x_hint.to_array(),
                "gap x axis is parallel to the normal (or not finite)",
            ));
        }
        let x = xp.normalize();
        Ok(Self { x, y: x.cross(n), n })
    }

    /// A basis with normal `n` and a deterministic tangent axis (any choice: the truncated law
    /// does not depend on it).
    pub fn from_normal(n: DVec3) -> Result<Self, ElasticError> {
        let n = unit(n)?;
        Self::new(n, n.any_orthonormal_vector())
    }

    /// The matrix Q of Appendix A with the contact basis vectors (x, y, z = −n) as columns, in
    /// crystal components.
    pub fn q(&self) -> DMat3 {
        DMat3::from_cols(self.x, self.y, -self.n)
    }
}

/// Validates and normalises a direction.
pub fn unit(n: DVec3) -> Result<DVec3, ElasticError> {
    let l = n.length();
    if !l.is_finite() {
        return Err(ElasticError::InvalidDirection(n.to_array(), "not finite"));
    }
    if l < 1e-300 {
        return Err(ElasticError::InvalidDirection(n.to_array(), "zero vector"));
    }
    Ok(n / l)
}

/// An anisotropic elastic half-space: the stiffness tensor in dense form, ready for repeated
/// Green's-function evaluations.
#[derive(Clone, Debug)]
pub struct HalfSpace {
    c: Tensor4,
}

impl HalfSpace {
    pub fn new(stiffness: &Stiffness) -> Self {
        Self { c: stiffness.tensor() }
    }

    /// The Barnett–Lothe tensor L(t) = G(t)/(2π) for the direction t = p × q, from the trapezoid
    /// rule with `n_gamma` points over γ ∈ [0, π), where (p, q) is an orthonormal basis of the plane
    /// perpendicular to t (eq 61 takes p = (sin θ, −cos θ, 0)ˣ and q = −e_z).
    pub fn barnett_lothe_l(&self, p: DVec3, q: DVec3, n_gamma: usize) -> DMat3 {
        let a = ab_matrix(&self.c, p, p);
        let b = ab_matrix(&self.c, p, q);
        let d = ab_matrix(&self.c, q, q);
        let bt = b.transpose();
        let bsym = b + bt;
        let mut sum = DMat3::ZERO;
        let dg = std::f64::consts::PI / n_gamma as f64;
        for k in 0..n_gamma {
            let (s, c) = (k as f64 * dg).sin_cos();
            let (cc, ss, cs) = (c * c, s * s, c * s);
            // r = c p + s q, s' = −s p + c q.
            let rr = a * cc + bsym * cs + d * ss;
            let sps = a * ss - bsym * cs + d * cc;
            let rs = (d - a) * cs + b * cc - bt * ss;
            sum += rr - rs * sps.inverse() * rs.transpose();
        }
        sum * (1.0 / n_gamma as f64)
    }

    /// h(θ; 0) of eq 25 at one angle θ (rad) from the basis x axis towards y.
    pub fn h(&self, basis: &ContactBasis, theta: f64, n_gamma: usize) -> f64 {
        let (s, c) = theta.sin_cos();
        let p = basis.x * s - basis.y * c;
        let l = self.barnett_lothe_l(p, basis.n, n_gamma);
        basis.n.dot(l.inverse() * basis.n) / (2.0 * std::f64::consts::PI)
    }

    /// h(θ_j; 0) at the quadrature's θ samples θ_j = jπ/N_θ (units 1/Pa).
    pub fn h_samples(&self, basis: &ContactBasis, quad: Quadrature) -> Vec<f64> {
        quad.thetas().map(|t| self.h(basis, t, quad.n_gamma)).collect()
    }

    /// The constant Fourier term a₀ = (1/π)∫₀^π h(θ) dθ (1/Pa), independent of the tangent axes.
    pub fn a0(&self, n: DVec3, quad: Quadrature) -> Result<f64, ElasticError> {
        let basis = ContactBasis::from_normal(n)?;
        let mut sum = 0.0;
        for t in quad.thetas() {
            sum += self.h(&basis, t, quad.n_gamma);
        }
        Ok(sum / quad.n_theta as f64)
    }

    /// The dense stiffness tensor.
    pub fn tensor(&self) -> &Tensor4 {
        &self.c
    }
}
