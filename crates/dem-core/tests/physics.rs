//! Physics checks of the engine against closed forms (Hertz impact, Johnson 1985 §11.4; Chung &
//! Ooi 2011 tests 1–2), conservation laws, the brute-force neighbour search, settling, determinism
//! and the diagnostics.

use std::sync::Arc;

use aniso_elastic::{Material, Quadrature};
use contact_table::random::XorShift64;
use contact_table::{Law, ModulusTable};
use dem_core::neighbours::NeighbourList;
use dem_core::{
    Checkpoint, DemError, MaterialModel, Params, Particles, SimBox, Sphere, Wall, World,
};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

const E_STEEL: f64 = 200e9 / (1.0 - 0.09); // per body
const RHO: f64 = 7850.0;
/// Periodic in x and y, open in z.
const XY: [bool; 3] = [true, true, false];

fn open_box() -> SimBox {
    SimBox {
        lo: DVec3::splat(-1.0),
        hi: DVec3::splat(1.0),
        periodic: [false; 3],
    }
}

fn no_gravity(dt: f64, gamma_n: f64) -> Params {
    Params {
        dt,
        gravity: DVec3::ZERO,
        gamma_n,
        skin: 1e-4,
        ..Params::default()
    }
}

/// Hertz contact duration, t_c = 2.8683 (m*² / (R* E*² v))^{1/5} (Johnson 1985, eq 11.24 with
/// 2 · 1.4716), with v the approach speed.
fn hertz_duration(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.8683 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

struct Impact {
    duration: f64,
    restitution: f64,
    energy_error: f64,
}

/// Two equal spheres (or one against the floor) meeting at relative speed v; runs until they part.
fn impact(
    material: MaterialModel,
    orientation: DQuat,
    wall: bool,
    v: f64,
    gamma_n: f64,
    dt: f64,
) -> Impact {
    let (d, r) = (0.01, 0.005);
    let mut p = Particles::default();
    let gap = 1e-7;
    if wall {
        let mut s = Sphere::new(DVec3::new(0.0, 0.0, r + gap), d, RHO);
        s.velocity = DVec3::new(0.0, 0.0, -v);
        s.orientation = orientation;
        p.push(s);
    } else {
        for (x, u) in [(-(r + gap / 2.0), 0.5 * v), (r + gap / 2.0, -0.5 * v)] {
            let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), d, RHO);
            s.velocity = DVec3::new(u, 0.0, 0.0);
            s.orientation = orientation;
            p.push(s);
        }
    }
    let walls = if wall { vec![Wall::floor(0.0)] } else { vec![] };
    let mut w = World::new(
        p,
        vec![material],
        walls,
        open_box(),
        no_gravity(dt, gamma_n),
    )
    .unwrap();
    let e0 = w.kinetic_energy();
    let v_rel = |w: &World| {
        if wall {
            -w.particles().velocity[0].z
        } else {
            w.particles().velocity[0].x - w.particles().velocity[1].x
        }
    };
    let (mut start, mut end) = (None, None);
    let mut worst = 0.0_f64;
    for _ in 0..2_000_000 {
        w.advance().unwrap();
        let touching = w.max_overlap().0 > 0.0;
        if touching && start.is_none() {
            start = Some(w.time());
        }
        if start.is_some() {
            let e = w.kinetic_energy() + w.elastic_energy();
            worst = worst.max(((e - e0) / e0).abs());
        }
        if start.is_some() && !touching {
            end = Some(w.time());
            break;
        }
    }
    let duration = end.expect("the spheres part") - start.unwrap();
    Impact {
        duration,
        restitution: -v_rel(&w) / v,
        energy_error: worst,
    }
}

#[test]
fn head_on_impact_matches_hertz() {
    let v = 1.0;
    let dt = 1e-8;
    let m = RHO * std::f64::consts::PI * 1e-6 / 6.0;
    let imp = impact(
        MaterialModel::Isotropic { e_star: E_STEEL },
        DQuat::IDENTITY,
        false,
        v,
        0.0,
        dt,
    );
    let tc = hertz_duration(0.5 * m, 0.0025, 0.5 * E_STEEL, v);
    assert!(
        (imp.duration / tc - 1.0).abs() < 5e-3,
        "duration {} vs Hertz {tc}",
        imp.duration
    );
    assert!(
        (imp.restitution - 1.0).abs() < 1e-6,
        "restitution {}",
        imp.restitution
    );
    // Semi-implicit Euler conserves a modified energy; the error is O(ω dt) during contact and
    // vanishes once the spheres part (the restitution above).
    assert!(
        imp.energy_error < 2e-3,
        "energy error during contact {}",
        imp.energy_error
    );
    let wall = impact(
        MaterialModel::Isotropic { e_star: E_STEEL },
        DQuat::IDENTITY,
        true,
        v,
        0.0,
        dt,
    );
    let tc_wall = hertz_duration(m, 0.005, E_STEEL, v);
    assert!(
        (wall.duration / tc_wall - 1.0).abs() < 5e-3,
        "wall: {} vs {tc_wall}",
        wall.duration
    );
    assert!((wall.restitution - 1.0).abs() < 1e-6);
}

#[test]
fn damping_lowers_restitution_monotonically() {
    let mut last = 1.0 + 1e-6;
    for gamma in [0.0, 1.0, 3.0, 10.0] {
        let e = impact(
            MaterialModel::Isotropic { e_star: E_STEEL },
            DQuat::IDENTITY,
            false,
            1.0,
            gamma,
            2e-8,
        )
        .restitution;
        assert!(e < last, "γ = {gamma}: {e} not below {last}");
        if gamma > 0.0 {
            assert!(e < 1.0 - 1e-4);
        }
        last = e;
    }
}

/// The default truncated-law table of `m`.
fn truncated_table(m: &Material) -> Arc<ModulusTable> {
    Arc::new(
        ModulusTable::generate(
            m,
            Law::Truncated,
            Law::Truncated.default_grid(),
            Quadrature::DEFAULT,
            &|_, _| {},
        )
        .unwrap(),
    )
}

/// With anisotropic zirconia the duration follows the composite modulus: t_c ∝ Ẽ*^{−2/5}.
#[test]
fn anisotropic_duration_follows_the_composite_modulus() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let body = aniso_elastic::Body::new(&zr.stiffness);
    // Contact normal along x in the global frame: crystal direction q⁻¹ x.
    let orientations = [
        DQuat::IDENTITY,
        DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
        DQuat::from_euler(glam::EulerRot::ZYX, 0.4, 1.0, 0.3),
    ];
    let mut base = None;
    let mut moduli = vec![];
    for q in orientations {
        let e_body = body
            .truncated_modulus(q.inverse() * DVec3::X, Quadrature::DEFAULT)
            .unwrap();
        moduli.push(e_body);
        let imp = impact(
            MaterialModel::Table(table.clone()),
            q,
            false,
            1.0,
            0.0,
            1e-8,
        );
        let (d0, e0) = *base.get_or_insert((imp.duration, e_body));
        let predicted = (e_body / e0).powf(-0.4);
        assert!(
            (imp.duration / d0 / predicted - 1.0).abs() < 2e-3,
            "{} vs {predicted}",
            imp.duration / d0
        );
    }
    let (lo, hi) = moduli
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &e| (a.min(e), b.max(e)));
    assert!(
        hi / lo > 1.05,
        "the orientations differ enough to test something: {moduli:?}"
    );
}

