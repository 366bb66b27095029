//! Bad states and steps named before or when they happen: invalid states and parameters, an
//! unstable step, excessive and initial overlaps, and the damped stability limit.

use super::support::*;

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
