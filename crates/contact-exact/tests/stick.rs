//! A second route to the stick compliance of `aniso_elastic::tangential`: convolve the stick
//! traction p(ξ) = P₀ (1 − |ξ|²/a²)^(−1/2) f (P₀ = 1/(2πa²), unit total force along f) with the
//! surface Green's tensor numerically over the disk and read the displacement at points of it. The
//! tangential-and-normal counterpart of `displacement.rs`.
//!
//! In polar coordinates centred at the field point x, ξ = x + r e_ψ, the Green's tensor
//! U(x − ξ) = K(ψ + π)/r (K(ψ) = r·U at angle ψ) and the Jacobian r cancels its 1/r:
//!
//! u(x) = ∫₀^{2π} K(ψ + π) R(ψ) dψ · f,  R(ψ) = ∫₀^{r₁(ψ)} p(x + r e_ψ) dr.
//!
//! Along the ray 1 − |ξ|²/a² = (r₁ − r)(r + r₂)/a² with r₁, r₂ = s ∓ x·e_ψ, s = ((x·e_ψ)² + a² −
//! |x|²)^(1/2). R is integrated by tanh–sinh quadrature (step h; the inverse square root at r₁ is
//! absorbed by its end clustering), ψ by the trapezoid rule with an odd number N of points, so that
//! ψ and ψ + π are never both samples and the pairing argument of the module doc is not built in.
//! K(ψ) is the even tensor L⁻¹(t(ψ))/(2π) evaluated at each ψ (γ rule with 64 points, converged to
//! ~4e-15 by docs/green-convergence.md).
//!
//! Prediction: u = C f/(2a) at every point, C = [`HalfSpace::contact_compliance`] (128 × 128 rule).
//! The convergence in (N, h) is printed and asserted; the odd part of the Green's tensor is
//! illustrated on the isotropic kernel (Cerruti–Boussinesq) at the end.

use aniso_elastic::{ContactBasis, HalfSpace, Material, Quadrature};
use glam::{DMat3, DVec3};
use std::f64::consts::PI;

/// Contact radius (m); the check is scale-free.
const A: f64 = 2e-4;

/// Field points as fractions of a, in the (x, y) axes of the contact basis.
const POINTS: [(f64, f64); 4] = [(0.0, 0.0), (0.35, 0.2), (-0.5, 0.45), (0.1, -0.8)];

/// R(ψ) = ∫₀^{r₁} P₀ (1 − |x + r e|²/a²)^(−1/2) dr by tanh–sinh with step `h`:
/// r = (r₁/2)(1 + tanh u), u = (π/2) sinh t, r₁ − r and r formed without cancellation.
fn ray_integral(x: [f64; 2], e: [f64; 2], h: f64) -> f64 {
    let xe = x[0] * e[0] + x[1] * e[1];
    let s = (xe * xe + A * A - (x[0] * x[0] + x[1] * x[1])).sqrt();
    let (r1, r2) = (s - xe, s + xe);
    let p0 = 1.0 / (2.0 * PI * A * A);
    let kmax = (4.5 / h).ceil() as i64;
    let mut sum = 0.0;
    for k in -kmax..=kmax {
        let t = k as f64 * h;
        let u = 0.5 * PI * t.sinh();
        let to_end = r1 / (1.0 + (2.0 * u).exp());
        let from_start = r1 / (1.0 + (-2.0 * u).exp());
        let weight = 0.5 * r1 * 0.5 * PI * t.cosh() / u.cosh().powi(2);
        sum += weight * A / (to_end * (from_start + r2)).sqrt();
    }
    p0 * sum * h
}

/// The displacement matrix at x (force in crystal components → displacement), kernel `k(ψ)` =
/// r·U at polar angle ψ from the basis x axis, N trapezoid points in ψ, tanh–sinh step h.
fn convolve(k: &dyn Fn(f64) -> DMat3, x: [f64; 2], n: usize, h: f64) -> DMat3 {
    let dpsi = 2.0 * PI / n as f64;
    let mut sum = DMat3::ZERO;
    for j in 0..n {
        let psi = (j as f64 + 0.5) * dpsi;
        let (s, c) = psi.sin_cos();
        sum += k(psi + PI) * ray_integral(x, [c, s], h);
    }
    sum * dpsi
}

fn max_abs(m: DMat3) -> f64 {
    m.to_cols_array()
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
}

