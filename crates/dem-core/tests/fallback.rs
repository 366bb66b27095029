//! The modulus reuse's fallback (`ReuseFallback`, docs/dem.md): in a lattice shaken so fast that
//! every normal turns past the refresh angle each step, the world steps aside to lookups at every
//! step for `LOOKUP_SPELL` steps, tries the reuse again, and steps aside again; in a still one it
//! never does. While it looks up, its forces are those of a world that always looks up, to the
//! bit; and the trajectory through every change of mode depends neither on the number of threads,
//! nor on the Verlet list, nor on restarts (checkpoints taken at each change).

use std::sync::Arc;

use contact_table::random::XorShift64;
use contact_table::{Law, Material, ModulusTable, TableStore};
use dem_core::{
    Checkpoint, MaterialModel, Params, Particles, SimBox, Sphere, Wall, World, LOOKUP_SPELL,
};
use glam::{DQuat, DVec3};

const D: f64 = 0.008;
const SIDE: usize = 6;

fn zirconia() -> Arc<ModulusTable> {
    Arc::new(
        TableStore::new()
            .load_existing(&Material::builtin("zirconia").unwrap(), Law::Truncated)
            .unwrap()
            .0,
    )
}

/// A cubic lattice of 216 zirconia spheres (six contacts each) of spacing `spacing` d, jittered
/// by up to ±0.002 d if `jitter`, periodic in x and y, on a floor, in random orientations, with
/// velocity components uniform in ±`speed`.
fn lattice(speed: f64, spacing: f64, jitter: bool) -> (Particles, SimBox) {
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(SIDE as f64 * spacing * D, SIDE as f64 * spacing * D, 1.0),
        periodic: [true, true, false],
    };
    let mut rng = XorShift64::new(0x9e37_79b9_7f4a_7c15);
    let mut u = move || rng.uniform() - 0.5;
    let mut p = Particles::default();
    for k in 0..SIDE {
        for j in 0..SIDE {
            for i in 0..SIDE {
                let c = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * (spacing * D);
                let shift = DVec3::new(u(), u(), u()) * (0.004 * D);
                let mut s = Sphere::new(c + if jitter { shift } else { DVec3::ZERO }, D, 5680.0);
                s.velocity = DVec3::new(u(), u(), u()) * (2.0 * speed);
                s.orientation = DQuat::from_xyzw(u(), u(), u(), u()).normalize();
                p.push(s);
            }
        }
    }
    (p, bx)
}

fn world(p: &Particles, bx: SimBox, mats: &[MaterialModel], skin: f64, refresh: f64) -> World {
    let params = Params {
        dt: 1e-6,
        gravity: DVec3::ZERO,
        gamma_n: 0.1,
        skin,
        allow_unstable_dt: true,
        modulus_refresh_angle: refresh,
        ..Params::default()
    };
    World::new(p.clone(), mats.to_vec(), vec![Wall::floor(0.0)], bx, params).unwrap()
}

/// The materials of the two force paths: one table (batched) and a table with an isotropic
/// material on alternate spheres (pair by pair).
fn material_sets(table: &Arc<ModulusTable>) -> [Vec<MaterialModel>; 2] {
    [
        vec![MaterialModel::Table(table.clone())],
        vec![
            MaterialModel::Table(table.clone()),
            MaterialModel::Isotropic { e_star: 2e11 },
        ],
    ]
}

fn with_materials(p: &Particles, mats: &[MaterialModel]) -> Particles {
    let mut p = p.clone();
    if mats.len() == 2 {
        for (i, m) in p.material.iter_mut().enumerate() {
            *m = (i % 2) as u16;
        }
    }
    p
}

/// The steps after which the fallback changed its mind: (step, now looking up).
fn changes(w: &mut World, steps: u64) -> Vec<(u64, bool)> {
    let mut out = vec![];
    let mut looking_up = w.checkpoint().fallback.lookups_until.is_some();
    for _ in 0..steps {
        w.advance().unwrap();
        let now = w.checkpoint().fallback.lookups_until.is_some();
        if now != looking_up {
            out.push((w.step(), now));
            looking_up = now;
        }
    }
    out
}

