//! The stick compliance of a circular contact on an anisotropic half-space: normal, tangential and
//! coupled, the tensor whose nn component is the truncated law's 1/Ẽ* (eqs 36–37). Derivation and
//! figures: `docs/tangential.md`.
//!
//! # Result
//!
//! The even part of the surface Green's tensor is H(θ)/r with H(θ) = L⁻¹(t(θ))/(2π)
//! ([`HalfSpace::surface_green_even`]; eq 22 is its nn component, L = G/(2π) of eq 23). A traction
//! p(ξ) = F/(2πa²) (1 − |ξ|²/a²)^(−1/2) on the disk |ξ| < a (total force F, any direction) gives,
//! pairing the rays at θ and θ + π from a point x of the disk,
//!
//! u(x) = (π/(2a)) H̄ F + u_odd(x),  H̄ = (1/π) ∫₀^π H(θ) dθ,
//!
//! where u_odd comes from the odd part of the Green's tensor, is odd in x and vanishes at the
//! centre, so it does no work against p. The uniform part defines, per body, the compliance
//!
//! C = π H̄ = (1/(2π)) ∫₀^π L⁻¹(t(θ)) dθ  (1/Pa),  u = C F/(2a),
//!
//! a symmetric positive definite 3 × 3 tensor that depends on n only (a full period in θ). Two
//! bodies add compliances (C = C¹ + C², the generalisation of eq 40). In the contact frame
//! (x, y, n):
//!
//! - normal modulus E_n = 1/C_nn, equal to Ẽ* = 1/(π a₀) of eq 37 (C_nn = π a₀);
//! - tangential modulus tensor E_t = (C_tt)⁻¹ (2 × 2), no-slip tangential stiffness K_t = 2a E_t;
//! - coupling compliance c = C_tn (2-vector) and its dimensionless size
//!   κ = (cᵀ C_tt⁻¹ c / C_nn)^(1/2) ∈ [0, 1). Keeping c in the 3 × 3 inverse raises the normal
//!   stiffness (at zero tangential displacement) by exactly 1/(1 − κ²), and the tangential one in
//!   the direction C_tt⁻¹c by the same factor; dropping c costs a relative error κ²/(1 − κ²) in
//!   the stiffnesses. To first order, at a fixed normal approach a tangential force F_t shifts the
//!   normal force by −cᵀF_t/C_nn; ε = |c|/C_nn bounds it by μ ε F_n at the Coulomb limit.
//!
//! Isotropic limit: L⁻¹ = (1/μ)(t⊗t + (1 − ν)(I − t⊗t)), so C_nn = (1 − ν)/(2μ) = 1/E*,
//! C_tt = (2 − ν)/(4μ) I, c = 0: K_t = 8μa/(2 − ν), Mindlin's stiffness.
//!
//! # Frames
//!
//! [`ContactCompliance::crystal`] is in the body's crystal components. [`StickModuli`] is in the
//! contact frame of a [`ContactBasis`]: index 0 along x (the gap's first axis), 1 along
//! y = x × n, 2 along n (from body 1 to body 2). A basis turned by φ in the tangent plane
//! (x' = cos φ x + sin φ y) is [`StickModuli::rotated`]; the global-frame tensor of a body with
//! rotation R (eq 60a) is R C Rᵀ.
//!
//! # Quadrature
//!
//! The θ-mean is the trapezoid rule on [0, π) with the points of [`Quadrature`], L from
//! [`HalfSpace::barnett_lothe_l`]; both integrands are smooth and π-periodic (exponential
//! convergence: `Quadrature::DEFAULT` is within 6.1e-11 of 128 × 128 for E_t, measured by
//! `examples/tangential.rs` and asserted in `tests/tangential.rs`).

use glam::{DMat3, DVec3};

use crate::error::ElasticError;
use crate::green::{ContactBasis, HalfSpace, Quadrature};
use crate::modulus::Body;
use crate::stiffness::Stiffness;