/// Worst max|u − C/(2a)| / max|C/(2a)| over the field points.
fn worst_error(k: &dyn Fn(f64) -> DMat3, want: DMat3, n: usize, h: f64) -> f64 {
    POINTS
        .iter()
        .map(|&(f1, f2)| max_abs(convolve(k, [f1 * A, f2 * A], n, h) - want) / max_abs(want))
        .fold(0.0, f64::max)
}

/// The convolution converges to the uniform C/(2a) at every point, for iron, quartz and zirconia in
/// a general direction: the error falls geometrically with N (at fine h) and doubly exponentially
/// with h (at large N); the finest pair is asserted to 1e-12.
#[test]
fn stick_traction_gives_uniform_displacement() {
    let n_dir = DVec3::new(0.41, -0.28, 0.87);
    for name in ["iron", "quartz", "zirconia"] {
        let hs = HalfSpace::new(&Material::builtin(name).unwrap().stiffness);
        let basis = ContactBasis::new(n_dir, DVec3::new(0.2, 1.0, -0.1)).unwrap();
        let want = hs
            .contact_compliance(n_dir, Quadrature::REFERENCE)
            .unwrap()
            .crystal
            / (2.0 * A);
        let green = |psi: f64| hs.surface_green_even(&basis, psi, 64);
        let mut line = format!("{name}: N at h = 1/16:");
        let mut prev = f64::INFINITY;
        for n in [25, 51, 101, 201] {
            let err = worst_error(&green, want, n, 1.0 / 16.0);
            line += &format!(" {n}: {err:.1e};");
            if prev > 1e-13 {
                assert!(
                    err < prev,
                    "{name}: no convergence in N ({n}: {err:e} after {prev:e})"
                );
            }
            prev = err;
        }
        line += " h at N = 201:";
        for h in [0.5, 0.25, 0.125] {
            line += &format!(" {h}: {:.1e};", worst_error(&green, want, 201, h));
        }
        eprintln!("{line}");
        assert!(prev < 1e-12, "{name}: convolution vs C/(2a): {prev:e}");
    }
}

/// The odd part of the isotropic Green's tensor, β (n⊗t − t⊗n)/r with β = (1 − 2ν)/(4πμ)
/// (Boussinesq's radial and Cerruti's normal surface displacements, Johnson 1985 ch. 3;
/// antisymmetric by reciprocity U_ij(x) = U_ji(−x)): under the stick traction it gives a
/// displacement that vanishes at the centre and is odd in x, hence does no work against the even
/// traction and leaves the compliance C unchanged, but is not uniform. Printed: its size at
/// |x| = a/2 against the uniform tangential displacement (2 − ν)/(8μa).
#[test]
fn odd_part_is_odd_and_does_no_work() {
    let (e, nu) = (200e9, 0.3);
    let mu = e / (2.0 * (1.0 + nu));
    let basis = ContactBasis::from_normal(DVec3::Z).unwrap();
    let beta = (1.0 - 2.0 * nu) / (4.0 * PI * mu);
    let n = basis.n;
    let odd = |psi: f64| {
        let t = basis.x * psi.cos() + basis.y * psi.sin();
        (DMat3::from_cols(n * t.x, n * t.y, n * t.z) - DMat3::from_cols(t * n.x, t * n.y, t * n.z))
            * beta
    };
    let uniform = (2.0 - nu) / (8.0 * mu * A);
    let centre = max_abs(convolve(&odd, [0.0, 0.0], 201, 1.0 / 16.0));
    assert!(
        centre < 1e-13 * uniform,
        "odd part at the centre: {centre:e}"
    );
    let mut largest = 0.0_f64;
    for &(f1, f2) in &POINTS[1..] {
        let plus = convolve(&odd, [f1 * A, f2 * A], 201, 1.0 / 16.0);
        let minus = convolve(&odd, [-f1 * A, -f2 * A], 201, 1.0 / 16.0);
        assert!(
            max_abs(plus + minus) < 1e-13 * uniform,
            "not odd at ({f1}, {f2})"
        );
        largest = largest.max(max_abs(plus));
    }
    let half = max_abs(convolve(&odd, [0.5 * A, 0.0], 201, 1.0 / 16.0));
    eprintln!(
        "isotropic ν = {nu}: odd-part displacement at |x| = a/2 is {:.3} of the uniform tangential \
         one (largest at the test points {:.3})",
        half / uniform,
        largest / uniform
    );
    assert!(
        half > 0.01 * uniform,
        "the odd part should not vanish off-centre"
    );
}
