//! Exact against truncated and ad hoc laws for the paper's setup (§5.2: rigid flat, δ = 100 nm,
//! M = 1 µm⁻¹, N = M/(1 − e_g²)), at a few directions.
//! Run: `cargo run --release -p contact-exact --example compare`
use aniso_elastic::modulus::{normal_from_angles, polar_axes};
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature};
use contact_exact::{elliptic_hertz, exact_law, ContactBody, ExactSettings, Gap};

fn main() {
    for name in ["iron", "quartz", "zirconia"] {
        let st = Material::builtin(name).unwrap().stiffness;
        let hs = HalfSpace::new(&st);
        let body = Body::new(&st);
        for eg in [0.0, 0.5, 0.9] {
            let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
            for (alpha, beta) in [(0.3, 0.4), (1.2, 1.0), (2.5, 1.5)] {
                let n = normal_from_angles(alpha, beta);
                let (ea, _) = polar_axes(alpha, beta);
                let basis = ContactBasis::new(n, ea).unwrap();
                let t0 = std::time::Instant::now();
                let ex = exact_law(
                    &[ContactBody {
                        half_space: &hs,
                        basis,
                    }],
                    gap,
                    1e-7,
                    ExactSettings::default(),
                );
                let dt = t0.elapsed();
                let tr = elliptic_hertz(
                    body.truncated_modulus(n, Quadrature::DEFAULT).unwrap(),
                    gap,
                    1e-7,
                )
                .unwrap();
                let ad = elliptic_hertz(body.adhoc(n).unwrap().e_star, gap, 1e-7).unwrap();
                match ex {
                    Ok(ex) => println!(
                        "{name:8} eg={eg} ({alpha},{beta}): exact F={:.6e} e={:.4} phi={:.4} res={:.1e} it={} [{:?}] | trunc {:+.3e} adhoc {:+.3e}",
                        ex.contact.force, ex.contact.e, ex.contact.phi, ex.residual, ex.iterations, dt,
                        tr.force / ex.contact.force - 1.0, ad.force / ex.contact.force - 1.0
                    ),
                    Err(e) => println!("{name} eg={eg} ({alpha},{beta}): ERROR {e}"),
                }
            }
        }
    }
}
