//! Friction (`Params::friction`) against closed forms: a sphere on an incline sticks and rolls
//! without slipping, at a = 5/7 g sin θ, while tan θ < 7μ/2, and slides above that with
//! a = g (sin θ − μ cos θ) and ω̇ = 5/2 μ g cos θ / r; with rolling resistance μ_r a rolling
//! sphere decelerates at 5/7 μ_r g and stops; the trajectory with friction depends neither
//! on the threads, nor on the list, nor on restarts; frictionless scenes do not see the field.

use dem_core::{
    Checkpoint, Friction, MaterialModel, Params, Particles, SimBox, Sphere, Tangential, Wall, World,
};
use glam::DVec3;

const D: f64 = 0.01;
const RHO: f64 = 7850.0;
/// Steel: E = 200 GPa, ν = 0.3, G = E / (2 (1 + ν)).
const E: f64 = 200e9;
const NU: f64 = 0.3;

fn steel() -> MaterialModel {
    MaterialModel::Isotropic {
        e_star: E / (1.0 - NU * NU),
    }
}

fn friction(mu: f64) -> Friction {
    let g = E / (2.0 * (1.0 + NU));
    Friction {
        mu,
        gamma_t: 50.0,
        tangential: vec![Tangential::Mindlin {
            compliance: (2.0 - NU) / g,
        }],
        rolling: None,
    }
}

fn open_box() -> SimBox {
    SimBox {
        lo: DVec3::splat(-10.0),
        hi: DVec3::splat(10.0),
        periodic: [false; 3],
    }
}

/// A steel sphere resting on a rigid floor under gravity tilted by `theta` about y (the slope
/// runs down +x), with friction μ: its velocity and spin at `t1` and `t2` (s).
fn incline(theta: f64, mu: f64, t1: f64, t2: f64) -> ((DVec3, DVec3), (DVec3, DVec3)) {
    let g = 9.81;
    let mut p = Particles::default();
    // Resting at its static overlap under the normal load m g cos θ (eq 58 with R* = R).
    let m = RHO * std::f64::consts::PI * D.powi(3) / 6.0;
    let e_star = E / (1.0 - NU * NU);
    let delta = (m * g * theta.cos() / (4.0 / 3.0 * e_star * (0.5 * D).sqrt())).powf(2.0 / 3.0);
    p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.5 * D - delta), D, RHO));
    let params = Params {
        dt: 1e-6,
        gravity: DVec3::new(theta.sin(), 0.0, -theta.cos()) * g,
        gamma_n: 50.0,
        skin: 1e-4,
        friction: Some(friction(mu)),
        ..Params::default()
    };
    let mut w = World::new(p, vec![steel()], vec![Wall::floor(0.0)], open_box(), params).unwrap();
    let dt = w.params().dt;
    let state = |w: &World| (w.particles().velocity[0], w.particles().angular_velocity[0]);
    w.run((t1 / dt).round() as u64).unwrap();
    let a = state(&w);
    w.run(((t2 - t1) / dt).round() as u64).unwrap();
    (a, state(&w))
}

#[test]
fn a_sphere_rolls_without_slipping_below_tan_theta_7mu_over_2() {
    let (mu, g, r) = (0.3, 9.81, 0.5 * D);
    // tan θ = 0.36 < 7μ/2 = 1.05.
    let theta = 20f64.to_radians();
    let (t1, t2) = (0.01, 0.05);
    let ((v1, w1), (v2, w2)) = incline(theta, mu, t1, t2);
    let a = (v2.x - v1.x) / (t2 - t1);
    let expect = 5.0 / 7.0 * g * theta.sin();
    let rel = (a - expect).abs() / expect;
    eprintln!("rolling: a = {a} m/s² against {expect}: {rel:e}; v {v2}, ω {w2}");
    assert!(rel < 1e-9, "a = {a}, expected {expect} ({rel:e})");
    // No slip: the contact point is at rest, v = ω r (ω about +y for motion along +x).
    let slip = (v2.x - w2.y * r).abs() / v2.x;
    assert!(slip < 1e-9, "slip {slip:e}: v {v2}, ω {w2}");
    assert!(v2.y.abs() < 1e-12 && v2.z.abs() < 1e-9 && w1.x.abs() < 1e-9);
}

