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
//! in `docs/green-convergence.md` (example `examples/convergence.rs`: `cargo run --release -p
//! aniso-elastic --example convergence`).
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
    /// of Ẽ* below 1e-10 (at most 8e-11) for iron, quartz and zirconia in random directions.
    pub const DEFAULT: Quadrature = Quadrature {
        n_theta: 24,
        n_gamma: 24,
    };

    /// A reference rule far beyond convergence, for tests.
    pub const REFERENCE: Quadrature = Quadrature {
        n_theta: 128,
        n_gamma: 128,
    };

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
        Ok(Self {
            x,
            y: x.cross(n),
            n,
        })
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
        Self {
            c: stiffness.tensor(),
        }
    }

    /// The Barnett–Lothe tensor L(t) = G(t)/(2π) for the direction t = p × q, from the trapezoid
    /// rule with `n_gamma` points over γ ∈ [0, π), where (p, q) is an orthonormal basis of the plane
    /// perpendicular to t (eq 61 takes p = (sin θ, −cos θ, 0)ˣ and q = −e_z).
    ///
    /// With r = cos γ p + sin γ q and s = −sin γ p + cos γ q the three matrices of eq 23 are
    /// quadratic in (cos γ, sin γ) over {pp}, {pq}, {qq}; the mean of {rr} over a period is
    /// exactly ({pp} + {qq})/2, so only {rs}{ss}⁻¹{sr} is summed.
    pub fn barnett_lothe_l(&self, p: DVec3, q: DVec3, n_gamma: usize) -> DMat3 {
        let a = ab_matrix(&self.c, p, p);
        let b = ab_matrix(&self.c, p, q);
        let d = ab_matrix(&self.c, q, q);
        let dg = std::f64::consts::PI / n_gamma as f64;
        let mut acc = Sym3::ZERO;
        // (cos γ, sin γ) by exact rotation steps from γ = 0: no transcendental call in the loop;
        // the accumulated rounding is below 1e-15 · n_gamma.
        let (sd, cd) = dg.sin_cos();
        let (mut c, mut s) = (1.0_f64, 0.0_f64);
        for _ in 0..n_gamma {
            acc.add_assign(&rs_ss_inv_sr(&a, &b, &d, c * c, s * s, c * s));
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
        let mean_rr = (a + d) * 0.5;
        mean_rr - acc.to_mat() * (1.0 / n_gamma as f64)
    }

    /// L(t(θ)) at the polar angle θ (rad, from the basis x axis towards y), t(θ) = cos θ x + sin θ y
    /// = p × n with p = sin θ x − cos θ y (eq 61).
    fn l_at(&self, basis: &ContactBasis, theta: f64, n_gamma: usize) -> DMat3 {
        let (s, c) = theta.sin_cos();
        let p = basis.x * s - basis.y * c;
        self.barnett_lothe_l(p, basis.n, n_gamma)
    }

    /// The even part of the surface Green's tensor at the polar angle θ (rad, from the basis x axis
    /// towards y), times r: H(θ) = L⁻¹(t(θ))/(2π) with t(θ) = cos θ x + sin θ y, in crystal
    /// components (1/Pa). The surface displacement at r t(θ) under a unit point force f at the
    /// origin is H(θ)·f/r plus a part odd in θ (Barnett & Lothe 1975; eq 22 is n·H·n, and
    /// `tangential.rs` uses the whole tensor).
    pub fn surface_green_even(&self, basis: &ContactBasis, theta: f64, n_gamma: usize) -> DMat3 {
        self.l_at(basis, theta, n_gamma).inverse() * (1.0 / (2.0 * std::f64::consts::PI))
    }

    /// h(θ; 0) of eq 25 at one angle θ (rad) from the basis x axis towards y: n·H(θ)·n of
    /// [`HalfSpace::surface_green_even`] (evaluated as n·(L⁻¹n)/(2π), the arithmetic the committed
    /// tables were generated with).
    pub fn h(&self, basis: &ContactBasis, theta: f64, n_gamma: usize) -> f64 {
        let l = self.l_at(basis, theta, n_gamma);
        basis.n.dot(l.inverse() * basis.n) / (2.0 * std::f64::consts::PI)
    }

    /// h(θ_j; 0) at the quadrature's θ samples θ_j = jπ/N_θ (units 1/Pa).
    pub fn h_samples(&self, basis: &ContactBasis, quad: Quadrature) -> Vec<f64> {
        quad.thetas()
            .map(|t| self.h(basis, t, quad.n_gamma))
            .collect()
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

/// A symmetric 3 × 3 matrix stored as (xx, yy, zz, yz, xz, xy).
#[derive(Clone, Copy, Debug)]
struct Sym3([f64; 6]);

impl Sym3 {
    const ZERO: Sym3 = Sym3([0.0; 6]);

    #[inline(always)]
    fn add_assign(&mut self, o: &Sym3) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }

    fn to_mat(self) -> DMat3 {
        let [xx, yy, zz, yz, xz, xy] = self.0;
        DMat3::from_cols_array(&[xx, xy, xz, xy, yy, yz, xz, yz, zz])
    }
}

/// {rs}{ss}⁻¹{sr} at one γ, given {pp} = a, {pq} = b, {qq} = d and cos², sin², cos·sin of γ.
/// Written out on plain arrays (the adjugate of the symmetric {ss}) because it is the innermost
/// loop of every modulus evaluation.
#[inline(always)]
fn rs_ss_inv_sr(a: &DMat3, b: &DMat3, d: &DMat3, cc: f64, ss: f64, cs: f64) -> Sym3 {
    let a = a.to_cols_array_2d();
    let b = b.to_cols_array_2d();
    let d = d.to_cols_array_2d();
    // m[col][row]; {ss} = ss a − cs (b + bᵀ) + cc d (symmetric).
    let t = |i: usize, j: usize| ss * a[j][i] - cs * (b[j][i] + b[i][j]) + cc * d[j][i];
    let (t00, t11, t22, t12, t02, t01) = (t(0, 0), t(1, 1), t(2, 2), t(1, 2), t(0, 2), t(0, 1));
    // Adjugate of {ss} (symmetric).
    let c00 = t11 * t22 - t12 * t12;
    let c11 = t00 * t22 - t02 * t02;
    let c22 = t00 * t11 - t01 * t01;
    let c12 = t01 * t02 - t00 * t12;
    let c02 = t01 * t12 - t11 * t02;
    let c01 = t02 * t12 - t01 * t22;
    let det = t00 * c00 + t01 * c01 + t02 * c02;
    let inv_det = 1.0 / det;
    // {rs} = cs (d − a) + cc b − ss bᵀ, element (i, j).
    let r = |i: usize, j: usize| cs * (d[j][i] - a[j][i]) + cc * b[j][i] - ss * b[i][j];
    let rm = [
        [r(0, 0), r(0, 1), r(0, 2)],
        [r(1, 0), r(1, 1), r(1, 2)],
        [r(2, 0), r(2, 1), r(2, 2)],
    ];
    // X = {rs} adj({ss}), row by row.
    let x: [[f64; 3]; 3] = std::array::from_fn(|i| {
        let ri = rm[i];
        [
            ri[0] * c00 + ri[1] * c01 + ri[2] * c02,
            ri[0] * c01 + ri[1] * c11 + ri[2] * c12,
            ri[0] * c02 + ri[1] * c12 + ri[2] * c22,
        ]
    });
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    Sym3([
        dot(x[0], rm[0]) * inv_det,
        dot(x[1], rm[1]) * inv_det,
        dot(x[2], rm[2]) * inv_det,
        dot(x[1], rm[2]) * inv_det,
        dot(x[0], rm[2]) * inv_det,
        dot(x[0], rm[1]) * inv_det,
    ])
}
