//! Dense packings and walls: momentum conservation, the forces against a brute-force sum of pair
//! forces, a damped bed whose floor reaction equals its weight, particles reaching walls, and
//! wall contacts that follow the sphere's orientation.

use super::support::*;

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