fn random_packing(
    n: usize,
    seed: u64,
    polydisperse: bool,
    periodic: [bool; 3],
) -> (Particles, SimBox) {
    let s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        | 1;
    let mut rng = XorShift64::new(s);
    let mut u = move || rng.uniform();
    let l = 0.06;
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::splat(l),
        periodic,
    };
    let mut p = Particles::default();
    // Random sequential addition allowing overlaps up to 10% of the radius sum.
    let mut tries = 0;
    while p.len() < n && tries < 100 * n {
        tries += 1;
        let d = if polydisperse {
            0.004 + 0.006 * u()
        } else {
            0.008
        };
        let pos = DVec3::new(u() * l, u() * l, u() * l);
        if (0..p.len())
            .any(|j| bx.delta(pos, p.position[j]).length() < 0.9 * (0.5 * d + p.radius[j]))
        {
            continue;
        }
        let mut sp = Sphere::new(pos, d, 5680.0);
        sp.velocity = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.1;
        p.push(sp);
    }
    (p, bx)
}

/// Momentum conservation and Newton's third law in a dense random packing (many overlaps).
#[test]
fn momentum_is_conserved_in_a_dense_packing() {
    let (p, bx) = random_packing(300, 7, true, XY);
    let params = Params {
        dt: 1e-7,
        gravity: DVec3::ZERO,
        gamma_n: 5.0,
        skin: 5e-4,
        allow_unstable_dt: true,
        max_overlap_fraction: 1.0,
        ..Params::default()
    };
    let mut w = World::new(
        p,
        vec![MaterialModel::Isotropic { e_star: 2e8 }],
        vec![],
        bx,
        params,
    )
    .unwrap();
    let fmax = w.force().iter().map(|f| f.length()).fold(0.0, f64::max);
    assert!(
        fmax > 0.0 && w.contact_pairs() > 50,
        "a dense packing: {} contacts",
        w.contact_pairs()
    );
    let total: DVec3 = w.force().iter().sum();
    assert!(
        total.length() < 1e-12 * fmax * 300.0,
        "third law: net force {total:?}"
    );
    let p0 = w.momentum();
    w.run(200).unwrap();
    let p1 = w.momentum();
    let scale: f64 = w.particles().mass.iter().sum::<f64>() * 0.1;
    assert!(
        (p1 - p0).length() < 1e-12 * scale,
        "momentum {p0:?} -> {p1:?}"
    );
}

/// Every particle's force and Σ|F_ij| equal a brute-force O(N²) sum of Hertz's law with damping
/// (eq 41 with eq 59, from the positions and velocities directly) in a dense random packing, on
/// one thread and on two, for one material (the batched pass) and two (the per-pair pass). With
/// 400 particles in random order the force loop runs in several segments whose pairs reach
/// particles of every later segment, so this checks the spills too. The contact list
/// (`World::pair_forces`) gives the same magnitudes and the contact count is the brute force's.
#[test]
fn forces_equal_a_brute_force_sum_of_pair_forces() {
    let (p, bx) = random_packing(400, 5, true, XY);
    assert_eq!(p.len(), 400);
    let (gamma, g) = (5.0, DVec3::new(0.0, 0.0, -9.81));
    let e_body = [2e8, 3.5e8];
    for materials in [1usize, 2] {
        let mut p = p.clone();
        for (i, m) in p.material.iter_mut().enumerate() {
            *m = (i % materials) as u16;
        }
        // The brute force: every pair once, the closed-form Hertz force 4/3 E* R^½ δ^{3/2}.
        let n = p.len();
        let mut force: Vec<DVec3> = p.mass.iter().map(|&m| g * m).collect();
        let (mut sum, mut touching) = (vec![0.0; n], 0);
        for i in 0..n {
            for j in i + 1..n {
                let d = bx.delta(p.position[i], p.position[j]);
                let (dist, rsum) = (d.length(), p.radius[i] + p.radius[j]);
                if dist >= rsum {
                    continue;
                }
                let (e1, e2) = (
                    e_body[p.material[i] as usize],
                    e_body[p.material[j] as usize],
                );
                let e_star = e1 * e2 / (e1 + e2);
                let r_eff = p.radius[i] * p.radius[j] / rsum;
                let nrm = d / dist;
                let delta = rsum - dist;
                let elastic = 4.0 / 3.0 * e_star * r_eff.sqrt() * delta.powf(1.5);
                let rate = -(p.velocity[j] - p.velocity[i]).dot(nrm);
                let f = (elastic + gamma * rate).max(0.0);
                touching += (f > 0.0) as usize;
                force[j] += nrm * f;
                force[i] -= nrm * f;
                sum[i] += f;
                sum[j] += f;
            }
        }
        let fmax = sum.iter().cloned().fold(0.0, f64::max);
        assert!(touching > 100, "{touching} contacts");
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let w = pool.install(|| {
                let params = Params {
                    dt: 1e-7,
                    gravity: g,
                    gamma_n: gamma,
                    skin: 5e-4,
                    allow_unstable_dt: true,
                    max_overlap_fraction: 1.0,
                    ..Params::default()
                };
                let mats = e_body[..materials]
                    .iter()
                    .map(|&e_star| MaterialModel::Isotropic { e_star })
                    .collect();
                World::new(p.clone(), mats, vec![], bx, params).unwrap()
            });
            for i in 0..n {
                assert!(
                    (w.force()[i] - force[i]).length() <= 1e-12 * fmax,
                    "{materials} material(s), {threads} thread(s), particle {i}: {:?} vs {:?}",
                    w.force()[i],
                    force[i]
                );
                assert!((w.contact_force_sum()[i] - sum[i]).abs() <= 1e-12 * fmax);
            }
            assert_eq!(w.contact_pairs(), touching);
            let mut listed = vec![0.0; n];
            for (i, j, f) in w.pair_forces() {
                listed[i] += f;
                listed[j] += f;
            }
            for i in 0..n {
                assert!(
                    (listed[i] - sum[i]).abs() <= 1e-12 * fmax,
                    "contact list, particle {i}"
                );
            }
        }
    }
}

/// A damped two-layer periodic bed settles; the floor reaction equals the weight to 1e-6.
#[test]
fn damped_bed_settles_with_floor_reaction_equal_to_weight() {
    let d = 0.01;
    let n = 4;
    let l = n as f64 * d;
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(l, l, 1.0),
        periodic: [true, true, false],
    };
    let mut p = Particles::default();
    for i in 0..n {
        for j in 0..n {
            p.push(Sphere::new(
                DVec3::new((i as f64 + 0.5) * d, (j as f64 + 0.5) * d, 0.5 * d),
                d,
                5680.0,
            ));
            // Second layer in the hollows: height above the first √2/2 d.
            p.push(Sphere::new(
                DVec3::new(
                    (i as f64 + 1.0) * d,
                    (j as f64 + 1.0) * d,
                    0.5 * d + 0.5f64.sqrt() * d + 1e-6,
                ),
                d,
                5680.0,
            ));
        }
    }
    let params = Params {
        dt: 1e-6,
        gamma_n: 20.0,
        skin: 2e-4,
        ..Params::default()
    };
    let mut w = World::new(
        p,
        vec![MaterialModel::Isotropic { e_star: E_STEEL }],
        vec![Wall::floor(0.0)],
        bx,
        params,
    )
    .unwrap();
    let weight: f64 = w.particles().mass.iter().sum::<f64>() * 9.81;
    // Settled: every particle's net force (gravity included) below 1e-8 of its weight, so that
    // the floor reaction, which balances the sum of those net forces, is the weight to 1e-7.
    let mut settled = false;
    for _ in 0..400 {
        w.run(500).unwrap();
        let worst = (0..w.particles().len())
            .map(|i| w.force()[i].length() / (w.particles().mass[i] * 9.81))
            .fold(0.0, f64::max);
        if worst < 1e-8 {
            settled = true;
            break;
        }
    }
    assert!(
        settled,
        "not settled after {} steps: kinetic energy {}",
        w.step(),
        w.kinetic_energy()
    );
    let reaction = -w.wall_force()[0].z;
    assert!(
        (reaction / weight - 1.0).abs() < 1e-6,
        "floor {reaction} N vs weight {weight} N"
    );
}

