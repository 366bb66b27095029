//! Speed of the exact law: the (e, φ) solve from precomputed Fourier coefficients, and the whole
//! law from material and orientation; the elliptic Hertz law for comparison.
//! Run: `cargo bench -p contact-exact`.
use aniso_elastic::modulus::{normal_from_angles, polar_axes};
use aniso_elastic::{ContactBasis, HalfSpace, Material};
use contact_exact::exact::summed_coefficients;
use contact_exact::{elliptic_hertz, exact_law, solve_exact, ContactBody, ExactSettings, Gap};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let hs = HalfSpace::new(&Material::builtin("zirconia").unwrap().stiffness);
    let (alpha, beta) = (1.2, 1.0);
    let basis =
        ContactBasis::new(normal_from_angles(alpha, beta), polar_axes(alpha, beta).0).unwrap();
    let bodies = [ContactBody {
        half_space: &hs,
        basis,
    }];
    let coeffs = summed_coefficients(&bodies, ExactSettings::default()).unwrap();
    for (label, eg) in [("circular", 0.0), ("eg0.7", 0.7), ("eg0.9", 0.9)] {
        let gap = Gap::new(1e6, 1e6 / (1.0 - eg * eg)).unwrap();
        c.bench_function(&format!("exact_solve/zirconia/{label}"), |b| {
            b.iter(|| solve_exact(black_box(&coeffs), gap, 1e-7).unwrap())
        });
        c.bench_function(&format!("exact_law_end_to_end/zirconia/{label}"), |b| {
            b.iter(|| exact_law(black_box(&bodies), gap, 1e-7, ExactSettings::default()).unwrap())
        });
        c.bench_function(&format!("elliptic_hertz/{label}"), |b| {
            b.iter(|| elliptic_hertz(black_box(2e11), gap, 1e-7).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