#[test]
fn a_sphere_slides_above_tan_theta_7mu_over_2() {
    let (mu, g, r) = (0.3, 9.81, 0.5 * D);
    // tan θ = 1.73 > 1.05.
    let theta = 60f64.to_radians();
    let (t1, t2) = (0.01, 0.05);
    let ((v1, w1), (v2, w2)) = incline(theta, mu, t1, t2);
    let a = (v2.x - v1.x) / (t2 - t1);
    let expect = g * (theta.sin() - mu * theta.cos());
    let rel = (a - expect).abs() / expect;
    let spin = (w2.y - w1.y) / (t2 - t1);
    let spin_expect = 2.5 * mu * g * theta.cos() / r;
    let rel_spin = (spin - spin_expect).abs() / spin_expect;
    eprintln!(
        "sliding: a = {a} m/s² against {expect} ({rel:e}); dω/dt = {spin} against {spin_expect} \
         ({rel_spin:e})"
    );
    assert!(rel < 1e-9, "a = {a}, expected {expect} ({rel:e})");
    assert!(rel_spin < 1e-9, "dω/dt = {spin}, expected {spin_expect}");
    // It slips: the contact point moves down the slope.
    assert!(v2.x - w2.y * r > 0.1 * v2.x);
}

/// A steel sphere at its static overlap on a rigid floor, rolling along +x at `v0` without
/// slipping (ω = v0/r about +y), with friction μ = 0.5 and rolling resistance `mu_r`: its
/// velocity and spin after each of `times` (s, increasing).
fn rolling_on_floor(mu_r: f64, v0: f64, times: &[f64]) -> Vec<(DVec3, DVec3)> {
    let g = 9.81;
    let m = RHO * std::f64::consts::PI * D.powi(3) / 6.0;
    let e_star = E / (1.0 - NU * NU);
    let delta = (m * g / (4.0 / 3.0 * e_star * (0.5 * D).sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::default();
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, 0.5 * D - delta), D, RHO);
    s.velocity = DVec3::X * v0;
    p.push(s);
    p.angular_velocity[0] = DVec3::Y * (v0 / (0.5 * D));
    let params = Params {
        dt: 1e-6,
        gravity: DVec3::new(0.0, 0.0, -g),
        gamma_n: 50.0,
        skin: 1e-4,
        friction: Some(Friction {
            rolling: Some(mu_r),
            ..friction(0.5)
        }),
        ..Params::default()
    };
    let mut w = World::new(p, vec![steel()], vec![Wall::floor(0.0)], open_box(), params).unwrap();
    let mut t = 0.0;
    let mut out = vec![];
    for &tk in times {
        w.run(((tk - t) / 1e-6).round() as u64).unwrap();
        t = tk;
        out.push((w.particles().velocity[0], w.particles().angular_velocity[0]));
    }
    out
}