/// Results do not depend on the number of threads, nor on the Verlet list (its skin, hence
/// which non-touching pairs it holds and when it is rebuilt), and a restart (which rebuilds the
/// list at the restored positions) continues bit-identically.
#[test]
fn bit_identical_across_threads_lists_and_restarts() {
    let run_with = |threads: usize, split: Option<u64>, skin: f64| -> Vec<DVec3> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (p, bx) = random_packing(400, 11, true, XY);
            let params = Params {
                dt: 1e-7,
                gravity: DVec3::new(0.0, 0.0, -9.81),
                gamma_n: 1.0,
                skin,
                allow_unstable_dt: true,
                max_overlap_fraction: 1.0,
                ..Params::default()
            };
            let mats = vec![MaterialModel::Isotropic { e_star: 2e8 }];
            let mut w =
                World::new(p, mats.clone(), vec![Wall::floor(0.0)], bx, params.clone()).unwrap();
            match split {
                None => w.run(300).unwrap(),
                Some(k) => {
                    w.run(k).unwrap();
                    let bytes = w.checkpoint().to_bytes();
                    let (p2, _) = random_packing(400, 11, true, XY);
                    let mut w2 = World::new(p2, mats, vec![Wall::floor(0.0)], bx, params).unwrap();
                    w2.restore(Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
                    w2.run(300 - k).unwrap();
                    w = w2;
                }
            }
            w.particles().position.clone()
        })
    };
    let run = |threads: usize, split: Option<u64>| run_with(threads, split, 3e-4);
    let a = run(1, None);
    assert_eq!(a, run(2, None), "1 vs 2 threads");
    assert_eq!(a, run(2, Some(137)), "restart at step 137");
    assert_eq!(a, run_with(1, None, 2e-3), "a list with a wider skin");
    // A corrupted checkpoint is an error.
    let (p, bx) = random_packing(10, 3, false, [false; 3]);
    let w = World::new(
        p,
        vec![MaterialModel::Isotropic { e_star: 2e8 }],
        vec![],
        bx,
        Params {
            allow_unstable_dt: true,
            ..Params::default()
        },
    )
    .unwrap();
    let mut b = w.checkpoint().to_bytes();
    let mid = b.len() / 2;
    b[mid] ^= 4;
    assert!(
        matches!(Checkpoint::from_bytes(&b), Err(DemError::Checkpoint(m)) if m.contains("corrupted"))
    );
    assert!(Checkpoint::from_bytes(&b[..20]).is_err());
    // Another format version (bytes 8..12) is refused by name.
    let mut v = w.checkpoint().to_bytes();
    v[8] = 1;
    assert!(
        matches!(Checkpoint::from_bytes(&v), Err(DemError::Checkpoint(m)) if m.contains("format version 1"))
    );
}

/// The forces, hence the trajectory, do not depend on which non-touching pairs the Verlet list
/// holds, nor on when it is rebuilt, and a restart (which rebuilds the list at the restored
/// positions) continues bit-identically: a compressed, jittered cubic lattice (six contacts per
/// sphere, and with the wide skin the twelve face diagonals as non-touching candidates between
/// them) runs bit-identically with two skins, isotropic and anisotropic (table) spheres alike,
/// with the first-order modulus reuse too, and two materials (the per-pair path). (A summation order that depended on where the zero
/// records of non-touching pairs fall in a particle's list would fail this, and so would a reuse
/// cache cleared at rebuilds or missing from the checkpoint.)
#[test]
fn trajectory_does_not_depend_on_the_list() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let d = 0.008;
    let side: usize = 6;
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(side as f64 * 0.98 * d, side as f64 * 0.98 * d, 1.0),
        periodic: [true, true, false],
    };
    let mut rng = XorShift64::new(0x2545_f491_4f6c_dd1d);
    let mut u = move || rng.uniform() - 0.5;
    let mut p = Particles::default();
    for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                let c = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * (0.98 * d);
                let jitter = DVec3::new(u(), u(), u()) * (0.004 * d);
                let mut s = Sphere::new(c + jitter, d, 5680.0);
                s.velocity = DVec3::new(u(), u(), u()) * 0.05;
                s.orientation = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
                p.push(s);
            }
        }
    }
    let two = vec![
        MaterialModel::Table(table.clone()),
        MaterialModel::Isotropic { e_star: 2e11 },
    ];
    for (mats, angle) in [
        (vec![MaterialModel::Isotropic { e_star: 2e8 }], 0.0),
        (vec![MaterialModel::Table(table.clone())], 0.0),
        (vec![MaterialModel::Table(table.clone())], 2e-3),
        // Two materials take the per-pair path, with its own handling of the reuse's entries.
        (two.clone(), 2e-3),
    ] {
        let mut p = p.clone();
        if mats.len() == 2 {
            for (i, m) in p.material.iter_mut().enumerate() {
                *m = (i % 2) as u16;
            }
        }
        let world = |skin: f64| {
            let params = Params {
                dt: 2e-7,
                gamma_n: 0.1,
                skin,
                allow_unstable_dt: true,
                modulus_refresh_angle: angle,
                ..Params::default()
            };
            World::new(p.clone(), mats.clone(), vec![Wall::floor(0.0)], bx, params).unwrap()
        };
        let run = |skin: f64, restart_at: Option<u64>| {
            let mut w = world(skin);
            if let Some(k) = restart_at {
                w.run(k).unwrap();
                let bytes = w.checkpoint().to_bytes();
                w = world(skin);
                w.restore(Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
            }
            w.run(200 - restart_at.unwrap_or(0)).unwrap();
            let pairs = w.contact_pairs();
            (w.particles().position.clone(), w.list_builds(), pairs)
        };
        let (narrow, wide) = (run(1e-5, None), run(4e-3, None));
        assert!(narrow.2 > 2 * side.pow(3), "{} contact pairs", narrow.2);
        assert!(narrow.1 > wide.1, "builds {} vs {}", narrow.1, wide.1);
        assert!(
            narrow.0 == wide.0,
            "the two lists give different trajectories ({angle} rad)"
        );
        let restarted = run(1e-5, Some(97));
        assert!(
            narrow.0 == restarted.0,
            "a restart changes the trajectory ({angle} rad)"
        );
    }
}

/// A fixed zirconia sphere of diameter `d` at the origin (in orientation `fixed_orientation`) and
/// a free one at `gap · d` along x, turned by 0.3 rad about z: a pair pressed together.
fn pressed_pair(d: f64, gap: f64, fixed_orientation: DQuat) -> Particles {
    let mut p = Particles::default();
    let mut fixed = Sphere::new(DVec3::ZERO, d, 5680.0);
    fixed.fixed = true;
    fixed.orientation = fixed_orientation;
    p.push(fixed);
    let mut free = Sphere::new(DVec3::new(gap * d, 0.0, 0.0), d, 5680.0);
    free.orientation = DQuat::from_rotation_z(0.3);
    p.push(free);
    p
}

