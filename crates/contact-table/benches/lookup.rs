//! Per-contact cost of the fast law: composite modulus from tables (two bodies of zirconia in random
//! orientations, eq 40 / Algorithm 3) plus the spherical force (eq 41), against isotropic Hertz on
//! the same contacts, and each grid scheme; plus table generation.
//! Run: `cargo bench -p contact-table`.
use aniso_elastic::{Material, Quadrature};
use contact_table::law::{composite_modulus, sphere_force, EccentricityTable};
use contact_table::{Grid, Interp, Law, ModulusTable, DEFAULT_GRID};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{DMat3, DQuat, DVec3};
use std::hint::black_box;

const BATCH: usize = 1024;

struct Contact {
    r1t: DMat3,
    r2t: DMat3,
    n: DVec3,
    delta: f64,
}

fn contacts() -> Vec<Contact> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..BATCH)
        .map(|_| {
            let q1 = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
            let q2 = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
            Contact {
                r1t: DMat3::from_quat(q1).transpose(),
                r2t: DMat3::from_quat(q2).transpose(),
                n: DVec3::new(u(), u(), u()).normalize(),
                delta: 1e-6 * (1.0 + u()),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let zr = Material::builtin("zirconia").unwrap();
    let cs = contacts();
    let r_eff = 2.5e-3;
    let mut g = c.benchmark_group("per_contact");
    g.throughput(Throughput::Elements(BATCH as u64));
    g.bench_function("isotropic_hertz", |b| {
        let e_star = 0.5 * 200e9 / 0.91;
        b.iter(|| {
            let mut sum = 0.0;
            for k in black_box(&cs) {
                // The normal is read so the loop touches the same data as the anisotropic one.
                let _ = k.n;
                sum += sphere_force(e_star, r_eff, k.delta).0;
            }
            sum
        })
    });
    for (label, grid) in [
        ("cube_cubic_64_default", DEFAULT_GRID),
        (
            "cube_bilinear_64",
            Grid::CubeMap {
                cells: 64,
                interp: Interp::Bilinear,
            },
        ),
        (
            "latlong_bilinear_100x50_paper",
            Grid::LatLong {
                n_alpha: 100,
                n_beta: 50,
            },
        ),
    ] {
        let t = ModulusTable::generate(&zr, Law::Truncated, grid, Quadrature::DEFAULT, &|_, _| {})
            .unwrap();
        g.bench_function(format!("anisotropic_{label}"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for k in black_box(&cs) {
                    let e = composite_modulus(&t, &k.r1t, Some((&t, &k.r2t)), k.n);
                    sum += sphere_force(e, r_eff, k.delta).0;
                }
                sum
            })
        });
    }
    g.finish();
    let ecc = EccentricityTable::new();
    c.bench_function("elliptic_force_from_eccentricity_table", |b| {
        b.iter(|| ecc.force(black_box(2e11), 1e6, 1.7e6, 1e-7))
    });
    let mut g = c.benchmark_group("generate");
    g.sample_size(10);
    for name in ["iron", "quartz", "zirconia"] {
        let m = Material::builtin(name).unwrap();
        g.bench_function(format!("{name}_default_grid"), |b| {
            b.iter(|| {
                ModulusTable::generate(
                    &m,
                    Law::Truncated,
                    DEFAULT_GRID,
                    Quadrature::DEFAULT,
                    &|_, _| {},
                )
                .unwrap()
            })
        });
    }
    g.bench_function("zirconia_latlong_40x20", |b| {
        b.iter(|| {
            ModulusTable::generate(
                &zr,
                Law::Truncated,
                Grid::LatLong {
                    n_alpha: 40,
                    n_beta: 20,
                },
                Quadrature::DEFAULT,
                &|_, _| {},
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