/// The constant directional torque μ_r r F_n against a rolling sphere: with no slip,
/// m a = F_t and I a / r = −r F_t − μ_r r m g give a = −5/7 μ_r g; the sphere stops at
/// t = v0/|a| and then rests, rocking by at most the torque's one-step impulse,
/// Δv = r M Δt / I = 5/2 μ_r g Δt.
#[test]
fn rolling_resistance_stops_a_rolling_sphere_at_5_7_mu_r_g() {
    let (mu_r, v0, g, r) = (0.1, 0.05, 9.81, 0.5 * D);
    let a = 5.0 / 7.0 * mu_r * g;
    let stop = v0 / a;
    let s = rolling_on_floor(mu_r, v0, &[0.01, 0.05, stop + 0.01, stop + 0.02]);
    let ((v1, _), (v2, w2)) = (s[0], s[1]);
    let decel = (v1.x - v2.x) / 0.04;
    let rel = (decel - a).abs() / a;
    eprintln!("rolling resistance: a = {decel} m/s² against {a}: {rel:e}");
    assert!(rel < 1e-9, "a = {decel}, expected {a} ({rel:e})");
    let slip = (v2.x - w2.y * r).abs() / v2.x;
    assert!(slip < 1e-9, "slip {slip:e}: v {v2}, ω {w2}");
    let rock = 2.5 * mu_r * g * 1e-6;
    for (v, w) in &s[2..] {
        eprintln!("after the stop: v {v}, ω r {}", w.y * r);
        assert!(v.x.abs() <= rock && (w.y * r).abs() <= rock, "v {v}, ω {w}");
    }
    // Without rolling resistance it rolls on at v0.
    let free = rolling_on_floor(0.0, v0, &[0.05]);
    assert!((free[0].0.x - v0).abs() < 1e-9 * v0, "{}", free[0].0.x);
}

/// A jittered cubic lattice of 216 spheres, periodic in x and y, falling onto a floor with random
/// velocities and spins, friction μ = 0.5: half zirconia from its table with an isotropic
/// tangential estimate and half steel (`mixed`, the several-material path of the force kernel),
/// or all zirconia with the crystal's tangential tensor (the one-material, batched path); `split`
/// gives half the zirconia spheres a second, identical material (the several-material path on
/// the one-material physics).
fn frictional_world(skin: f64, mixed: bool) -> World {
    frictional_world_split(skin, mixed, false)
}

fn frictional_world_split(skin: f64, mixed: bool, split: bool) -> World {
    use contact_table::random::XorShift64;
    use contact_table::{Law, Material, TableStore};
    let table = TableStore::new()
        .load_existing(&Material::builtin("zirconia").unwrap(), Law::Truncated)
        .unwrap()
        .0;
    let side = 6;
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(side as f64 * 0.999 * D, side as f64 * 0.999 * D, 1.0),
        periodic: [true, true, false],
    };
    let mut rng = XorShift64::new(0x5851_f42d_4c95_7f2d);
    let mut u = move || rng.uniform() - 0.5;
    let mut p = Particles::default();
    for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                let c = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * (0.999 * D);
                let mut s = Sphere::new(c + DVec3::new(u(), u(), u()) * (0.0004 * D), D, RHO);
                s.velocity = DVec3::new(u(), u(), u()) * 0.1;
                s.orientation = glam::DQuat::from_xyzw(u(), u(), u(), u()).normalize();
                s.material = if mixed || split {
                    ((i + j + k) % 2) as u16
                } else {
                    0
                };
                p.push(s);
            }
        }
    }
    for w in p.angular_velocity.iter_mut() {
        *w = DVec3::new(u(), u(), u()) * 20.0;
    }
    let g_zr = 77e9; // an isotropic estimate for zirconia's (2 − ν)/G
    let mut fr = friction(0.5);
    let zirconia = if mixed {
        Tangential::Mindlin {
            compliance: (2.0 - 0.3) / g_zr,
        }
    } else {
        use contact_table::{stick::ComplianceTable, Grid, Interp};
        let grid = Grid::CubeMap {
            cells: 8,
            interp: Interp::Cubic,
        };
        let zr = Material::builtin("zirconia").unwrap();
        let stick = ComplianceTable::generate(&zr, grid, aniso_elastic::Quadrature::DEFAULT);
        Tangential::Anisotropic(std::sync::Arc::new(stick.unwrap()))
    };
    fr.tangential.insert(0, zirconia.clone());
    if split {
        fr.tangential[1] = zirconia;
    }
    let params = Params {
        dt: 2e-7,
        gamma_n: 1.0,
        skin,
        allow_unstable_dt: true,
        friction: Some(fr),
        ..Params::default()
    };
    let table = MaterialModel::Table(std::sync::Arc::new(table));
    let mats = if split {
        vec![table.clone(), table]
    } else {
        vec![table, steel()]
    };
    World::new(p, mats, vec![Wall::floor(0.0)], bx, params).unwrap()
}

