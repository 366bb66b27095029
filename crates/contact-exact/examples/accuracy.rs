//! The paper's accuracy study (§5.2.2, eq 50): mean and largest relative error of the truncated and
//! ad hoc laws against the exact law over the hemisphere, rigid flat, δ = 100 nm, M = 1 µm⁻¹,
//! N = M/(1 − e_g²), gap x axis along e_α; 48 × 16 directions.
//!
//! Run: `cargo run --release -p contact-exact --example accuracy`
use aniso_elastic::Material;
use contact_exact::study::hemisphere_study;
use contact_exact::Gap;

fn main() {
    println!("| material | e_g | mean err truncated | max err truncated | mean err ad hoc | max err ad hoc |");
    println!("|---|---|---|---|---|---|");
    for name in ["iron", "quartz", "zirconia"] {
        let st = Material::builtin(name).unwrap().stiffness;
        for eg in [0.0, 0.5, 0.7, 0.9] {
            let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
            let s = hemisphere_study(&st, gap, 1e-7, 48, 16).unwrap();
            println!(
                "| {name} | {eg} | {:.3}% | {:.3}% | {:.2}% | {:.2}% |",
                100.0 * s.truncated.mean_rel_error,
                100.0 * s.truncated.max_rel_error,
                100.0 * s.adhoc.mean_rel_error,
                100.0 * s.adhoc.max_rel_error
            );
        }
    }
}