/// The stick compliance C = (1/(2π)) ∫₀^π L⁻¹(t(θ)) dθ of one body along a contact normal, in
/// crystal components (1/Pa): u = C F/(2a) for the stick traction on a disk of radius a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactCompliance {
    /// C in the crystal frame (symmetric to rounding: L is symmetric).
    pub crystal: DMat3,
    /// The unit normal (crystal frame) C belongs to; C(−n) = C(n).
    pub normal: DVec3,
}

impl HalfSpace {
    /// The stick compliance along the normal `n` (crystal frame, need not be normalised).
    pub fn contact_compliance(
        &self,
        n: DVec3,
        quad: Quadrature,
    ) -> Result<ContactCompliance, ElasticError> {
        let basis = ContactBasis::from_normal(n)?;
        let mut sum = DMat3::ZERO;
        for t in quad.thetas() {
            sum += self.surface_green_even(&basis, t, quad.n_gamma);
        }
        // C = π · mean_θ H(θ).
        let c = sum * (std::f64::consts::PI / quad.n_theta as f64);
        Ok(ContactCompliance {
            crystal: c,
            normal: basis.n,
        })
    }
}

impl ContactCompliance {
    /// Its components in the contact frame (x, y, n) of `basis` (crystal components of the same
    /// normal; the basis's n must be the one C was computed for, up to sign: checked in debug
    /// builds).
    pub fn in_basis(&self, basis: &ContactBasis) -> StickModuli {
        debug_assert!(
            basis.n.cross(self.normal).length() < 1e-6,
            "basis normal {} is not the compliance's {}",
            basis.n,
            self.normal
        );
        let p = DMat3::from_cols(basis.x, basis.y, basis.n);
        StickModuli {
            compliance: p.transpose() * self.crystal * p,
        }
    }
}

impl Body {
    /// The stick moduli of this body in the contact frame `basis` (crystal components).
    pub fn stick_moduli(
        &self,
        basis: &ContactBasis,
        quad: Quadrature,
    ) -> Result<StickModuli, ElasticError> {
        Ok(self
            .half_space()
            .contact_compliance(basis.n, quad)?
            .in_basis(basis))
    }
}

/// The stick compliance in a contact frame: index 0 = x, 1 = y = x × n, 2 = n (1/Pa). One body or
/// the sum of two ([`StickModuli::composite`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickModuli {
    /// C in (x, y, n) components (symmetric, positive definite).
    pub compliance: DMat3,
}

impl StickModuli {
    /// C_ij, i, j ∈ {0, 1, 2} = (x, y, n).
    pub fn c(&self, i: usize, j: usize) -> f64 {
        self.compliance.col(j)[i]
    }

    /// The tangential block C_tt (2 × 2, 1/Pa), rows and columns (x, y).
    pub fn tangential_compliance(&self) -> [[f64; 2]; 2] {
        [[self.c(0, 0), self.c(0, 1)], [self.c(1, 0), self.c(1, 1)]]
    }

    /// The normal modulus E_n = 1/C_nn (Pa): the truncated law's Ẽ* (eq 37).
    pub fn normal_modulus(&self) -> f64 {
        1.0 / self.c(2, 2)
    }

    /// The tangential modulus tensor E_t = C_tt⁻¹ (Pa), [[xx, xy], [yx, yy]]: K_t = 2a E_t.
    pub fn tangential_modulus(&self) -> [[f64; 2]; 2] {
        inverse2(self.tangential_compliance())
    }

    /// The coupling compliance c = (C_xn, C_yn) (1/Pa).
    pub fn coupling_compliance(&self) -> [f64; 2] {
        [self.c(0, 2), self.c(1, 2)]
    }

    /// The dimensionless coupling κ = (cᵀ C_tt⁻¹ c / C_nn)^(1/2) ∈ [0, 1), invariant under turns of
    /// the tangent axes.
    pub fn coupling(&self) -> f64 {
        let c = self.coupling_compliance();
        let e = self.tangential_modulus();
        let q = c[0] * (e[0][0] * c[0] + e[0][1] * c[1]) + c[1] * (e[1][0] * c[0] + e[1][1] * c[1]);
        (q / self.c(2, 2)).max(0.0).sqrt()
    }