#[test]
fn frictional_trajectories_ignore_threads_lists_and_restarts() {
    trajectories_ignore_threads_lists_and_restarts(true);
}

#[test]
fn one_material_frictional_trajectories_ignore_threads_lists_and_restarts() {
    trajectories_ignore_threads_lists_and_restarts(false);
}

/// The one-material pass (four contacts at a time, batched lookups) and the several-material pass
/// (one pair at a time) compute the same frictional law with the same operations: the same
/// trajectory to the bit.
#[test]
fn batched_and_pair_at_a_time_frictional_laws_agree_to_the_bit() {
    for rolling in [None, Some(0.2)] {
        frictional_laws_agree_to_the_bit(rolling);
    }
}

/// [`batched_and_pair_at_a_time_frictional_laws_agree_to_the_bit`] with rolling resistance
/// `rolling`.
fn frictional_laws_agree_to_the_bit(rolling: Option<f64>) {
    let run = |split: bool| {
        let mut w = frictional_world_split(1e-5, false, split);
        let mut params = w.params().clone();
        params.friction.as_mut().unwrap().rolling = rolling;
        w.set_params(params).unwrap();
        w.run(200).unwrap();
        let p = w.checkpoint().particles;
        (
            (p.position, p.velocity),
            (p.orientation, p.angular_velocity),
            w.torque().to_vec(),
        )
    };
    let (one, split) = (run(false), run(true));
    assert!(one.2.iter().any(|t| t.length() > 0.0), "friction acted");
    assert!(one == split, "the two passes differ");
}

fn trajectories_ignore_threads_lists_and_restarts(mixed: bool) {
    let steps = 250;
    let frictional_world = |skin| frictional_world(skin, mixed);
    let run = |threads: usize, skin: f64, restart_at: Option<u64>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut w = frictional_world(skin);
            if let Some(k) = restart_at {
                w.run(k).unwrap();
                let c = w.checkpoint();
                // The modulus reuse's entries (keyed by crystal-frame normals, the spheres
                // turn) are part of what restarts exactly.
                assert!(!c.crystal_moduli.is_empty(), "no reuse entries at step {k}");
                // With the crystal's tensor (one material), the entries carry its compliances.
                let tensor = c.crystal_moduli.iter().all(|e| e.compliance.is_some());
                assert!(tensor != mixed, "compliances with the entries: {tensor}");
                let bytes = c.to_bytes();
                w = frictional_world(skin);
                w.restore(Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
            }
            w.run(steps - restart_at.unwrap_or(0)).unwrap();
            let c = w.checkpoint();
            (
                c.particles,
                w.list_builds(),
                c.tangential.len(),
                c.wall_tangential.len(),
            )
        })
    };
    let reference = run(1, 1e-5, None);
    // Friction acted: pairs and floor contacts hold histories, and the spheres turned.
    assert!(
        reference.2 > 100 && reference.3 > 10,
        "{} {}",
        reference.2,
        reference.3
    );
    let wide = run(2, 4e-3, None);
    assert!(reference.1 > wide.1, "builds {} vs {}", reference.1, wide.1);
    assert!(
        reference.0 == wide.0,
        "threads or the list change the trajectory"
    );
    for k in [1, 97, 180] {
        assert!(
            reference.0 == run(1, 1e-5, Some(k)).0,
            "a restart at step {k} changes the trajectory"
        );
    }
}

