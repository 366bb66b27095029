//! An independent check of the Barnett–Lothe quadrature of `green.rs` by Stroh's sextic
//! eigenvalue formalism (Ting, *Anisotropic Elasticity*, 1996, ch. 5–7).
//!
//! For a unit direction t and an orthonormal pair (m, n) of the plane perpendicular to t, with
//! Q = {mm}, R = {mn}, T = {nn} ({ab}_jk = a_i ℂ_ijkl b_l), the Stroh matrix is (Ting ch. 5)
//!
//! N = [[N1, N2], [N3, N1ᵀ]],  N1 = −T⁻¹Rᵀ,  N2 = T⁻¹,  N3 = R T⁻¹ Rᵀ − Q.
//!
//! Its eigenvalues p_α are never real for a positive definite ℂ. Taking the three with Im p > 0 and
//! their eigenvectors ξ_α = (a_α, b_α), normalised by 2 a_αᵀ b_α = 1 (plain transpose, not
//! conjugate; Ting ch. 5), the Barnett–Lothe tensor is L = −2i B Bᵀ with B = [b_1 b_2 b_3] (Ting
//! ch. 7, §7.5), real, symmetric and positive definite. The Green's function of Mowlavi & Kamrin (eq 23)
//! is G = 2πL, so h(θ) = n·L⁻¹·n/(2π) and Ẽ* = 1/(π a₀), a₀ the mean of h over θ ∈ [0, π).
//!
//! Here L is found from faer's dense eigensolver, with no γ-quadrature, and compared with
//! [`HalfSpace::barnett_lothe_l`] entry-wise and with [`Body::truncated_modulus`].

use aniso_elastic::stiffness::{ab_matrix, Tensor4};
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, Stiffness};
use faer::{c64, Mat};
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;

/// θ points (trapezoid rule over one period [0, π)) of the Stroh route's mean of h.
const N_THETA_STROH: usize = 128;

/// The 6 × 6 real Stroh matrix N for the pair (m, n) (Ting ch. 5), of ℂ/c₀ with the returned
/// scale c₀ = max |T_ij| (Pa). In pascals N2 ~ 1e-11 and N3 ~ 1e11: faer's eigensolver then returns
/// eigenvalues wrong by O(10³) (even spurious real ones), so the problem is made dimensionless.
/// The eigenvalues p_α do not change and L scales as ℂ, so L = c₀ L̃.
fn stroh_matrix(c: &Tensor4, m: DVec3, n: DVec3) -> (Mat<f64>, f64) {
    let (q, r, t) = (ab_matrix(c, m, m), ab_matrix(c, m, n), ab_matrix(c, n, n));
    let c0 = max_abs(t);
    let (q, r, t) = (q / c0, r / c0, t / c0);
    let ti = t.inverse();
    let n1 = -(ti * r.transpose());
    let n3 = r * ti * r.transpose() - q;
    // glam's `col(j)[i]` is element (i, j).
    let nm = Mat::from_fn(6, 6, |i, j| {
        let (bi, bj, i, j) = (i / 3, j / 3, i % 3, j % 3);
        match (bi, bj) {
            (0, 0) => n1.col(j)[i],
            (0, 1) => ti.col(j)[i],
            (1, 0) => n3.col(j)[i],
            _ => n1.col(i)[j], // N1ᵀ
        }
    });
    (nm, c0)
}

/// L = −2i B Bᵀ from the Stroh eigenvectors (normalised by 2aᵀb = 1), for the direction t = m × n.
/// Returns the real part and the largest |Im L_ij| relative to the largest |Re L_ij|.
fn stroh_l(c: &Tensor4, m: DVec3, n: DVec3) -> Result<(DMat3, f64), String> {
    let (nm, c0) = stroh_matrix(c, m, n);
    let eig = nm.eigen().map_err(|e| format!("Stroh eigensolve: {e:?}"))?;
    let (s, u) = (eig.S().column_vector(), eig.U());
    let upper: Vec<usize> = (0..6).filter(|&k| s[k].im > 0.0).collect();
    if upper.len() != 3 {
        return Err(format!(
            "expected 3 eigenvalues with Im p > 0, got {upper:?} of {s:?}"
        ));
    }
    let mut b = [[c64::new(0.0, 0.0); 3]; 3]; // b[α][i]
    for (alpha, &k) in upper.iter().enumerate() {
        let atb: c64 = (0..3).map(|i| u[(i, k)] * u[(i + 3, k)]).sum();
        let scale = (atb * 2.0).sqrt().inv(); // 2 aᵀb = 1
        for i in 0..3 {
            b[alpha][i] = u[(i + 3, k)] * scale;
        }
    }
    let l = |i: usize, j: usize| -> c64 {
        let bbt: c64 = (0..3).map(|a| b[a][i] * b[a][j]).sum();
        bbt * c64::new(0.0, -2.0 * c0)
    };
    let re = DMat3::from_cols_array_2d(&std::array::from_fn(|j| {
        std::array::from_fn(|i| l(i, j).re)
    }));
    let max_re = max_abs(re);
    let max_im = (0..9).map(|k| l(k % 3, k / 3).im.abs()).fold(0.0, f64::max);
    Ok((re, max_im / max_re))
}

