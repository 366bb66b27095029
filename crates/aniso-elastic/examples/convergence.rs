//! Convergence study of the Green's-function quadrature (docs/green-convergence.md):
//! the largest relative error of Ẽ* = 1/(π a₀) over 200 random directions, for N_θ = N_γ = N,
//! against a 128 × 128 reference, for iron, quartz and zirconia. Also the error when only one of
//! the two counts is reduced.
//!
//! Run: `cargo run --release -p aniso-elastic --example convergence`
use aniso_elastic::{Body, Material, Quadrature};

fn main() {
    let dirs = aniso_elastic::modulus::fibonacci_sphere(200, 0.1);
    let ns = [8, 12, 16, 20, 24, 28, 32, 48];
    println!(
        "| material | quantity | {} |",
        ns.map(|n| format!("N = {n}")).join(" | ")
    );
    println!("|---|---|{}", "---|".repeat(ns.len()));
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        let reference: Vec<f64> = dirs
            .iter()
            .map(|&n| body.truncated_modulus(n, Quadrature::REFERENCE).unwrap())
            .collect();
        let err = |q: Quadrature| {
            dirs.iter()
                .zip(&reference)
                .map(|(&n, r)| ((body.truncated_modulus(n, q).unwrap() - r) / r).abs())
                .fold(0.0_f64, f64::max)
        };
        let row = |label: &str, f: &dyn Fn(usize) -> Quadrature| {
            let cells: Vec<String> = ns.iter().map(|&n| format!("{:.1e}", err(f(n)))).collect();
            println!("| {name} | {label} | {} |", cells.join(" | "));
        };
        row("N_θ = N_γ = N", &|n| Quadrature {
            n_theta: n,
            n_gamma: n,
        });
        row("N_θ = N, N_γ = 128", &|n| Quadrature {
            n_theta: n,
            n_gamma: 128,
        });
        row("N_θ = 128, N_γ = N", &|n| Quadrature {
            n_theta: 128,
            n_gamma: n,
        });
    }
}