/// With orientations integrated, a body's modulus along an unchanged normal changes as it turns,
/// which the first-order reuse (keyed by the global normal) would not see: the reuse is then off,
/// and a spinning zirconia sphere pressed against a fixed one moves exactly as with lookups at
/// every step. (With the reuse on, the stale modulus would change the force by about the angle
/// turned, 2e-2 rad here, times |∇ ln Ẽ*|.)
#[test]
fn modulus_reuse_is_off_while_bodies_turn() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let d = 0.01;
    let run = |angle: f64| {
        let mut p = pressed_pair(d, 0.999, DQuat::from_rotation_y(0.4));
        p.angular_velocity[1] = DVec3::new(0.0, 1500.0, 1500.0);
        let params = Params {
            dt: 1e-7,
            gravity: DVec3::ZERO,
            rotations: true,
            allow_unstable_dt: true,
            modulus_refresh_angle: angle,
            ..Params::default()
        };
        let bx = open_box();
        let mut w = World::new(
            p,
            vec![MaterialModel::Table(table.clone())],
            vec![],
            bx,
            params,
        )
        .unwrap();
        let q0 = w.particles().orientation[1];
        w.run(100).unwrap();
        assert!(w.contact_pairs() == 1, "still in contact");
        let turned = q0.angle_between(w.particles().orientation[1]);
        assert!(turned > 0.02, "turned {turned} rad");
        (w.particles().position[1], w.particles().velocity[1])
    };
    assert_eq!(run(dem_core::DEFAULT_REFRESH_ANGLE), run(0.0));
}

/// A world's state changes only through setters that check the new value: particles whose
/// arrays differ in length are refused when the world is made (the force loop reads them by the
/// list's indices without a check per pair), and a negative time step, an unstable one, a NaN
/// orientation, a missing particle or wall and a NaN wall are refused by name, leaving the world
/// as it was.
#[test]
fn invalid_states_are_refused_by_name() {
    let mut p = Particles::default();
    p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.0), 0.01, RHO));
    p.push(Sphere::new(DVec3::new(0.0099, 0.0, 0.0), 0.01, RHO));
    let params = Params {
        gravity: DVec3::ZERO,
        allow_unstable_dt: true,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Isotropic { e_star: E_STEEL }];
    let mut short = p.clone();
    short.position.truncate(1);
    let err = World::new(short, mats.clone(), vec![], open_box(), params.clone())
        .err()
        .expect("arrays of unequal lengths are refused");
    assert!(err.to_string().contains("lengths"), "{err}");
    let floor = Wall::floor(-0.5);
    let mut w = World::new(p, mats, vec![floor.clone()], open_box(), params.clone()).unwrap();
    let negative = Params {
        dt: -1.0,
        ..params.clone()
    };
    let msg = w.set_params(negative).unwrap_err().to_string();
    assert!(msg.contains("dt = -1"), "{msg}");
    let unstable = Params {
        dt: 1.0,
        allow_unstable_dt: false,
        ..params.clone()
    };
    assert!(matches!(
        w.set_params(unstable),
        Err(DemError::UnstableTimeStep { .. })
    ));
    assert_eq!(w.params(), &params);
    let nan = DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0);
    let msg = w.set_orientation(0, nan).unwrap_err().to_string();
    assert!(
        msg.contains("orientation") && msg.contains("particle 0"),
        "{msg}"
    );
    assert!(w.set_orientation(2, DQuat::IDENTITY).is_err());
    assert_eq!(w.particles().orientation[0], DQuat::IDENTITY);
    let msg = w.set_wall(1, Wall::floor(0.0)).unwrap_err().to_string();
    assert!(msg.contains("wall 1"), "{msg}");
    assert!(w.set_wall(0, Wall::floor(f64::NAN)).is_err());
    assert_eq!(w.walls(), &[floor]);
}

/// A new skin set between steps (`World::set_params`) rebuilds the Verlet list at once, carrying
/// the modulus reuse's entries over, and leaves the trajectory as it was: a dense packing of
/// zirconia spheres in random orientations runs bit-identically with and without the change.
#[test]
fn a_new_skin_rebuilds_the_list_and_keeps_the_trajectory() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let run = |new_skin: Option<f64>| {
        let (mut p, bx) = random_packing(400, 13, true, XY);
        let mut rng = XorShift64::new(17);
        for q in p.orientation.iter_mut() {
            *q = rng.cube_quaternion();
        }
        let params = Params {
            dt: 1e-7,
            gravity: DVec3::ZERO,
            gamma_n: 1.0,
            skin: 3e-4,
            allow_unstable_dt: true,
            max_overlap_fraction: 1.0,
            ..Params::default()
        };
        let mats = vec![MaterialModel::Table(table.clone())];
        let mut w = World::new(p, mats, vec![], bx, params).unwrap();
        w.run(60).unwrap();
        if let Some(skin) = new_skin {
            let builds = w.list_builds();
            let wider = Params {
                skin,
                ..w.params().clone()
            };
            w.set_params(wider).unwrap();
            assert_eq!(w.list_builds(), builds + 1);
        }
        w.run(60).unwrap();
        assert!(w.contact_pairs() > 20, "{} contacts", w.contact_pairs());
        (w.particles().position.clone(), w.force().to_vec())
    };
    assert!(run(None) == run(Some(1e-3)));
}

#[test]
fn unstable_step_is_refused_and_divergence_is_diagnosed() {
    let mut p = Particles::default();
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, 0.0051), 0.01, RHO);
    s.velocity = DVec3::new(0.0, 0.0, -20.0);
    p.push(s);
    let mk = |dt: f64, allow: bool| {
        World::new(
            p.clone(),
            vec![MaterialModel::Isotropic { e_star: E_STEEL }],
            vec![Wall::floor(0.0)],
            open_box(),
            Params {
                dt,
                allow_unstable_dt: allow,
                ..Params::default()
            },
        )
    };
    match mk(1e-4, false) {
        Err(DemError::UnstableTimeStep { dt, limit }) => {
            assert_eq!(dt, 1e-4);
            assert!(limit < 1e-5 && limit > 1e-8, "{limit}");
        }
        Err(e) => panic!("expected an unstable-step error, got {e}"),
        Ok(_) => panic!("expected an unstable-step error, got a world"),
    }
    let msg = mk(1e-4, false).err().unwrap().to_string();
    assert!(msg.contains("1e-4") && msg.contains("stability"), "{msg}");
    assert!(mk(1e-7, false).is_ok());
    // Forced to run with a huge step, the run stops with a diagnostic naming the particle.
    let mut w = mk(2e-4, true).unwrap();
    let err = w.run(100).unwrap_err();
    assert!(
        matches!(err, DemError::Diverged { particle: 0, .. }),
        "{err}"
    );
}