fn max_abs(a: DMat3) -> f64 {
    a.to_cols_array()
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Ẽ*(n) = 1/(π a₀) by the Stroh route: h(θ) = n·L⁻¹·n/(2π) on `N_THETA_STROH` trapezoid points,
/// in the frame of green.rs (m = p = sin θ x − cos θ y, second vector n).
fn stroh_modulus(c: &Tensor4, n: DVec3) -> Result<f64, String> {
    let basis = ContactBasis::from_normal(n).map_err(|e| e.to_string())?;
    let mut sum = 0.0;
    for j in 0..N_THETA_STROH {
        let (s, co) = (j as f64 * PI / N_THETA_STROH as f64).sin_cos();
        let (l, _) = stroh_l(c, basis.x * s - basis.y * co, basis.n)?;
        sum += basis.n.dot(l.inverse() * basis.n) / (2.0 * PI);
    }
    Ok(1.0 / (PI * sum / N_THETA_STROH as f64))
}

/// n deterministic, nearly uniform directions on the unit sphere (Fibonacci lattice).
fn fibonacci_sphere(count: usize) -> Vec<DVec3> {
    aniso_elastic::modulus::fibonacci_sphere(count, 0.0)
}

/// Deterministic pseudo-random numbers in [−1, 1) (Knuth's 64-bit LCG).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Compares the two routes for `stiffness` in `dirs`: L entry-wise at three θ per direction (with
/// Im L ≈ 0, symmetry and positive definiteness) and Ẽ*. Returns the worst relative discrepancies
/// (L, Ẽ* vs DEFAULT, Ẽ* vs REFERENCE); panics beyond 1e-10 (L and Im L) or 1e-9 (Ẽ* vs
/// [`Quadrature::DEFAULT`], whose own truncation error is ~5e-11 at worst here) or 1e-11 (Ẽ* vs
/// [`Quadrature::REFERENCE`]).
fn compare_routes(name: &str, stiffness: &Stiffness, dirs: &[DVec3]) -> (f64, f64, f64) {
    let (body, half) = (Body::new(stiffness), HalfSpace::new(stiffness));
    let c = stiffness.tensor();
    let (mut worst_l, mut worst_im, mut worst_e, mut worst_ref) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for &n in dirs {
        let basis = ContactBasis::from_normal(n).unwrap();
        for theta in [0.0, 0.7, 2.3] {
            let p = basis.x * f64::sin(theta) - basis.y * f64::cos(theta);
            let (ls, im) = stroh_l(&c, p, basis.n).unwrap();
            let lq = half.barnett_lothe_l(p, basis.n, 128);
            let scale = max_abs(lq);
            let err = max_abs(ls - lq) / scale;
            let at = format!("{name} n={n} θ={theta}");
            assert!(im < 1e-10, "{at}: |Im L|/|Re L| = {im:e}");
            assert!(
                max_abs(ls - ls.transpose()) < 1e-10 * scale,
                "{at}: L not symmetric: {ls}"
            );
            let minor2 = ls.x_axis.x * ls.y_axis.y - ls.x_axis.y * ls.y_axis.x;
            let pd = ls.x_axis.x > 0.0 && minor2 > 0.0 && ls.determinant() > 0.0;
            assert!(pd, "{at}: L not positive definite: {ls}");
            assert!(
                err < 1e-10,
                "{at}: L Stroh {ls} vs quadrature {lq}: {err:e}"
            );
            (worst_l, worst_im) = (worst_l.max(err), worst_im.max(im));
        }
        let es = stroh_modulus(&c, n).unwrap();
        let eq = body.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
        let err = (es / eq - 1.0).abs();
        assert!(
            err < 1e-9,
            "{name} n={n}: Ẽ* Stroh {es} vs quadrature {eq}: {err:e}"
        );
        worst_e = worst_e.max(err);
        let eref = body.truncated_modulus(n, Quadrature::REFERENCE).unwrap();
        let err = (es / eref - 1.0).abs();
        assert!(
            err < 1e-11,
            "{name} n={n}: Ẽ* Stroh {es} vs REFERENCE quadrature {eref}: {err:e}"
        );
        worst_ref = worst_ref.max(err);
    }
    eprintln!(
        "{name}: max rel. discrepancy L {worst_l:.1e} (Im {worst_im:.1e}), \
         Ẽ* {worst_e:.1e} (DEFAULT) {worst_ref:.1e} (REFERENCE)"
    );
    (worst_l, worst_e, worst_ref)
}

/// Isotropic steel (E = 200 GPa, ν = 0.3) plus `delta` μ times a fixed pseudo-random symmetric
/// 6 × 6 perturbation (a triclinic material for δ ≠ 0).
fn perturbed_steel(delta: f64) -> Stiffness {
    let mut v = *Material::builtin("steel").unwrap().stiffness.voigt();
    let mu = v[3][3];
    let mut state = 0xA11CE_u64;
    let d: [[f64; 6]; 6] = std::array::from_fn(|_| std::array::from_fn(|_| lcg(&mut state)));
    for (a, row) in v.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x += delta * mu * 0.5 * (d[a][b] + d[b][a]);
        }
    }
    Stiffness::from_voigt(v).unwrap()
}

