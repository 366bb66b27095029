//! The first-order modulus reuse: off while bodies turn, within its error bound, its entries
//! carried through list rebuilds, and orientations set by hand reaching it.

use super::support::*;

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
