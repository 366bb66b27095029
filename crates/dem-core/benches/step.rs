//! Cost of a whole DEM step (Appendix H) per particle with the isotropic Hertz law against the
//! anisotropic law (zirconia bodies in random orientations, the default truncated table, eq 40 +
//! eq 58), on the same scene, one thread: the ratio the fast law's speed target is about, measured
//! where the law runs, with the neighbour list, damping, walls and integration around it.
//!
//! The scene is built here, so the bench needs no file: 9680 spheres (d = 1 cm, ρ = 5680 kg/m³,
//! the DEM benchmark's) on a face-centred cubic lattice whose neighbours overlap by δ₀ = 1e-3 d,
//! 11 × 11 cells periodic in x and y, 40 (001) layers between a floor and a ceiling that overlap
//! the outer layers by δ₀ too (a rigid wall's Hertz contact is 2√2 times as stiff as a pair's and
//! carries the four pairs' vertical components, 4/√2 times a pair's force), under gravity,
//! without damping, with random velocities, so that the spheres vibrate for the whole measurement
//! and the normals turn. Two scenes: *still*, velocities up to 1 mm/s, where the normals turn by
//! less than the modulus reuse's refresh angle (1e-4 rad) and the reuse never looks up again, as
//! in a settled packing; *shaken*, up to 0.3 m/s, where they swing by a few 1e-4 rad and the
//! reuse keeps looking moduli up again. Every sphere keeps its six contact pairs in both (the
//! benchmark pack has 2.4) with either law, so both laws see the same contacts. (A simple cubic
//! lattice would have three, but compressed frictionless columns buckle.) For the benchmark pack
//! itself and LAMMPS beside it: `cargo xtask bench-dem` and `cargo xtask compare-lammps`
//! (docs/dem.md).
//! Run: `cargo bench -p dem-core --bench step`.
use std::sync::Arc;

use aniso_elastic::{Body, Material, Quadrature};
use contact_table::random::XorShift64;
use contact_table::{Law, ModulusTable};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem_core::{MaterialModel, Params, Particles, SimBox, Sphere, Wall, World};
use glam::{DQuat, DVec3};

/// Cubic cells per side (x and y) and (001) layers.
const CELLS: usize = 11;
const LAYERS: usize = 40;
const D: f64 = 0.01;
/// Overlap of every contact, sphere–sphere and sphere–wall (m).
const OVERLAP: f64 = 1e-3 * D;
/// Steps per timed iteration.
const STEPS: u64 = 20;

/// The lattice, with orientations (used by the anisotropic law only) and velocities from one
/// xorshift stream.
fn particles(speed: f64) -> (Particles, SimBox) {
    let mut rng = XorShift64::new(0x9e37_79b9_7f4a_7c15);
    let mut u = move || rng.symmetric();
    // Sites (i, j, k) h with i + j + k even, h = half the cubic cell: neighbours at h√2.
    let h = half_cell();
    let mut p = Particles::default();
    for k in 0..LAYERS {
        for j in 0..2 * CELLS {
            for i in (0..2 * CELLS).filter(|i| (i + j + k).is_multiple_of(2)) {
                let z = 0.5 * D - OVERLAP + k as f64 * h;
                let mut sp = Sphere::new(DVec3::new(i as f64 * h, j as f64 * h, z), D, 5680.0);
                sp.velocity = speed * DVec3::new(u(), u(), u());
                sp.orientation = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
                p.push(sp);
            }
        }
    }
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(
            2.0 * CELLS as f64 * h,
            2.0 * CELLS as f64 * h,
            ceiling() + D,
        ),
        periodic: [true, true, false],
    };
    (p, bx)
}

/// Half the cubic cell (m): the layers' spacing, and neighbours at √2 times it.
fn half_cell() -> f64 {
    (D - OVERLAP) / std::f64::consts::SQRT_2
}

/// Height of the ceiling (m).
fn ceiling() -> f64 {
    (LAYERS - 1) as f64 * half_cell() + D - 2.0 * OVERLAP
}

/// The scene with `material`, after 200 warm-up steps (as in the benchmark's `in.bench`).
fn world(material: MaterialModel, refresh_angle: f64, fallback: bool, speed: f64) -> World {
    let (p, bx) = particles(speed);
    let params = Params {
        dt: 1e-6,
        gamma_n: 0.0,
        skin: 1e-3,
        modulus_refresh_angle: refresh_angle,
        modulus_reuse_fallback: fallback,
        ..Params::default()
    };
    let ceiling = Wall::plane(DVec3::Z * ceiling(), -DVec3::Z);
    let walls = vec![Wall::floor(0.0), ceiling];
    let mut w = World::new(p, vec![material], walls, bx, params).unwrap();
    w.run(200).unwrap();
    w
}

fn bench(c: &mut Criterion) {
    let steel = Material::builtin("steel").unwrap();
    let iso = MaterialModel::Isotropic {
        e_star: Body::new(&steel.stiffness)
            .truncated_modulus(DVec3::Z, Quadrature::DEFAULT)
            .unwrap(),
    };
    let table = ModulusTable::generate(
        &Material::builtin("zirconia").unwrap(),
        Law::Truncated,
        Law::Truncated.default_grid(),
        Quadrature::DEFAULT,
        &|_, _| {},
    )
    .unwrap();
    let aniso = MaterialModel::Table(Arc::new(table));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let n = 2 * CELLS * CELLS * LAYERS;
    let reuse = dem_core::DEFAULT_REFRESH_ANGLE;
    for (scene, speed) in [("still", 1e-3), ("shaken", 0.3)] {
        let mut g = c.benchmark_group(format!("dem_step_one_thread_{scene}"));
        g.throughput(Throughput::Elements(n as u64 * STEPS));
        for (label, material, angle, fallback) in [
            ("isotropic_hertz", &iso, reuse, true),
            ("anisotropic_table_reuse", &aniso, reuse, true),
            (
                "anisotropic_table_reuse_without_fallback",
                &aniso,
                reuse,
                false,
            ),
            ("anisotropic_table_every_step", &aniso, 0.0, true),
        ] {
            // The world runs on the calling rayon pool's threads: one here.
            let mut w = pool.install(|| world(material.clone(), angle, fallback, speed));
            g.bench_function(label, |b| b.iter(|| pool.install(|| w.run(STEPS).unwrap())));
            eprintln!(
                "{scene} {label}: {:.2} contact pairs per sphere after {} steps",
                w.contact_pairs() as f64 / n as f64,
                w.step()
            );
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