/// A sphere thrown along a floor without spin (v₀ = 1 m/s, μ = 0.3, no normal damping) slides, spins up
/// and rolls: its angular momentum about the contact point is conserved, so it rolls on at
/// v = 5/7 v₀ with ω = v / r, having lost m v₀² / 7 of kinetic energy. The work of friction,
/// Σ F_t · v_slip Δt over the steps (midpoint slip velocities, the engine's tangential forces),
/// equals the energy lost; each within 1e-9 (the issue asks 1e-6).
#[test]
fn sliding_turns_into_rolling_and_friction_does_the_work_lost() {
    let (g, r, v0, mu) = (9.81, 0.5 * D, 1.0, 0.3);
    let m = RHO * std::f64::consts::PI * D.powi(3) / 6.0;
    let e_star = E / (1.0 - NU * NU);
    let delta = (m * g / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::default();
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, r - delta), D, RHO);
    s.velocity = DVec3::new(v0, 0.0, 0.0);
    p.push(s);
    // γ_t damps the tangential spring's vibration once the sphere sticks; it is part of the
    // tangential force, hence of the friction's work.
    let fr = friction(mu);
    let params = Params {
        dt: 1e-6,
        gravity: DVec3::new(0.0, 0.0, -g),
        gamma_n: 0.0,
        skin: 1e-4,
        friction: Some(fr),
        ..Params::default()
    };
    let mut w = World::new(p, vec![steel()], vec![Wall::floor(0.0)], open_box(), params).unwrap();
    let dt = w.params().dt;
    let kinetic = |w: &World| w.kinetic_energy();
    let slip = |w: &World| {
        let p = w.particles();
        p.velocity[0] + p.angular_velocity[0].cross(DVec3::new(0.0, 0.0, -r))
    };
    let e0 = kinetic(&w);
    let mut work = 0.0;
    // Sliding lasts 2 v₀ / (7 μ g) = 0.097 s; run 0.15 s.
    for _ in 0..150_000 {
        // The floor's tangential force on the sphere (the normal force and gravity are along z).
        let f_t = DVec3::new(w.force()[0].x, w.force()[0].y, 0.0);
        let before = slip(&w);
        w.advance().unwrap();
        work += f_t.dot(0.5 * (before + slip(&w))) * dt;
    }
    let p = w.particles();
    let (v, omega) = (p.velocity[0], p.angular_velocity[0]);
    let lost = e0 - kinetic(&w);
    let rel_v = (v.x - 5.0 / 7.0 * v0).abs() / v0;
    let rel_roll = (omega.y * r - v.x).abs() / v.x;
    let rel_lost = (lost - m * v0 * v0 / 7.0).abs() / lost;
    let rel_work = (-work - lost).abs() / lost;
    eprintln!(
        "v = {} (5/7 v₀: {rel_v:e}), ω r − v: {rel_roll:e}, energy lost {lost:e} J (m v₀²/7: \
         {rel_lost:e}), friction work {:e} J ({rel_work:e})",
        v.x, -work
    );
    assert!(rel_v < 1e-9 && rel_roll < 1e-9, "v {v}, ω {omega}");
    assert!(rel_lost < 1e-9, "energy lost {lost}");
    assert!(rel_work < 1e-9, "friction work {} against {lost}", -work);
}