/// Parameters no run can use are refused by name when the world is made: negative or NaN
/// damping, non-finite gravity, an overlap limit outside (0, 1], a NaN wall.
#[test]
fn invalid_parameters_are_named_errors() {
    let mut p = Particles::default();
    p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.01), 0.01, RHO));
    let mk = |params: Params, walls: Vec<Wall>| {
        World::new(
            p.clone(),
            vec![MaterialModel::Isotropic { e_star: E_STEEL }],
            walls,
            open_box(),
            params,
        )
        .err()
        .map(|e| e.to_string())
    };
    let floor = || vec![Wall::floor(0.0)];
    assert_eq!(mk(Params::default(), floor()), None);
    let with = |f: &dyn Fn(&mut Params)| {
        let mut q = Params::default();
        f(&mut q);
        q
    };
    for (params, needle) in [
        (with(&|q| q.gamma_n = -5.0), "damping"),
        (with(&|q| q.gamma_n = f64::NAN), "damping"),
        (
            with(&|q| q.gravity = DVec3::new(0.0, 0.0, f64::INFINITY)),
            "gravity",
        ),
        (with(&|q| q.max_overlap_fraction = 0.0), "overlap fraction"),
        (with(&|q| q.max_overlap_fraction = 1.5), "overlap fraction"),
        (
            with(&|q| q.max_overlap_fraction = f64::NAN),
            "overlap fraction",
        ),
        (with(&|q| q.skin = -1e-3), "skin"),
        (with(&|q| q.modulus_refresh_angle = 0.2), "refresh angle"),
    ] {
        let msg = mk(params.clone(), floor()).unwrap_or_else(|| panic!("{params:?} accepted"));
        assert!(msg.contains(needle), "{msg}");
    }
    let msg = mk(Params::default(), vec![Wall::floor(f64::NAN)]).expect("a NaN wall is refused");
    assert!(msg.contains("wall point"), "{msg}");
}

fn brute_force(p: &Particles, bx: &SimBox, skin: f64) -> Vec<(u32, u32)> {
    let mut v = vec![];
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let cut = p.radius[i] + p.radius[j] + skin;
            if bx.delta(p.position[i], p.position[j]).length_squared() < cut * cut {
                v.push((i as u32, j as u32));
            }
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The cell grid finds exactly the pairs of a brute-force O(N²) search.
    #[test]
    fn grid_equals_brute_force(n in 2usize..300, seed in any::<u64>(), poly in any::<bool>(), periodic in any::<[bool; 3]>(), skin in 1e-5..3e-3f64) {
        let (p, bx) = random_packing(n, seed, poly, periodic);
        let list = NeighbourList::build(&bx, &p.position, &p.radius, skin);
        let mut got = vec![];
        for i in 0..p.len() {
            for k in list.offsets[i]..list.offsets[i + 1] {
                got.push((i as u32, list.partner[k as usize]));
            }
        }
        prop_assert_eq!(got, brute_force(&p, &bx, skin));
    }
}

/// The per-pair first-order modulus reuse changes forces by no more than its stated bound,
/// ½ (θ + ε)² max|∇² ln Ẽ*| plus θ times the gradient's error (2e-4 per radian,
/// `ModulusTable::lookup_with_gradient`, plus its storage rounding) plus the stored modulus'
/// rounding, far less than a zeroth-order reuse would (θ × max |∇ ln Ẽ*|), and the chunked and
/// per-pair paths decide and store alike. The bound is on one force computation: after 100 steps
/// of a dense packing with the reuse on (its entries of every age), the forces at that state
/// against fresh lookups at the same state, without damping (so that each force is proportional
/// to its modulus). (The trajectories with and without the reuse drift further apart than this
/// over the 100 steps, as any perturbation of a dense packing does.) The curvature is measured
/// here by second differences of the table (step 0.01 rad) over 2000 directions.
#[test]
fn modulus_cache_stays_within_its_bound() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let g = table.max_log_gradient();
    assert!(g > 0.1 && g < 10.0, "gradient {g}");
    let h = 0.01_f64;
    let mut curvature = 0.0_f64;
    for n in aniso_elastic::modulus::fibonacci_sphere(2000, 0.29) {
        let (a, b) = n.any_orthonormal_pair();
        for u in [a, b, (a + b).normalize()] {
            let e = |s: f64| table.lookup((n + s * u).normalize());
            let second = (e(h) - 2.0 * e(0.0) + e(-h)) / (h * h);
            curvature = curvature.max((second / e(0.0)).abs());
        }
    }
    assert!(
        curvature > 0.1 && curvature < 100.0,
        "curvature {curvature}"
    );
    // `split`: the particles alternate between two material ids holding the same table, which
    // takes the one-pair-at-a-time path instead of the chunked one.
    let run_on = |angle: f64, split: bool| {
        let (mut p, bx) = random_packing(300, 5, true, XY);
        for (k, q) in p.orientation.iter_mut().enumerate() {
            *q = DQuat::from_euler(
                glam::EulerRot::ZYX,
                k as f64,
                0.5 * k as f64,
                0.1 * k as f64,
            );
            if split {
                p.material[k] = (k % 2) as u16;
            }
        }
        let params = Params {
            dt: 1e-7,
            gravity: DVec3::ZERO,
            gamma_n: 1.0,
            skin: 3e-4,
            allow_unstable_dt: true,
            max_overlap_fraction: 1.0,
            modulus_refresh_angle: angle,
            // The entries of every age, however many refresh each step.
            modulus_reuse_fallback: false,
            ..Params::default()
        };
        let mut w = World::new(
            p,
            vec![MaterialModel::Table(table.clone()); 2],
            vec![],
            bx,
            params,
        )
        .unwrap();
        w.run(100).unwrap();
        w
    };
    let angle = 1e-3;
    let mut w = run_on(angle, false);
    let cached = w.contact_force_sum().to_vec();
    // The chunked cache decides and stores exactly as the per-pair one.
    let per_pair = run_on(angle, true).contact_force_sum().to_vec();
    let apart = cached
        .iter()
        .zip(&per_pair)
        .filter(|(a, _)| **a > 0.0)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    assert!(apart < 1e-9, "chunked vs per-pair cache: {apart:e}");
    // The forces at this state with the reuse's entries, and with fresh lookups.
    let undamped = Params {
        gamma_n: 0.0,
        ..w.params().clone()
    };
    w.set_params(undamped.clone()).unwrap();
    w.compute_forces();
    let fresh = Params {
        modulus_refresh_angle: 0.0,
        ..undamped
    };
    let (_, bx) = random_packing(300, 5, true, XY);
    let mats = vec![MaterialModel::Table(table.clone()); 2];
    let exact = World::new(w.particles().clone(), mats, vec![], bx, fresh).unwrap();
    let worst = exact
        .contact_force_sum()
        .iter()
        .zip(w.contact_force_sum())
        .filter(|(a, _)| **a > 0.0)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    assert!(worst > 0.0, "the cache was used");
    // The bound of docs/dem.md with the entries' encoding (the `reuse` module): the stored
    // normal starts up to ε = √3/2 / 32767 from the pair's, the stored ∇ ln Ẽ* is rounded to
    // 2/32767 rad⁻¹ per component, the stored modulus to 2⁻²⁸.
    let eps = 0.5 * 3f64.sqrt() / 32767.0;
    let bound = 0.5 * (angle + eps).powi(2) * curvature
        + angle * (2e-4 + 0.5 * 3f64.sqrt() * 4.0 / 32767.0)
        + 2f64.powi(-28);
    eprintln!("largest force difference {worst:e}, bound {bound:e}");
    assert!(
        worst < bound,
        "force difference {worst:e} vs bound {bound:e}"
    );
    assert!(
        bound < 0.01 * angle * g,
        "first order {bound:e} vs zeroth order {:e}",
        angle * g
    );
}

