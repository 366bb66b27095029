//! What the physics checks share: the box, parameters and scenes they build (an impact, a
//! random packing, a pressed pair), the closed-form Hertz duration, the tables, and the imports.

pub use std::sync::Arc;

pub use aniso_elastic::{Material, Quadrature};
pub use contact_table::random::XorShift64;
pub use contact_table::{Law, ModulusTable};
pub use dem_core::neighbours::NeighbourList;
pub use dem_core::{
    Checkpoint, DemError, MaterialModel, Params, Particles, SimBox, Sphere, Wall, World,
};
pub use glam::{DQuat, DVec3};

pub const E_STEEL: f64 = 200e9 / (1.0 - 0.09); // per body
pub const RHO: f64 = 7850.0;
/// Periodic in x and y, open in z.
pub const XY: [bool; 3] = [true, true, false];

pub fn open_box() -> SimBox {
    SimBox {
        lo: DVec3::splat(-1.0),
        hi: DVec3::splat(1.0),
        periodic: [false; 3],
    }
}

pub fn no_gravity(dt: f64, gamma_n: f64) -> Params {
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
pub fn hertz_duration(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.8683 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

pub struct Impact {
    pub duration: f64,
    pub restitution: f64,
    pub energy_error: f64,
}

/// Two equal spheres (or one against the floor) meeting at relative speed v; runs until they part.
pub fn impact(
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

/// The default truncated-law table of `m`.
pub fn truncated_table(m: &Material) -> Arc<ModulusTable> {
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

pub fn random_packing(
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

/// A fixed zirconia sphere of diameter `d` at the origin (in orientation `fixed_orientation`) and
/// a free one at `gap · d` along x, turned by 0.3 rad about z: a pair pressed together.
pub fn pressed_pair(d: f64, gap: f64, fixed_orientation: DQuat) -> Particles {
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