/// The anisotropic tangential stiffness (`Tangential::Anisotropic`, docs/tangential.md) decides
/// the rebound spin of an oblique impact by the crystal's orientation. A zirconia sphere hits a
/// rigid floor at 10° from the normal (μ = 1, sticking through most of the contact) in an
/// orientation where E_t along the floor's normal is most anisotropic among a few, turned about
/// the normal so that an eigenvector of E_t lies along the slip: once along the eigenvector of
/// the larger eigenvalue λ₁, once (turned by 90°) along that of the smaller λ₂. Each rebound spin
/// equals that of the same sphere with Mindlin's scalar stiffness 2a λ (compliance 4/λ), to the
/// small change of E_t as the crystal turns during the impact; the two differ by far more.
#[test]
fn the_rebound_spin_follows_the_tangential_tensor_of_the_orientation() {
    use aniso_elastic::Quadrature;
    use contact_table::stick::ComplianceTable;
    use contact_table::{Law, Material, TableStore};
    use glam::DQuat;
    use std::sync::Arc;
    let zr = Material::builtin("zirconia").unwrap();
    let normal_table = Arc::new(
        TableStore::new()
            .load_existing(&zr, Law::Truncated)
            .unwrap()
            .0,
    );
    let stick = Arc::new(
        ComplianceTable::generate(&zr, Law::Truncated.default_grid(), Quadrature::DEFAULT).unwrap(),
    );
    let n = -DVec3::Z; // from the sphere to the floor
                       // E_t on the floor's plane (x, y) of a sphere in orientation q.
    let e_t = |q: DQuat| {
        let r = glam::DMat3::from_quat(q).transpose();
        let c = r.transpose() * stick.lookup(r * n).crystal * r;
        let m = [[c.x_axis.x, c.y_axis.x], [c.x_axis.y, c.y_axis.y]];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            [m[1][1] / det, -m[0][1] / det],
            [-m[1][0] / det, m[0][0] / det],
        ]
    };
    let eigen = |e: [[f64; 2]; 2]| {
        let mean = 0.5 * (e[0][0] + e[1][1]);
        let r = (0.5 * (e[0][0] - e[1][1])).hypot(e[0][1]);
        let phi = 0.5 * (2.0 * e[0][1]).atan2(e[0][0] - e[1][1]);
        (mean + r, mean - r, phi)
    };
    // The most anisotropic of a few orientations.
    let mut rng = contact_table::random::XorShift64::new(12);
    let q = (0..40)
        .map(|_| rng.uniform_quaternion())
        .max_by(|a, b| {
            let ratio = |q: DQuat| {
                let (l1, l2, _) = eigen(e_t(q));
                l1 / l2
            };
            ratio(*a).total_cmp(&ratio(*b))
        })
        .unwrap();
    let (l1, l2, phi) = eigen(e_t(q));
    assert!(l1 / l2 > 1.3, "eigenvalue ratio {}", l1 / l2);
    // Turned about z so that the eigenvector of λ₁ is along x, and by 90° more.
    let q1 = DQuat::from_rotation_z(-phi) * q;
    let q2 = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2) * q1;
    for (q, l) in [(q1, l1), (q2, l2)] {
        let e = e_t(q);
        assert!(
            e[0][1].abs() < 1e-9 * l && (e[0][0] - l).abs() < 1e-9 * l,
            "{e:?}"
        );
    }
    let impact = |q: DQuat, law: Tangential| {
        let mut p = Particles::default();
        let mut s = Sphere::new(DVec3::new(0.0, 0.0, 0.5 * D + 1e-8), D, 5680.0);
        let theta = 10f64.to_radians();
        s.velocity = DVec3::new(theta.sin(), 0.0, -theta.cos());
        s.orientation = q;
        p.push(s);
        let params = Params {
            dt: 1e-7,
            gravity: DVec3::ZERO,
            gamma_n: 0.0,
            skin: 1e-3,
            friction: Some(Friction {
                mu: 1.0,
                gamma_t: 0.0,
                tangential: vec![law],
                rolling: None,
            }),
            ..Params::default()
        };
        let mats = vec![MaterialModel::Table(normal_table.clone())];
        let mut w = World::new(p, mats, vec![Wall::floor(0.0)], open_box(), params).unwrap();
        w.run(2000).unwrap();
        assert!(
            w.particles().velocity[0].z > 0.9 * theta.cos(),
            "it rebounds"
        );
        w.particles().angular_velocity[0].y
    };
    let mut spins = vec![];
    for (q, l) in [(q1, l1), (q2, l2)] {
        let aniso = impact(q, Tangential::Anisotropic(stick.clone()));
        let iso = impact(
            q,
            Tangential::Mindlin {
                compliance: 4.0 / l,
            },
        );
        let rel = (aniso - iso).abs() / iso.abs();
        eprintln!(
            "λ = {:.4e} Pa: rebound spin {aniso} rad/s, Mindlin with 2aλ {iso} ({rel:e})",
            l
        );
        assert!(rel < 2e-3, "{aniso} against {iso}");
        spins.push(aniso);
    }
    let apart = (spins[0] - spins[1]).abs() / spins[0].abs();
    eprintln!("the two orientations' spins differ by {apart:e}");
    assert!(apart > 0.02, "{spins:?}");
}

