//! One contact-modulus evaluation along a direction, at the default quadrature (relative accuracy
//! about 1e-10, docs/green-convergence.md). Run: `cargo bench -p aniso-elastic`.
use aniso_elastic::{Body, Material, Quadrature};
use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n = DVec3::new(0.3, -0.5, 0.81);
    for name in ["iron", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        c.bench_function(&format!("truncated_modulus/{name}/default"), |b| {
            b.iter(|| {
                body.truncated_modulus(black_box(n), Quadrature::DEFAULT)
                    .unwrap()
            })
        });
        c.bench_function(&format!("adhoc_modulus/{name}"), |b| {
            b.iter(|| body.adhoc(black_box(n)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