/// With one material for every particle the pair loop works in chunks (contacts found four at a
/// time, table moduli looked up in batches with `ModulusTable::lookup_many`); the same packing with
/// the particles split between two material ids holding the same model takes the one-pair-at-a-time
/// path. For a table and for an isotropic constant both give the same forces to rounding (the
/// batched lookups fuse multiply–adds), and the chunked path does not depend on the thread count.
#[test]
fn batched_path_equals_per_pair_path_and_ignores_threads() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let forces = |threads: usize, split_materials: bool, model: &MaterialModel| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut p, bx) = random_packing(500, 9, true, XY);
            for k in 0..p.len() {
                p.orientation[k] = DQuat::from_euler(
                    glam::EulerRot::ZYX,
                    0.7 * k as f64,
                    1.3 * k as f64,
                    0.2 * k as f64,
                );
                if split_materials {
                    p.material[k] = (k % 2) as u16;
                }
            }
            let params = Params {
                dt: 1e-7,
                gamma_n: 1.0,
                skin: 3e-4,
                allow_unstable_dt: true,
                max_overlap_fraction: 1.0,
                ..Params::default()
            };
            let mats = vec![model.clone(), model.clone()];
            let mut w = World::new(p, mats, vec![], bx, params).unwrap();
            w.run(20).unwrap();
            w.force().to_vec()
        })
    };
    // The table (two lookups per contact) and the isotropic constant (Ẽ* = E/(1 − ν²) of steel).
    for model in [
        MaterialModel::Table(table.clone()),
        MaterialModel::Isotropic {
            e_star: 200e9 / 0.91,
        },
    ] {
        let batched = forces(1, false, &model);
        assert_eq!(batched, forces(2, false, &model), "1 vs 2 threads");
        // Two (equal) materials take the per-pair path.
        let per_pair = forces(2, true, &model);
        let scale = batched.iter().map(|f| f.length()).fold(0.0, f64::max);
        assert!(scale > 0.0, "the packing has contacts");
        let worst = batched
            .iter()
            .zip(&per_pair)
            .map(|(a, b)| (*a - *b).length() / scale)
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{model:?}: batched vs per-pair: {worst:e}");
    }
}

/// Two spheres driven deep into each other: the pair overlap (checked in the pair pass, not per
/// particle) stops the run, naming the smaller sphere (whose radius the overlap exceeds first) and
/// the overlap.
#[test]
fn excessive_pair_overlap_is_diagnosed_with_the_particle() {
    let mut p = Particles::default();
    let mut big = Sphere::new(DVec3::new(0.0, 0.0, 0.0), 0.02, RHO);
    big.velocity = DVec3::new(50.0, 0.0, 0.0);
    let mut small = Sphere::new(DVec3::new(0.0151, 0.0, 0.0), 0.01, RHO);
    small.velocity = DVec3::new(-50.0, 0.0, 0.0);
    p.push(big);
    p.push(small);
    let mut w = World::new(
        p,
        vec![MaterialModel::Isotropic { e_star: 1e3 }],
        vec![],
        open_box(),
        Params {
            dt: 1e-5,
            allow_unstable_dt: true,
            max_overlap_fraction: 0.2,
            ..no_gravity(1e-5, 0.0)
        },
    )
    .unwrap();
    let err = w.run(100).unwrap_err();
    match &err {
        DemError::Diverged { particle, what, .. } => {
            assert_eq!(*particle, 1, "{err}");
            assert!(what.contains("overlap"), "{err}");
        }
        e => panic!("expected a divergence, got {e}"),
    }
}

/// An initial state with contacts deeper than `max_overlap_fraction` is refused by `World::new`
/// as an overlap, naming the worst pair (not the first one found) by its share of the smaller
/// radius, and counting the others; a wall contact likewise; and a packing whose overlaps are
/// all within the limit is accepted. Before, such a packing was refused as a time-step problem
/// (the stability estimate shrinks with the overlaps) with a hint to run anyway.
#[test]
fn initial_overlaps_beyond_the_limit_are_named() {
    let build = |spheres: &[(f64, f64)], floor: bool| {
        let mut p = Particles::default();
        for &(x, d) in spheres {
            p.push(Sphere::new(DVec3::new(x, 0.0, 0.0), d, RHO));
        }
        let walls = if floor {
            vec![Wall::floor(-0.009)]
        } else {
            vec![]
        };
        World::new(
            p,
            vec![MaterialModel::Isotropic { e_star: 1e9 }],
            walls,
            open_box(),
            Params {
                dt: 1e-9,
                max_overlap_fraction: 0.2,
                ..no_gravity(1e-9, 0.0)
            },
        )
    };
    // Radii 5 mm. Pair (0, 1): overlap 1.25 mm = 25%; pair (2, 3): 1.55 mm = 31%; (1, 2) apart.
    let err = build(
        &[(0.0, 0.01), (0.00875, 0.01), (0.03, 0.01), (0.03845, 0.01)],
        false,
    )
    .err()
    .expect("refused");
    match &err {
        DemError::InitialOverlap {
            a,
            b,
            fraction,
            count,
            ..
        } => {
            assert_eq!((*a, *b, *count), (2, Some(3), 2), "{err}");
            assert!((fraction - 0.31).abs() < 1e-9, "{err}");
        }
        e => panic!("expected an overlap error, got {e}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("particles 2 and 3 overlap by 31.0% of the smaller radius")
            && msg.contains("max_overlap_fraction = 20%")
            && msg.contains("worst of 2"),
        "{msg}"
    );
    // The smaller radius: a 2 mm sphere 1 mm into a 10 mm one is 50% of the small one.
    let err = build(&[(0.0, 0.02), (0.011, 0.004)], false).err().unwrap();
    assert!(err.to_string().contains("by 50.0% of the smaller"), "{err}");
    // A wall: a sphere of radius 5 mm at z = 0 on a floor at z = −3.5 mm overlaps it by 1.5 mm,
    // 30%; on a floor at −4.1 mm by 0.9 mm, 18%, within the limit.
    let floor_at = |z: f64| {
        let mut p = Particles::default();
        p.push(Sphere::new(DVec3::ZERO, 0.01, RHO));
        World::new(
            p,
            vec![MaterialModel::Isotropic { e_star: 1e9 }],
            vec![Wall::floor(z)],
            open_box(),
            Params {
                max_overlap_fraction: 0.2,
                ..no_gravity(1e-9, 0.0)
            },
        )
    };
    let err = floor_at(-0.0035).err().unwrap();
    assert!(
        err.to_string()
            .contains("particle 0 and wall 0 overlap by 30.0% of the radius"),
        "{err}"
    );
    assert!(floor_at(-0.0041).is_ok());
    // Within the limit (19% and 10%): accepted.
    let within = build(
        &[(0.0, 0.01), (0.00905, 0.01), (0.03, 0.01), (0.0395, 0.01)],
        true,
    );
    assert!(within.is_ok(), "{:?}", within.err());
}

/// `World::run` on a pool of several threads keeps them in a spinning team for the whole call (a
/// scene of at least 2048 particles): the same state to the bit as one thread, and as the same
/// steps taken one `advance` at a time (rayon tasks) — here a jittered, compressed lattice of
/// 2744 zirconia spheres in random orientations, periodic in x and y, on a floor, with damping.
#[test]
fn team_run_equals_single_thread_and_single_steps() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let build = || {
        let (side, d) = (14usize, 0.004);
        let spacing = 0.985 * d;
        let mut rng = XorShift64::new(0x5eed_1234);
        let mut u = move || rng.uniform() - 0.5;
        let mut p = Particles::default();
        for k in 0..side * side * side {
            let (x, y, z) = (k % side, (k / side) % side, k / (side * side));
            let c = DVec3::new(x as f64, y as f64, z as f64) * spacing
                + DVec3::new(u(), u(), u()) * 0.02 * d
                + DVec3::new(0.5, 0.5, 0.5) * spacing;
            let mut sp = Sphere::new(c, d * (1.0 + 0.01 * u()), RHO);
            sp.orientation = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
            sp.velocity = DVec3::new(u(), u(), u()) * 0.01;
            p.push(sp);
        }
        let l = side as f64 * spacing;
        let bx = SimBox {
            lo: DVec3::ZERO,
            hi: DVec3::new(l, l, 2.0 * l),
            periodic: [true, true, false],
        };
        let params = Params {
            dt: 2e-8,
            gamma_n: 0.5,
            skin: 2e-4,
            allow_unstable_dt: true,
            ..Params::default()
        };
        World::new(
            p,
            vec![MaterialModel::Table(table.clone())],
            vec![Wall::floor(0.0)],
            bx,
            params,
        )
        .unwrap()
    };
    let on = |threads: usize, stepwise: bool| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut w = build();
            if stepwise {
                for _ in 0..40 {
                    w.advance().unwrap();
                }
            } else {
                w.run(40).unwrap();
            }
            assert!(w.contact_pairs() > 1000, "{} contacts", w.contact_pairs());
            (
                w.particles().position.clone(),
                w.particles().velocity.clone(),
                w.force().to_vec(),
            )
        })
    };
    let team = on(2, false);
    assert!(team == on(1, false), "team vs one thread");
    assert!(team == on(2, true), "team vs single steps");
    assert!(team == on(3, false), "two vs three threads");
}