/// Isotropic spheres' orientations enter no force: with friction alone they spin but keep their
/// orientations; with `rotations` set their orientations turn too (by eq 53, about the spin), and
/// every position, velocity and spin is the same to the bit either way.
#[test]
fn isotropic_frictional_spheres_turn_only_when_asked() {
    let run = |rotations: bool| {
        let mut p = Particles::default();
        let mut s = Sphere::new(DVec3::new(0.0, 0.0, 0.5 * D - 1e-7), D, RHO);
        s.velocity = DVec3::new(0.5, 0.0, 0.0);
        p.push(s);
        let params = Params {
            dt: 1e-6,
            gamma_n: 50.0,
            skin: 1e-4,
            rotations,
            friction: Some(friction(0.3)),
            ..Params::default()
        };
        let mut w =
            World::new(p, vec![steel()], vec![Wall::floor(0.0)], open_box(), params).unwrap();
        w.run(2000).unwrap();
        let p = w.particles();
        (
            (p.position[0], p.velocity[0], p.angular_velocity[0]),
            p.orientation[0],
        )
    };
    let (kept, turned) = (run(false), run(true));
    assert!(kept.0 == turned.0, "the motion differs");
    assert!(kept.0 .2.y > 1.0, "it spins: {}", kept.0 .2);
    assert_eq!(kept.1, glam::DQuat::IDENTITY);
    // Turned about y, the spin's axis, by about ∫ω dt > 0.
    let (axis, angle) = turned.1.to_axis_angle();
    assert!(angle > 1e-3 && axis.y > 0.999, "{axis} {angle}");
}

/// `World::pair_contacts` recomputes the forces the passes used: each particle's pair contacts,
/// wall contacts and weight add up to its force, on both the one-material and the
/// several-material path, to rounding (1e-12 of the particle's largest contact force).
#[test]
fn pair_contacts_add_up_to_the_forces() {
    for mixed in [false, true] {
        let mut w = frictional_world(1e-5, mixed);
        w.run(150).unwrap();
        let p = w.particles();
        let n = p.len();
        let mut sum: Vec<DVec3> = (0..n).map(|i| w.params().gravity * p.mass[i]).collect();
        let mut scale = vec![0.0_f64; n];
        let contacts = w.pair_contacts();
        let mut tangential = 0;
        for c in &contacts {
            let f = c.normal * c.normal_force + c.tangential;
            sum[c.j] += f;
            sum[c.i] -= f;
            scale[c.i] = scale[c.i].max(f.length());
            scale[c.j] = scale[c.j].max(f.length());
            tangential += (c.tangential.length() > 1e-3 * c.normal_force) as usize;
        }
        for wi in 0..w.walls().len() {
            for (i, f) in w.wall_contact_forces(wi).iter().enumerate() {
                sum[i] += *f;
                scale[i] = scale[i].max(f.length());
            }
        }
        assert!(
            tangential > 50,
            "{tangential} of {} contacts",
            contacts.len()
        );
        for i in 0..n {
            let diff = (sum[i] - w.force()[i]).length();
            assert!(
                diff <= 1e-12 * scale[i].max(p.mass[i] * 9.81),
                "mixed {mixed}, particle {i}: {diff:e} N off {}",
                w.force()[i]
            );
        }
    }
}

