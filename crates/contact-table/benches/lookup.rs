//! Per-contact cost of the fast law: composite modulus from tables (two bodies of zirconia in random
//! orientations, eq 40 / Algorithm 3) plus the spherical force (eq 41), against isotropic Hertz on
//! the same contacts, and each grid scheme; plus table generation.
//! Run: `cargo bench -p contact-table`.
use aniso_elastic::{Material, Quadrature};
use contact_table::batch::{composite_moduli, composite_moduli_f32};
use contact_table::law::{composite_modulus, sphere_force, EccentricityTable};
use contact_table::random::XorShift64;
use contact_table::{Grid, Interp, Law, ModulusTable};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{DMat3, DVec3};
use std::hint::black_box;

/// A DEM-like working set: orientations of `PARTICLES` bodies and `CONTACTS` contacts between
/// random pairs — more contacts than a branch predictor can memorise across repetitions (with a
/// few hundred repeated contacts it learns their face sequence and flatters branchy code).
const PARTICLES: usize = 4096;
const CONTACTS: usize = 16384;

struct Contact {
    i: usize,
    j: usize,
    n: DVec3,
    delta: f64,
}

fn scene() -> (Vec<DMat3>, Vec<Contact>) {
    let mut rng = XorShift64::new(0x2545_f491_4f6c_dd1d);
    let rt = (0..PARTICLES)
        .map(|_| DMat3::from_quat(rng.cube_quaternion()).transpose())
        .collect();
    let mut u = move || rng.symmetric();
    let index = |x: f64| ((x + 1.0) * 0.5 * PARTICLES as f64) as usize % PARTICLES;
    let cs = (0..CONTACTS)
        .map(|_| Contact {
            i: index(u()),
            j: index(u()),
            n: DVec3::new(u(), u(), u()).normalize(),
            delta: 1e-6 * (1.0 + u()),
        })
        .collect();
    (rt, cs)
}

fn bench(c: &mut Criterion) {
    let zr = Material::builtin("zirconia").unwrap();
    let (rt, cs) = scene();
    let r_eff = 2.5e-3;
    let mut g = c.benchmark_group("per_contact");
    g.throughput(Throughput::Elements(CONTACTS as u64));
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
    let default = ModulusTable::generate(
        &zr,
        Law::Truncated,
        Law::Truncated.default_grid(),
        Quadrature::DEFAULT,
        &|_, _| {},
    )
    .unwrap();
    // The DEM's path: both crystal-frame normals into buffers, batched lookups, eq 40, eq 41.
    let (mut n1, mut n2) = (vec![DVec3::ZERO; CONTACTS], vec![DVec3::ZERO; CONTACTS]);
    let (mut e1, mut e2) = (vec![0.0; CONTACTS], vec![0.0; CONTACTS]);
    g.bench_function("anisotropic_cube_cubic_48_default_batched", |b| {
        b.iter(|| {
            for (k, c) in black_box(&cs).iter().enumerate() {
                n1[k] = rt[c.i] * c.n;
                n2[k] = rt[c.j] * c.n;
            }
            default.lookup_many(&n1, &mut e1);
            default.lookup_many(&n2, &mut e2);
            let mut sum = 0.0;
            for (k, c) in cs.iter().enumerate() {
                let e = e1[k] * e2[k] / (e1[k] + e2[k]);
                sum += sphere_force(e, r_eff, c.delta).0;
            }
            sum
        })
    });
    // The same in chunks of 64 contacts, as the DEM's force loop works: the buffers stay in L1
    // and only the contacts, the orientations and the table compete for L2.
    g.bench_function("anisotropic_cube_cubic_48_default_chunked", |b| {
        const CHUNK: usize = 64;
        let (mut n12, mut e12) = ([DVec3::ZERO; 2 * CHUNK], [0.0; 2 * CHUNK]);
        b.iter(|| {
            let mut sum = 0.0;
            for chunk in black_box(&cs).chunks(CHUNK) {
                let m = chunk.len();
                for (k, c) in chunk.iter().enumerate() {
                    n12[k] = rt[c.i] * c.n;
                    n12[m + k] = rt[c.j] * c.n;
                }
                default.lookup_many(&n12[..2 * m], &mut e12[..2 * m]);
                for (k, c) in chunk.iter().enumerate() {
                    let (a, b) = (e12[k], e12[m + k]);
                    sum += sphere_force(a * b / (a + b), r_eff, c.delta).0;
                }
            }
            sum
        })
    });
    // The batched law (`batch`): AVX2 rotations, lookups and eq 40 in blocks of 64, then eq 41;
    // in f64 (the single-contact law to the bit) and in f32 (eight lookups per register).
    let mut e = vec![0.0; CONTACTS];
    for (label, f32_lookups) in [("batch_f64", false), ("batch_f32", true)] {
        g.bench_function(format!("anisotropic_cube_cubic_48_default_{label}"), |b| {
            b.iter(|| {
                let cs = black_box(&cs);
                let pair = |k: usize| (&rt[cs[k].i], &rt[cs[k].j], cs[k].n);
                if f32_lookups {
                    composite_moduli_f32(&default, &default, pair, &mut e);
                } else {
                    composite_moduli(&default, &default, pair, &mut e);
                }
                let mut sum = 0.0;
                for (c, &e) in cs.iter().zip(&e) {
                    sum += sphere_force(e, r_eff, c.delta).0;
                }
                sum
            })
        });
    }
    g.bench_function("anisotropic_cube_cubic_48_default", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for k in black_box(&cs) {
                let e = composite_modulus(&default, &rt[k.i], Some((&default, &rt[k.j])), k.n);
                sum += sphere_force(e, r_eff, k.delta).0;
            }
            sum
        })
    });
    // The same interpolant from the node values (the form before per-cell polynomials).
    g.bench_function("anisotropic_cube_cubic_48_node_form", |b| {
        let (grid, values) = (default.grid(), &default.data().values);
        b.iter(|| {
            let mut sum = 0.0;
            for k in black_box(&cs) {
                let a = grid.interpolate(values, rt[k.i] * k.n);
                let b = grid.interpolate(values, rt[k.j] * k.n);
                sum += sphere_force(a * b / (a + b), r_eff, k.delta).0;
            }
            sum
        })
    });
    for (label, grid) in [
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
                    let e = composite_modulus(&t, &rt[k.i], Some((&t, &rt[k.j])), k.n);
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
                    Law::Truncated.default_grid(),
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