    /// The first-order coupling ratio ε = |c|/C_nn: at a fixed normal approach a tangential force
    /// F_t changes the normal force by −cᵀF_t/C_nn (stick, incremental), at most μ ε F_n at the
    /// Coulomb limit |F_t| = μ F_n.
    pub fn coupling_ratio(&self) -> f64 {
        let c = self.coupling_compliance();
        c[0].hypot(c[1]) / self.c(2, 2)
    }

    /// The normal modulus with the coupling kept, [C⁻¹]_nn = E_n/(1 − κ²) (Pa): the normal stiffness
    /// at zero tangential displacement over 2a.
    pub fn coupled_normal_modulus(&self) -> f64 {
        self.compliance.inverse().col(2)[2]
    }

    /// The full stick stiffness 2a C⁻¹ (N/m) in (x, y, n) for a contact radius `a` (m).
    pub fn stiffness(&self, a: f64) -> DMat3 {
        self.compliance.inverse() * (2.0 * a)
    }

    /// The eigenvalues (min, max) of E_t (Pa).
    pub fn tangential_eigenvalues(&self) -> (f64, f64) {
        eigenvalues2(self.tangential_modulus())
    }

    /// The same tensor in the basis turned by φ (rad) about n: x' = cos φ x + sin φ y,
    /// y' = x' × n = −sin φ x + cos φ y.
    pub fn rotated(&self, phi: f64) -> Self {
        let (s, c) = phi.sin_cos();
        let r = DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        );
        Self {
            compliance: r.transpose() * self.compliance * r,
        }
    }

    /// Two bodies in the same physical contact frame: compliances add (eq 40 generalised). `None`
    /// is a rigid body.
    pub fn composite(&self, other: Option<&StickModuli>) -> Self {
        match other {
            Some(o) => Self {
                compliance: self.compliance + o.compliance,
            },
            None => *self,
        }
    }
}

/// Mindlin's per-body tangential modulus 4μ/(2 − ν) (Pa) of an isotropic body (K_t = 2a · this
/// = 8μa/(2 − ν)).
pub fn mindlin_modulus(shear: f64, poisson: f64) -> f64 {
    4.0 * shear / (2.0 - poisson)
}

/// The Voigt–Reuss–Hill isotropic averages (bulk K, shear μ) of a crystal (Pa), Hill 1952.
pub fn hill_moduli(stiffness: &Stiffness) -> (f64, f64) {
    let v = stiffness.voigt();
    let s = stiffness.compliance_voigt();
    let trace = |m: &[[f64; 6]; 6], a: usize| (a..a + 3).map(|i| m[i][i]).sum::<f64>();
    let off = |m: &[[f64; 6]; 6]| m[0][1] + m[1][2] + m[0][2];
    let kv = (trace(v, 0) + 2.0 * off(v)) / 9.0;
    let gv = (trace(v, 0) - off(v) + 3.0 * trace(v, 3)) / 15.0;
    let kr = 1.0 / (trace(&s, 0) + 2.0 * off(&s));
    let gr = 15.0 / (4.0 * trace(&s, 0) - 4.0 * off(&s) + 3.0 * trace(&s, 3));
    (0.5 * (kv + kr), 0.5 * (gv + gr))
}

/// Poisson's ratio ν = (3K − 2μ)/(2(3K + μ)) of an isotropic solid.
pub fn poisson_from_bulk_shear(bulk: f64, shear: f64) -> f64 {
    (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear))
}

/// The inverse of a 2 × 2 matrix.
fn inverse2(m: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ]
}

/// The eigenvalues (min, max) of a symmetric 2 × 2 matrix.
fn eigenvalues2(m: [[f64; 2]; 2]) -> (f64, f64) {
    let mean = 0.5 * (m[0][0] + m[1][1]);
    let half_diff = 0.5 * (m[0][0] - m[1][1]);
    let r = half_diff.hypot(0.5 * (m[0][1] + m[1][0]));
    (mean - r, mean + r)
}