/// With the modulus reuse keyed by crystal-frame normals, the crystal's stick compliances are
/// looked up with a pair's entry and reused with it, to zeroth order: each body's C(m) is the
/// one at the entry's lookup point, at most θ + ε away. That moves a contact's tangential force
/// by at most 2 κ² ((θ + ε) G_C + 2⁻²³) relative (docs/dem.md; θ at most
/// `TENSOR_REFRESH_ANGLE`), G_C = max |∂C/∂s|_F / tr C_tt
/// (per radian, C_tt the tangential block) and κ the largest condition number of a tangential
/// block, both measured on the table here, plus the modulus reuse's bound in the cap of sliding
/// contacts. The packing's forces after 200 steps (without tangential damping, so that the force
/// is the spring's) against those of fresh lookups at the same state.
#[test]
fn reused_stick_compliances_stay_within_their_bound() {
    use contact_table::stick::{from_voigt, ComplianceTable};
    let Tangential::Anisotropic(table) = frictional_world(1e-5, false)
        .params()
        .friction
        .as_ref()
        .unwrap()
        .tangential[0]
        .clone()
    else {
        panic!("the one-material world has the crystal's tensor");
    };
    // G_C and κ over 2000 directions, three tangent directions (or bases) at each.
    let table: &ComplianceTable = &table;
    let (h, mut g_c, mut kappa) = (0.01_f64, 0.0_f64, 0.0_f64);
    for n in aniso_elastic::modulus::fibonacci_sphere(2000, 0.29) {
        let c = |m: DVec3| from_voigt(table.lookup_voigt(m.normalize()));
        let (a, b) = n.any_orthonormal_pair();
        for (u, v) in [(a, b), (b, a), ((a + b).normalize(), (a - b).normalize())] {
            let cn = c(n);
            let block = [u.dot(cn * u), u.dot(cn * v), v.dot(cn * v)];
            let tr = block[0] + block[2];
            let slope = (c(n + u * h) - c(n - u * h)) * (0.5 / h);
            g_c = g_c.max(
                slope
                    .to_cols_array()
                    .iter()
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt()
                    / tr,
            );
            let root = ((block[0] - block[2]).powi(2) + 4.0 * block[1] * block[1]).sqrt();
            kappa = kappa.max((tr + root) / (tr - root));
        }
    }
    let eps = 0.5 * 3f64.sqrt() / 32767.0;
    // θ and the modulus reuse's bound at θ (docs/dem.md), in the cap of sliding contacts; a
    // larger θ than TENSOR_REFRESH_ANGLE runs at that angle.
    let mut found = vec![];
    for (theta, modulus) in [(1e-3, 6.0e-8), (1e-4, 6.0e-8), (5e-5, 6.0e-8)] {
        let mut w = frictional_world(1e-5, false);
        let mut params = w.params().clone();
        params.modulus_refresh_angle = theta;
        params.modulus_reuse_fallback = false;
        params.friction.as_mut().unwrap().gamma_t = 0.0;
        w.set_params(params.clone()).unwrap();
        w.run(200).unwrap();
        let reused = w.pair_contacts();
        params.modulus_refresh_angle = 0.0;
        w.set_params(params).unwrap();
        w.compute_forces();
        let exact = w.pair_contacts();
        assert_eq!(reused.len(), exact.len());
        let worst = (reused.iter().zip(&exact))
            .filter(|(_, e)| e.tangential.length() > 0.0)
            .map(|(r, e)| (r.tangential - e.tangential).length() / e.tangential.length())
            .fold(0.0, f64::max);
        let angle = f64::min(theta, dem_core::TENSOR_REFRESH_ANGLE);
        let bound = 2.0 * kappa * kappa * ((angle + eps) * g_c + 2f64.powi(-23)) + modulus;
        eprintln!(
            "θ = {theta}: largest tangential force difference {worst:e}, bound {bound:e} \
             (G_C {g_c}, κ {kappa})"
        );
        assert!(worst > 0.0, "the reuse was used");
        assert!(worst < bound, "θ = {theta}: {worst:e} vs {bound:e}");
        found.push(worst);
    }
    assert_eq!(
        found[0], found[1],
        "θ = 1e-3 rad runs at TENSOR_REFRESH_ANGLE"
    );
    assert!(found[2] < found[1], "a smaller angle, a smaller difference");
}
