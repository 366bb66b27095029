//! The paper's accuracy study (§5.2.2, eq 50): mean relative error of the truncated and ad hoc laws
//! against the exact law over the hemisphere, rigid flat, δ = 100 nm, M = 1 µm⁻¹, N = M/(1 − e_g²),
//! gap x axis along e_α. Also the largest single-direction error.
//!
//! Hemisphere quadrature: 48 midpoints in α times 16 Gauss–Legendre nodes in cos β ∈ [0, 1]
//! (eq 50's weight sin β dβ = d cos β).
//!
//! Run: `cargo run --release -p contact-exact --example accuracy`
use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature};
use contact_exact::{elliptic_hertz, exact_law, ContactBody, ExactSettings, Gap};
use glam::DVec3;

/// Gauss–Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence).
fn gauss_legendre01(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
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
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            (0.5 * (x + 1.0), 0.5 * w)
        })
        .collect()
}

fn main() {
    let (n_alpha, n_mu) = (48, 16);
    let nodes = gauss_legendre01(n_mu);
    println!("| material | e_g | mean err truncated | max err truncated | mean err ad hoc | max err ad hoc |");
    println!("|---|---|---|---|---|---|");
    for name in ["iron", "quartz", "zirconia"] {
        let st = Material::builtin(name).unwrap().stiffness;
        let hs = HalfSpace::new(&st);
        let body = Body::new(&st);
        for eg in [0.0, 0.5, 0.7, 0.9] {
            let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
            let (mut mt, mut ma, mut xt, mut xa) = (0.0, 0.0, 0.0_f64, 0.0_f64);
            for i in 0..n_alpha {
                let alpha = std::f64::consts::TAU * (i as f64 + 0.5) / n_alpha as f64;
                for &(mu, w) in &nodes {
                    let beta = mu.acos();
                    let n = DVec3::new(alpha.cos() * beta.sin(), alpha.sin() * beta.sin(), mu);
                    let basis = ContactBasis::new(n, polar_axes(alpha, beta).0).unwrap();
                    let fe = exact_law(
                        &[ContactBody {
                            half_space: &hs,
                            basis,
                        }],
                        gap,
                        1e-7,
                        ExactSettings::default(),
                    )
                    .unwrap()
                    .contact
                    .force;
                    let ft = elliptic_hertz(
                        body.truncated_modulus(n, Quadrature::DEFAULT).unwrap(),
                        gap,
                        1e-7,
                    )
                    .unwrap()
                    .force;
                    let fa = elliptic_hertz(body.adhoc(n).unwrap().e_star, gap, 1e-7)
                        .unwrap()
                        .force;
                    let (et, ea) = (((ft - fe) / fe).abs(), ((fa - fe) / fe).abs());
                    mt += w * et / n_alpha as f64;
                    ma += w * ea / n_alpha as f64;
                    xt = xt.max(et);
                    xa = xa.max(ea);
                }
            }
            println!(
                "| {name} | {eg} | {:.3}% | {:.3}% | {:.2}% | {:.2}% |",
                100.0 * mt,
                100.0 * xt,
                100.0 * ma,
                100.0 * xa
            );
        }
    }
}