/// The modulus cache is keyed by pair index, and a Verlet rebuild renumbers the pairs: a cached
/// modulus must follow its pair to the new index. Eight touching pairs with the same normal (+x) but bodies in
/// different orientations (so different moduli), and a ninth sphere drifting towards the first
/// pair: its arrival triggers a rebuild that inserts a candidate before all the others, shifting
/// every pair index by one, while each normal stays within the refresh angle of the normal cached
/// under its old index. With the entries carried over by pair the forces stay within the cache's
/// bound of the uncached run; a cache left at the old indices would hand each pair its
/// neighbour's modulus.
#[test]
fn modulus_cache_follows_its_pairs_through_a_list_rebuild() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let d = 0.004;
    let run = |angle: f64| {
        let mut p = Particles::default();
        // Pair k presents crystal direction dirs[k % 4] of both spheres along the contact normal.
        let dirs = [
            DVec3::X,
            DVec3::new(1.0, 1.0, 1.0).normalize(),
            DVec3::Z,
            DVec3::new(1.0, 1.0, 0.0).normalize(),
        ];
        for k in 0..8 {
            let y = 3.0 * d * k as f64;
            for x in [0.0, 0.999 * d] {
                let mut s = Sphere::new(DVec3::new(x, y, 0.0), d, RHO);
                s.orientation = DQuat::from_rotation_arc(dirs[k % 4], DVec3::X);
                s.fixed = true;
                p.push(s);
            }
        }
        let mut drifter = Sphere::new(DVec3::new(-3.0 * d, 0.0, 0.0), d, RHO);
        // 0.1 mm per step: a candidate of sphere 0 (centres closer than d + skin = 6 mm) after
        // about 60 steps, still 1 mm short of touching it at step 70.
        drifter.velocity = DVec3::new(1.0, 0.0, 0.0);
        p.push(drifter);
        let bx = SimBox {
            lo: DVec3::splat(-0.1),
            hi: DVec3::splat(0.1),
            periodic: [false; 3],
        };
        let params = Params {
            dt: 1e-4,
            gravity: DVec3::ZERO,
            skin: 0.5 * d,
            allow_unstable_dt: true,
            modulus_refresh_angle: angle,
            ..Params::default()
        };
        let mut w = World::new(
            p,
            vec![MaterialModel::Table(table.clone())],
            vec![],
            bx,
            params,
        )
        .unwrap();
        let candidates = w.pair_forces().count();
        w.run(70).unwrap();
        assert_eq!(
            w.pair_forces().count(),
            candidates + 1,
            "the drifter became a candidate"
        );
        assert!(w.contact_force_sum()[16] == 0.0, "without touching");
        w.contact_force_sum().to_vec()
    };
    let exact = run(0.0);
    let cached = run(1e-3);
    let moduli_differ = (exact[0] - exact[2]).abs() / exact[0];
    assert!(moduli_differ > 0.01, "pairs differ by {moduli_differ:e}");
    for k in 0..16 {
        let rel = (exact[k] - cached[k]).abs() / exact[k];
        // The normals do not move, so the entries differ from fresh lookups only by the
        // rounding of their stored modulus (2⁻²⁸, the `reuse` module's encoding).
        assert!(
            rel < 4e-9,
            "particle {k}: cached {} vs {}",
            cached[k],
            exact[k]
        );
    }
}

/// Wall contacts are computed only for particles near a wall at the last list build; a sphere
/// thrown at the floor from 40 skins away must still bounce off it (the near set is found anew at
/// each build), and a wall the caller moves between steps must be seen at once, with the Hertz
/// force of a rigid wall, F = 4/3 E* √R δ^{3/2} (Johnson 1985, eq 4.22 with R* = R).
#[test]
fn far_particles_reach_walls_and_moved_walls_are_seen() {
    let (d, r) = (0.01, 0.005);
    let params = no_gravity(1e-7, 0.0);
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, r + 40.0 * params.skin), d, RHO);
    s.velocity = DVec3::new(0.0, 0.0, -2.0);
    let mut p = Particles::default();
    p.push(s);
    let iso = MaterialModel::Isotropic { e_star: E_STEEL };
    let mut w = World::new(
        p,
        vec![iso.clone()],
        vec![Wall::floor(0.0)],
        open_box(),
        params.clone(),
    )
    .unwrap();
    let mut peak = 0.0_f64;
    for _ in 0..40_000 {
        w.advance().unwrap();
        peak = peak.max(w.wall_force()[0].z.abs());
        if w.particles().velocity[0].z > 1.9 {
            break;
        }
    }
    assert!(w.list_builds() > 10, "the sphere crossed many skins");
    assert!(peak > 0.0, "the floor pushed");
    assert!(
        w.particles().velocity[0].z > 1.9,
        "the sphere bounced: v_z = {}",
        w.particles().velocity[0].z
    );

    // A sphere far from the floor; then the caller lifts the floor into it by δ.
    let mut p = Particles::default();
    p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.5), d, RHO));
    let mut w = World::new(p, vec![iso], vec![Wall::floor(0.0)], open_box(), params).unwrap();
    assert_eq!(w.wall_force()[0], DVec3::ZERO);
    let delta = 1e-6;
    let mut floor = w.walls()[0].clone();
    floor.point.z = 0.5 - r + delta;
    w.set_wall(0, floor).unwrap();
    w.compute_forces();
    let hertz = 4.0 / 3.0 * E_STEEL * r.sqrt() * delta.powf(1.5);
    let f = w.force()[0].z;
    // δ comes from positions of order 0.5 m: its rounding is 0.5 · 2⁻⁵³ / 1e-6 ≈ 6e-11 relative.
    assert!(
        ((f - hertz) / hertz).abs() < 1e-9,
        "force on the sphere {f} N, Hertz {hertz} N"
    );
    assert!(((w.wall_force()[0].z + hertz) / hertz).abs() < 1e-9);
}