#[test]
fn the_reuse_steps_aside_where_normals_keep_turning_and_only_there() {
    let table = zirconia();
    for mats in material_sets(&table) {
        // 1 m/s: a normal turns by about v Δt / d = 1.2e-4 rad per step, past θ = 1e-4.
        let (p, bx) = lattice(1.0, 0.98, true);
        let p = with_materials(&p, &mats);
        let mut w = world(&p, bx, &mats, 3e-4, dem_core::DEFAULT_REFRESH_ANGLE);
        let seen = changes(&mut w, 3 * LOOKUP_SPELL + 10);
        // Aside after the first step (the world's creation filled the entries), back after the
        // spell, aside again after one step of refilling and one of reuse, for twice as long.
        let s1 = seen[0].0;
        let s2 = s1 + LOOKUP_SPELL + 2;
        assert_eq!(
            seen[..4],
            [
                (s1, true),
                (s1 + LOOKUP_SPELL, false),
                (s2, true),
                (s2 + 2 * LOOKUP_SPELL, false)
            ],
            "{} materials: {seen:?}",
            mats.len()
        );
        assert_eq!(s1, 1, "{} materials", mats.len());

        // Barely pressed and at 1 mm/s, normals turn 1000 times slower; the reuse stays.
        let (p, bx) = lattice(1e-3, 0.9999, false);
        let p = with_materials(&p, &mats);
        let mut w = world(&p, bx, &mats, 3e-4, dem_core::DEFAULT_REFRESH_ANGLE);
        assert_eq!(changes(&mut w, 300), vec![], "{} materials", mats.len());
        // Most of the 612 lattice bonds still touch.
        assert!(
            w.contact_pairs() >= 400,
            "{} contact pairs",
            w.contact_pairs()
        );
    }
}

#[test]
fn looking_up_gives_the_forces_of_a_world_that_always_looks_up() {
    let table = zirconia();
    for mats in material_sets(&table) {
        let (p, bx) = lattice(1.0, 0.98, true);
        let p = with_materials(&p, &mats);
        let mut w = world(&p, bx, &mats, 3e-4, dem_core::DEFAULT_REFRESH_ANGLE);
        w.run(5).unwrap();
        let c = w.checkpoint();
        assert!(c.fallback.lookups_until.is_some() && c.moduli.is_empty());
        let mut always = world(&c.particles, bx, &mats, 3e-4, 0.0);
        w.run(10).unwrap();
        always.run(10).unwrap();
        assert_eq!(w.particles().position, always.particles().position);
        assert_eq!(w.force(), always.force());
    }
}

#[test]
fn trajectories_through_the_changes_ignore_threads_lists_and_restarts() {
    let table = zirconia();
    let steps = 2 * LOOKUP_SPELL + 20;
    for mats in material_sets(&table) {
        let (p, bx) = lattice(1.0, 0.98, true);
        let p = with_materials(&p, &mats);
        let run = |threads: usize, skin: f64, restart_at: Option<u64>| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let reuse = dem_core::DEFAULT_REFRESH_ANGLE;
                let mut w = world(&p, bx, &mats, skin, reuse);
                if let Some(k) = restart_at {
                    w.run(k).unwrap();
                    let bytes = w.checkpoint().to_bytes();
                    w = world(&p, bx, &mats, skin, reuse);
                    w.restore(Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
                }
                w.run(steps - restart_at.unwrap_or(0)).unwrap();
                (w.particles().position.clone(), w.list_builds())
            })
        };
        let reference = run(1, 1e-5, None);
        let wide = run(2, 4e-3, None);
        assert!(reference.1 > wide.1, "builds {} vs {}", reference.1, wide.1);
        assert!(reference.0 == wide.0, "threads or the list change it");
        // Restarts at each change of mode and the steps around it.
        let spell_end = 1 + LOOKUP_SPELL;
        for k in [
            1,
            2,
            spell_end - 1,
            spell_end,
            spell_end + 1,
            spell_end + 2,
            spell_end + 3,
        ] {
            assert!(
                reference.0 == run(1, 1e-5, Some(k)).0,
                "{} materials: a restart at step {k} changes the trajectory",
                mats.len()
            );
        }
    }
}
