//! The first-order modulus reuse: following turning bodies, within its error bound (keyed by the
//! normal or by crystal-frame normals), its entries carried through list rebuilds, and
//! orientations set by hand reaching it.

use super::support::*;

/// With orientations integrated, a body's modulus along an unchanged normal changes as it turns,
/// which a reuse keyed by the global normal would not see: the entries are then keyed by both
/// bodies' crystal-frame normals. A zirconia sphere pressed against a fixed one spins through
/// 0.02 rad in 100 steps, 2e-4 rad a step (so each entry serves about five steps at θ = 1e-3
/// rad), along an unchanged normal. The force at the end is within the reuse's bound of fresh
/// lookups at the same state, while the change the spin makes to the modulus (what an entry keyed
/// by the global normal would have missed) is a hundred times the bound and more.
#[test]
fn modulus_reuse_follows_turning_bodies() {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let d = 0.01;
    let mut p = pressed_pair(d, 0.999, DQuat::from_rotation_y(0.4));
    let dt = 1e-7;
    p.angular_velocity[1] = DVec3::new(0.0, 1.0, 1.0).normalize() * (2e-4 / dt);
    let theta = 1e-3;
    let params = Params {
        dt,
        gravity: DVec3::ZERO,
        rotations: true,
        allow_unstable_dt: true,
        modulus_refresh_angle: theta,
        // (One contact refreshing every fifth step would make the fallback step aside.)
        modulus_reuse_fallback: false,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Table(table.clone())];
    let q0 = p.orientation.clone();
    let mut w = World::new(p, mats.clone(), vec![], open_box(), params.clone()).unwrap();
    w.run(100).unwrap();
    assert_eq!(w.contact_pairs(), 1, "still in contact");
    let turned = q0[1].angle_between(w.particles().orientation[1]);
    assert!((turned - 0.02).abs() < 1e-9, "turned {turned} rad");
    let fresh = Params {
        modulus_refresh_angle: 0.0,
        ..params
    };
    let exact = World::new(
        w.particles().clone(),
        mats.clone(),
        vec![],
        open_box(),
        fresh.clone(),
    )
    .unwrap();
    let f = |w: &World| w.force()[1].x;
    let error = ((f(&w) - f(&exact)) / f(&exact)).abs();
    // The state at the end with the orientations of the start: the modulus the spin changed.
    let mut unturned = w.particles().clone();
    unturned.orientation = q0;
    let before = World::new(unturned, mats, vec![], open_box(), fresh).unwrap();
    let change = ((f(&before) - f(&exact)) / f(&exact)).abs();
    // The bound of docs/dem.md for entries keyed by crystal-frame normals, with the table's
    // curvature max |∇² Ẽ|/Ẽ and gradient max |∇ ln Ẽ|.
    let eps = 0.5 * 3f64.sqrt() / 32767.0;
    let (c, g) = (curvature(&table), table.max_log_gradient());
    let bound = 0.5 * (theta + eps).powi(2) * (c + 2.0 * g * g)
        + theta * (2e-4 + 3f64.sqrt() * 4.0 / 32767.0)
        + 2f64.powi(-28);
    eprintln!("error {error:e}, bound {bound:e}, the spin's change {change:e} (c {c}, g {g})");
    assert!(error > 0.0, "the reuse was used");
    assert!(error < bound, "error {error:e} vs bound {bound:e}");
    assert!(
        change > 100.0 * bound,
        "the spin changes the force by {change:e}"
    );
}

/// max |∇² Ẽ|/Ẽ of a table on the sphere, by second differences (step 0.01 rad) along three
/// directions at each of 2000 points.
fn curvature(table: &ModulusTable) -> f64 {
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
    curvature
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
    reuse_stays_within_its_bound(false);
}

/// [`modulus_cache_stays_within_its_bound`] with every sphere spinning (0.3 θ per step, about an
/// axis of its own), so that the entries are keyed by both crystal-frame normals and refresh as
/// the bodies turn; the bound of docs/dem.md for them.
#[test]
fn crystal_keyed_modulus_cache_stays_within_its_bound() {
    reuse_stays_within_its_bound(true);
}

fn reuse_stays_within_its_bound(turning: bool) {
    let zr = Material::builtin("zirconia").unwrap();
    let table = truncated_table(&zr);
    let g = table.max_log_gradient();
    assert!(g > 0.1 && g < 10.0, "gradient {g}");
    let curvature = curvature(&table);
    assert!(
        curvature > 0.1 && curvature < 100.0,
        "curvature {curvature}"
    );
    // `split`: the particles alternate between two material ids holding the same table, which
    // takes the one-pair-at-a-time path instead of the chunked one.
    let angle = 1e-3;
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
            if turning {
                let axis = DVec3::new((k as f64).sin(), (2.0 * k as f64).cos(), 0.5).normalize();
                p.angular_velocity[k] = axis * (0.3 * angle / 1e-7);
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
            rotations: turning,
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
    // Keyed by both crystal-frame normals, the second-order term has the composite's curvature
    // in both (≤ max |∇² Ẽ|/Ẽ + 2 max |∇ ln Ẽ|², docs/dem.md) and each key's gradient is
    // rounded.
    let (second, keys) = if turning {
        (curvature + 2.0 * g * g, 2.0)
    } else {
        (curvature, 1.0)
    };
    let bound = 0.5 * (angle + eps).powi(2) * second
        + angle * (2e-4 + keys * 0.5 * 3f64.sqrt() * 4.0 / 32767.0)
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
