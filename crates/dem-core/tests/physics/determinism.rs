//! Results independent of threads, lists, skins, teams and restarts: bit-identical trajectories,
//! the batched path against the per-pair path, and old checkpoints.

use super::support::*;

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