/// A zirconia sphere pressed into a rigid floor feels F = 4/3 Ẽ*_B(n) √R δ^{3/2} + γ_n δ̇ (Johnson
/// 1985, eq 4.22 with R* = R and a rigid body 2, eq 40; eq 59) with Ẽ*_B along the floor's normal in its crystal
/// frame, looked up here directly: while it spins with rotations integrated (the wall modulus
/// then follows it every step), and after the caller turns it by hand between calls without
/// rotations (`World::set_orientation` makes the world find the wall moduli anew).
#[test]
fn wall_contacts_follow_the_sphere_orientation() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let (d, rho, gamma) = (0.01, 5680.0, 5.0);
    let expected = |w: &World| {
        let p = w.particles();
        let delta = 0.5 * d - p.position[0].z;
        let crystal_from_global = glam::DMat3::from_quat(p.orientation[0]).transpose();
        let e = table.lookup(crystal_from_global * DVec3::NEG_Z);
        let elastic = 4.0 / 3.0 * e * (0.5 * d).sqrt() * delta.powf(1.5);
        (elastic + gamma * -p.velocity[0].z).max(0.0)
    };
    for rotations in [true, false] {
        let mut p = Particles::default();
        let mut s = Sphere::new(DVec3::new(0.0, 0.0, 0.5 * d - 7e-6), d, rho);
        s.orientation = DQuat::from_rotation_x(0.7);
        p.push(s);
        p.angular_velocity[0] = DVec3::new(2e4, 0.0, 1e4);
        let params = Params {
            dt: 1e-7,
            // Strong gravity keeps the contact (about 7 µm deep) through the run.
            gravity: DVec3::new(0.0, 0.0, -1e5),
            gamma_n: gamma,
            rotations,
            allow_unstable_dt: true,
            ..Params::default()
        };
        let mats = vec![MaterialModel::Table(table.clone())];
        let mut w = World::new(p, mats, vec![Wall::floor(0.0)], open_box(), params).unwrap();
        let q0 = w.particles().orientation[0];
        for _ in 0..3 {
            w.run(40).unwrap();
            if !rotations {
                // Turned by hand between calls.
                let q = DQuat::from_rotation_y(0.9) * w.particles().orientation[0];
                w.set_orientation(0, q).unwrap();
                w.run(1).unwrap();
            }
            let f = w.wall_force()[0].length();
            let want = expected(&w);
            assert!(
                want > 0.0 && (f - want).abs() <= 1e-12 * want,
                "{rotations}: {f} vs {want}"
            );
        }
        assert!(
            q0.angle_between(w.particles().orientation[0]) > 0.2,
            "it turned"
        );
    }
}

/// Orientations set by hand between calls (`World::set_orientation`) reach the modulus
/// reuse: after a zirconia sphere pressed against a fixed one is turned, the next step's forces
/// are those of a new world built at that state (which looks every modulus up afresh), bit for
/// bit; with the reuse's stale entries they would differ by about |∇ ln Ẽ*| times the turn.
#[test]
fn orientations_set_by_hand_reach_the_modulus_reuse() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let d = 0.01;
    let p = pressed_pair(d, 0.9995, DQuat::IDENTITY);
    let params = Params {
        dt: 1e-8,
        gravity: DVec3::ZERO,
        allow_unstable_dt: true,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Table(table.clone())];
    let mut w = World::new(p, mats.clone(), vec![], open_box(), params.clone()).unwrap();
    w.run(10).unwrap();
    let q = DQuat::from_rotation_y(0.8) * w.particles().orientation[1];
    w.set_orientation(1, q).unwrap();
    w.run(1).unwrap();
    assert_eq!(w.contact_pairs(), 1);
    let fresh = World::new(w.particles().clone(), mats, vec![], open_box(), params).unwrap();
    assert_eq!(w.force(), fresh.force());
}

/// A version-2 checkpoint (the modulus reuse's entries in that version's 32-byte encoding) is read
/// with its entries dropped: the restored world continues exactly as a new world at that state,
/// whose pairs are all looked up afresh; a version-3 checkpoint keeps its entries.
#[test]
fn version_2_checkpoints_restore_with_fresh_lookups() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let p = pressed_pair(0.01, 0.9995, DQuat::IDENTITY);
    let params = Params {
        dt: 1e-8,
        gravity: DVec3::ZERO,
        allow_unstable_dt: true,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Table(table.clone())];
    let world = |p: Particles| World::new(p, mats.clone(), vec![], open_box(), params.clone());
    let mut w = world(p.clone()).unwrap();
    w.run(10).unwrap();
    let mut bytes = w.checkpoint().to_bytes();
    let current = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(current.moduli.len(), 1);
    // The version is outside the checksummed payload.
    bytes[8..12].copy_from_slice(&2u32.to_le_bytes());
    let old = Checkpoint::from_bytes(&bytes).unwrap();
    assert!(old.moduli.is_empty());
    assert_eq!(old.particles, current.particles);
    let mut restored = world(p).unwrap();
    restored.restore(old.clone()).unwrap();
    let mut new = world(old.particles).unwrap();
    restored.run(5).unwrap();
    new.run(5).unwrap();
    assert_eq!(restored.particles().position, new.particles().position);
    assert_eq!(restored.force(), new.force());
}

/// Strong normal damping lowers the stable step: two zirconia-like spheres (d = 10 mm) meeting at
/// ±1 m/s with γ_n = 10⁶ N s/m (deeply overdamped) at 1/2000 of the Hertz duration, a step that
/// is stable without damping, gained energy (restitution 5.9 after two steps). The step is now
/// refused, and at the engine's estimate the kinetic energy never exceeds its initial value.
#[test]
fn strong_damping_lowers_the_stable_step() {
    let (d, v, rho): (f64, f64, f64) = (0.01, 1.0, 5680.0);
    let e_star: f64 = 120e9;
    let mut p = Particles::default();
    for (x, vx) in [(-0.5 * d - 1e-6, v), (0.5 * d + 1e-6, -v)] {
        let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), d, rho);
        s.velocity = DVec3::new(vx, 0.0, 0.0);
        p.push(s);
    }
    let m = p.mass[0];
    // Hertz duration of the pair (Johnson 1985): m* = m/2, R* = d/4, E* = e_star/2, v = 2 m/s.
    let tc = 2.8683 * ((0.5 * m).powi(2) / (0.25 * d * (0.5 * e_star).powi(2) * 2.0 * v)).powf(0.2);
    let params = |dt: f64, gamma_n: f64, allow: bool| Params {
        dt,
        gamma_n,
        gravity: DVec3::ZERO,
        allow_unstable_dt: allow,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Isotropic { e_star }];
    let world = |pr: Params| World::new(p.clone(), mats.clone(), vec![], open_box(), pr);
    // Undamped, the step is accepted; with γ_n = 10⁶ it is refused, naming the damping.
    assert!(world(params(tc / 2000.0, 0.0, false)).is_ok());
    let err = match world(params(tc / 2000.0, 1e6, false)) {
        Ok(_) => panic!("a step unstable under damping was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("damping"), "{err}");
    // At the damped estimate the motion only loses energy.
    let probe = world(params(tc / 2000.0, 1e6, true)).unwrap();
    let dt = probe.stable_time_step();
    assert!(
        dt < tc / 2000.0 / 10.0,
        "damped estimate {dt} vs {}",
        tc / 2000.0
    );
    let mut w = world(params(dt, 1e6, false)).unwrap();
    let e0 = w.kinetic_energy();
    for _ in 0..20_000 {
        w.advance().unwrap();
        assert!(
            w.kinetic_energy() <= e0 * (1.0 + 1e-12),
            "energy gained at step {}",
            w.step()
        );
    }
}
