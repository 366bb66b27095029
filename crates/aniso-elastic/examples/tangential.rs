//! The figures of docs/tangential.md: for every built-in material over a Fibonacci sphere of
//! contact normals, the couplings κ and ε of one body (on a rigid flat) and of two bodies of the material
//! in random orientations, the range of the eigenvalues of E_t against Mindlin's 4μ/(2 − ν) with
//! Voigt–Reuss–Hill constants, the range of E_n, and the convergence of E_t with the quadrature.
//!
//! Run: `cargo run --release -p aniso-elastic --example tangential`
use aniso_elastic::modulus::fibonacci_sphere;
use aniso_elastic::tangential::{hill_moduli, mindlin_modulus, poisson_from_bulk_shear};
use aniso_elastic::{Body, ContactBasis, Material, Quadrature, StickModuli};
use glam::{DQuat, DVec3};

/// Directions sampled for the single-body statistics.
const DIRECTIONS: usize = 2000;
/// Random pairs sampled for the two-body coupling.
const PAIRS: usize = 2000;

fn main() {
    let dirs = fibonacci_sphere(DIRECTIONS, 0.1);
    println!(
        "## Coupling (one body on a rigid flat; two bodies of the material, random orientations)\n"
    );
    println!("| material | max κ | mean κ | max κ²/(1−κ²) | mean κ²/(1−κ²) | max ε | mean ε | two bodies: max κ | mean κ | max ε | mean ε |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut moduli_rows = vec![];
    for name in Material::builtin_names() {
        let stiffness = Material::builtin(name).unwrap().stiffness;
        let body = Body::new(&stiffness);
        let single: Vec<StickModuli> = dirs
            .iter()
            .map(|&n| moduli(&body, n, n.any_orthonormal_vector()))
            .collect();
        let k: Vec<f64> = single.iter().map(StickModuli::coupling).collect();
        let eps: Vec<f64> = single.iter().map(StickModuli::coupling_ratio).collect();
        let (pk, pe): (Vec<f64>, Vec<f64>) = pair_couplings(&body).into_iter().unzip();
        println!(
            "| {name} | {:.4} | {:.4} | {:.2e} | {:.2e} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            max(&k),
            mean(&k),
            cost(max(&k)),
            mean(&k.iter().map(|&v| cost(v)).collect::<Vec<_>>()),
            max(&eps),
            mean(&eps),
            max(&pk),
            mean(&pk),
            max(&pe),
            mean(&pe)
        );
        moduli_rows.push(moduli_row(name, &stiffness, &single));
    }
    println!("\n## E_t eigenvalues and E_n over all directions (GPa) against Mindlin with Voigt–Reuss–Hill μ, ν\n");
    println!("| material | min λ(E_t) | max λ(E_t) | max λ₂/λ₁ | mean of (λ₁+λ₂)/2 | Mindlin–VRH 4μ/(2−ν) | min E_n | max E_n | VRH E* |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for row in moduli_rows {
        println!("{row}");
    }
    convergence(&dirs[..200]);
}

/// The stick moduli of `body` with normal `n` and tangent hint `x` (crystal frame).
fn moduli(body: &Body, n: DVec3, x: DVec3) -> StickModuli {
    let basis = ContactBasis::new(n, x).unwrap();
    body.stick_moduli(&basis, Quadrature::DEFAULT).unwrap()
}

/// (κ, ε) of the composite of two bodies of one material, each in a random orientation, sharing the
/// contact frame x = X, n = Z of the laboratory: the crystal components of a laboratory vector v
/// are q⁻¹ v for a body turned by q.
fn pair_couplings(body: &Body) -> Vec<(f64, f64)> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    (0..PAIRS)
        .map(|_| {
            let (q1, q2) = (random_quat(&mut state), random_quat(&mut state));
            let m1 = moduli(body, q1.inverse() * DVec3::Z, q1.inverse() * DVec3::X);
            let m2 = moduli(body, q2.inverse() * DVec3::Z, q2.inverse() * DVec3::X);
            let both = m1.composite(Some(&m2));
            (both.coupling(), both.coupling_ratio())
        })
        .collect()
}

/// One row of the moduli table.
fn moduli_row(name: &str, stiffness: &aniso_elastic::Stiffness, single: &[StickModuli]) -> String {
    let (lo, hi, mid, en_lo, en_hi) = single.iter().fold(
        (f64::INFINITY, 0.0_f64, 0.0, f64::INFINITY, 0.0_f64),
        |(lo, hi, mid, a, b), m| {
            let (l1, l2) = m.tangential_eigenvalues();
            let en = m.normal_modulus();
            (
                lo.min(l1),
                hi.max(l2),
                mid + 0.5 * (l1 + l2),
                a.min(en),
                b.max(en),
            )
        },
    );
    let ratio = single
        .iter()
        .map(|m| {
            let (l1, l2) = m.tangential_eigenvalues();
            l2 / l1
        })
        .fold(1.0_f64, f64::max);
    let (bulk, shear) = hill_moduli(stiffness);
    let nu = poisson_from_bulk_shear(bulk, shear);
    let young = 2.0 * shear * (1.0 + nu);
    let g = |v: f64| v / 1e9;
    format!(
        "| {name} | {:.1} | {:.1} | {:.3} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
        g(lo),
        g(hi),
        ratio,
        g(mid / single.len() as f64),
        g(mindlin_modulus(shear, nu)),
        g(en_lo),
        g(en_hi),
        g(young / (1.0 - nu * nu))
    )
}

/// Largest relative error of E_t (max entry) over `dirs`, N_θ = N_γ = N against 128 × 128.
fn convergence(dirs: &[DVec3]) {
    let ns = [8, 12, 16, 20, 24, 28, 32];
    println!("\n## Quadrature convergence of E_t (max |ΔE_t|/max|E_t| over 200 directions vs 128 × 128)\n");
    println!(
        "| material | {} |",
        ns.map(|n| format!("N = {n}")).join(" | ")
    );
    println!("|---|{}", "---|".repeat(ns.len()));
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        let tensor = |n: DVec3, q: Quadrature| {
            let basis = ContactBasis::from_normal(n).unwrap();
            body.stick_moduli(&basis, q).unwrap().tangential_modulus()
        };
        let reference: Vec<_> = dirs
            .iter()
            .map(|&n| tensor(n, Quadrature::REFERENCE))
            .collect();
        let cells: Vec<String> = ns
            .iter()
            .map(|&k| {
                let q = Quadrature::new(k, k).unwrap();
                let worst = dirs
                    .iter()
                    .zip(&reference)
                    .map(|(&n, r)| {
                        let t = tensor(n, q);
                        let scale = r.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
                        (0..4)
                            .map(|i| (t[i / 2][i % 2] - r[i / 2][i % 2]).abs() / scale)
                            .fold(0.0, f64::max)
                    })
                    .fold(0.0, f64::max);
                format!("{worst:.1e}")
            })
            .collect();
        println!("| {name} | {} |", cells.join(" | "));
    }
}

/// The relative change κ²/(1 − κ²) of the normal stiffness when the coupling is kept.
fn cost(k: f64) -> f64 {
    k * k / (1.0 - k * k)
}

fn max(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |a, &b| a.max(b))
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// A uniformly distributed random rotation (Shoemake 1992) from a 64-bit LCG.
fn random_quat(state: &mut u64) -> DQuat {
    let mut u = || {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (u1, u2, u3) = (u(), u(), u());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    )
}