/// Steel: L = μ/(1 − ν) (I − ν t⊗t) and Ẽ* = E/(1 − ν²) (h = (1 − ν)/(2πμ)).
///
/// Isotropy is the degenerate case of Stroh's formalism (Ting 1996, ch. 5): p = i is a triple
/// eigenvalue of N with only two independent eigenvectors, so N is not diagonalisable, the computed
/// "eigenvectors" are nearly parallel with 2aᵀb → 0 and L = −2iBBᵀ is garbage (measured:
/// |Im L| ~ |Re L|, Ẽ* = NaN). We check that
/// degeneracy itself (all three p ≈ i, to the √ε accuracy of a defective eigenvalue), then take the
/// isotropic limit from perturbed, non-degenerate materials C ± δ: each agrees with the quadrature
/// tightly, and their mean (first-order terms in δ cancel) with the closed forms to O(δ²).
#[test]
fn isotropic_steel_as_a_limit() {
    let steel = Material::builtin("steel").unwrap().stiffness;
    let (e, nu) = (200e9, 0.3);
    let mu = e / (2.0 * (1.0 + nu));
    let e_star = e / (1.0 - nu * nu);
    let dirs = fibonacci_sphere(6);
    let mut worst_p = 0.0_f64;
    for &n in &dirs {
        let basis = ContactBasis::from_normal(n).unwrap();
        let (nm, _) = stroh_matrix(&steel.tensor(), basis.x, basis.n);
        let p = nm
            .eigen()
            .unwrap()
            .S()
            .column_vector()
            .iter()
            .copied()
            .collect::<Vec<c64>>();
        let dist = p
            .iter()
            .map(|p| (c64::new(0.0, p.im.signum()) - p).norm())
            .fold(0.0, f64::max);
        assert!(
            dist < 1e-6,
            "steel n={n}: Stroh eigenvalues {p:?} are not ±i"
        );
        worst_p = worst_p.max(dist);
    }
    eprintln!("steel: Stroh eigenvalues within {worst_p:.1e} of ±i");
    let delta = 1e-3;
    let (plus, minus) = (perturbed_steel(delta), perturbed_steel(-delta));
    compare_routes("steel + δ", &plus, &dirs);
    compare_routes("steel − δ", &minus, &dirs);
    let (mut worst_l, mut worst_e) = (0.0_f64, 0.0_f64);
    for &n in &dirs {
        let basis = ContactBasis::from_normal(n).unwrap();
        let p = basis.x * 0.6_f64.sin() - basis.y * 0.6_f64.cos();
        let t = p.cross(basis.n);
        let exact = (DMat3::IDENTITY - DMat3::from_cols(t * t.x, t * t.y, t * t.z) * nu)
            * (mu / (1.0 - nu));
        let l = (stroh_l(&plus.tensor(), p, basis.n).unwrap().0
            + stroh_l(&minus.tensor(), p, basis.n).unwrap().0)
            * 0.5;
        worst_l = worst_l.max(max_abs(l - exact) / max_abs(exact));
        let es = 0.5
            * (stroh_modulus(&plus.tensor(), n).unwrap()
                + stroh_modulus(&minus.tensor(), n).unwrap());
        worst_e = worst_e.max((es / e_star - 1.0).abs());
    }
    eprintln!("steel (mean of ±δ = {delta:e}) vs closed form: L {worst_l:.1e}, Ẽ* {worst_e:.1e}");
    assert!(
        worst_l < 1e-5 && worst_e < 1e-5,
        "isotropic limit: L {worst_l:e}, Ẽ* {worst_e:e}"
    );
}

#[test]
fn crystals_in_fibonacci_directions() {
    let dirs = fibonacci_sphere(24);
    for name in ["zirconia", "quartz", "iron", "sapphire", "tungsten"] {
        compare_routes(name, &Material::builtin(name).unwrap().stiffness, &dirs);
    }
}

/// A 'triclinic-looking' tensor: every one of the 21 Voigt entries is non-zero.
#[test]
fn randomly_rotated_zirconia() {
    let zirconia = Material::builtin("zirconia").unwrap().stiffness;
    let mut state = 0x5EED_u64;
    let dirs = fibonacci_sphere(8);
    for _ in 0..3 {
        let q = DQuat::from_xyzw(
            lcg(&mut state),
            lcg(&mut state),
            lcg(&mut state),
            lcg(&mut state),
        );
        let rotated = zirconia.rotated_by_quat(q.normalize()).unwrap();
        assert!(
            rotated.voigt().iter().flatten().all(|v| v.abs() > 1e6),
            "not triclinic-looking"
        );
        compare_routes("rotated zirconia", &rotated, &dirs);
    }
}
