//! Pair style `aniso/hertz` in LAMMPS against the Rust API: two spheres (zirconia, or zirconia
//! and quartz) in random orientations, overlaps and velocities (`lammps/tests/in.two_spheres`), one step-0 force evaluation each;
//! the force LAMMPS dumps must equal the Rust API's (eq 40, 62, 41 and dem-core's damping
//! f = max(0, f_e + γ_n δ̇)) to 1e-12 relative, on one MPI rank (newton pair on and off) and on
//! two ranks with each atom owned by a different rank.
//!
//! Runs only when the plugin was built: set `ANISO_DEM_LAMMPS_PLUGIN` to a file holding the JSON
//! that `cargo xtask lammps-plugin` prints, e.g.
//!
//!     cargo xtask lammps-plugin > target/lammps/plugin.json
//!     ANISO_DEM_LAMMPS_PLUGIN=$PWD/target/lammps/plugin.json cargo test -p contact-ffi --test lammps
//!
//! Otherwise it prints why it skipped and passes.

use std::path::{Path, PathBuf};

use contact_table::law::{composite_modulus_of_orientations, sphere_force};
use contact_table::random::XorShift64;
use contact_table::{Law, Material, ModulusTable, TableStore};
use glam::{DQuat, DVec3};

mod lammps_support;
use lammps_support::{setup, Setup};

const RADIUS: f64 = 1e-3;

fn input() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.two_spheres")
}

fn builtin(name: &str) -> ModulusTable {
    TableStore::new()
        .load_existing(&Material::builtin(name).unwrap(), Law::Truncated)
        .unwrap()
        .0
}

fn zirconia() -> ModulusTable {
    builtin("zirconia")
}

/// One case: LAMMPS's `-var` settings.
struct Case {
    vars: Vec<(String, String)>,
}

fn random_case(rng: &mut XorShift64, newton: bool) -> Case {
    let mut vars = Vec::new();
    let mut set = |k: &str, v: f64| vars.push((k.to_string(), format!("{v:.17e}")));
    // atom 2's direction from atom 1 with n_x ≥ 0.6, so that atom 2 is at x > 0 (the
    // two-rank split) for overlaps up to 1 % of the radius
    let n = loop {
        let n = DVec3::new(rng.uniform(), rng.symmetric(), rng.symmetric());
        if n.length() > 1e-3 && n.normalize().x >= 0.6 {
            break n.normalize();
        }
    };
    let overlap = 0.01 * RADIUS * (0.05 + 0.95 * rng.uniform());
    let d = n * (2.0 * RADIUS - overlap);
    set("dx", d.x);
    set("dy", d.y);
    set("dz", d.z);
    for (k, body) in [(1, "1"), (2, "2")] {
        let q = rng.uniform_quaternion();
        let axis = DVec3::new(q.x, q.y, q.z).normalize();
        let degrees = 2.0 * q.w.clamp(-1.0, 1.0).acos().to_degrees();
        set(&format!("a{body}x"), axis.x);
        set(&format!("a{body}y"), axis.y);
        set(&format!("a{body}z"), axis.z);
        set(&format!("t{k}"), degrees);
        for c in ["x", "y", "z"] {
            set(&format!("v{body}{c}"), 0.5 * rng.symmetric());
        }
    }
    set("gamma", 2.0 * rng.uniform());
    vars.push(("newton".into(), if newton { "on" } else { "off" }.into()));
    Case { vars }
}

/// One atom of the dump: id, x, v, radius, quaternion (w, x, y, z), f.
#[derive(Clone)]
struct Atom {
    x: DVec3,
    v: DVec3,
    radius: f64,
    q: DQuat,
    f: DVec3,
}

fn run(s: &Setup, case: &Case, ranks: usize, dir: &Path, tag: &str) -> (Atom, Atom, f64) {
    run_input(s, &input(), case, ranks, dir, tag)
}

/// Runs `input` with the case's variables and `plugin` and `dump` set; returns the two dumped
/// atoms and γ_n.
fn run_input(
    s: &Setup,
    input: &Path,
    case: &Case,
    ranks: usize,
    dir: &Path,
    tag: &str,
) -> (Atom, Atom, f64) {
    let dump = dir.join(format!("{tag}.dump"));
    let mut vars: Vec<(&str, String)> = vec![("dump", dump.display().to_string())];
    vars.extend(case.vars.iter().map(|(k, v)| (k.as_str(), v.clone())));
    s.run(input, ranks, dir, &vars, tag);
    let gamma = case
        .vars
        .iter()
        .find(|(k, _)| k == "gamma")
        .map_or(f64::NAN, |(_, v)| v.parse().unwrap());
    let (a1, a2) = read_dump(&dump, tag);
    (a1, a2, gamma)
}

/// The two atoms of a dump of `id x y z vx vy vz radius quatw quati quatj quatk fx fy fz`.
fn read_dump(dump: &Path, tag: &str) -> (Atom, Atom) {
    let (mut atoms, text) = read_atoms(dump, tag);
    assert_eq!(atoms.len(), 2, "{tag}: dump {text}");
    let a2 = atoms.pop().unwrap().1;
    let a1 = atoms.pop().unwrap().1;
    (a1, a2)
}

/// Every atom of a dump as [`read_dump`] reads it, by increasing id, and the dump's text.
fn read_atoms(dump: &Path, tag: &str) -> (Vec<(u32, Atom)>, String) {
    let text = std::fs::read_to_string(dump).unwrap();
    let mut atoms: Vec<(u32, Atom)> = text
        .lines()
        .skip_while(|l| !l.starts_with("ITEM: ATOMS"))
        .skip(1)
        .map(|l| {
            let w: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            assert_eq!(w.len(), 15, "{tag}: dump line {l:?}");
            let v3 = |k: usize| DVec3::new(w[k], w[k + 1], w[k + 2]);
            let atom = Atom {
                x: v3(1),
                v: v3(4),
                radius: w[7],
                q: DQuat::from_xyzw(w[9], w[10], w[11], w[8]),
                f: v3(12),
            };
            (w[0] as u32, atom)
        })
        .collect();
    atoms.sort_by_key(|a| a.0);
    (atoms, text)
}

/// The force on atom 1 by the Rust API, from the values LAMMPS holds.
fn rust_force(t1: &ModulusTable, t2: &ModulusTable, a1: &Atom, a2: &Atom, gamma: f64) -> DVec3 {
    let del = a1.x - a2.x;
    let r = del.length();
    let n = -del * (1.0 / r);
    let e = composite_modulus_of_orientations(t1, a1.q, Some((t2, a2.q)), n).unwrap();
    let r_eff = a1.radius * a2.radius / (a1.radius + a2.radius);
    let (fe, _) = sphere_force(e, r_eff, a1.radius + a2.radius - r);
    let delta_dot = (a1.v - a2.v).dot(n);
    let f = (fe + gamma * delta_dot).max(0.0);
    del * (f / r)
}

#[test]
fn two_spheres_match_the_rust_api() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (zr, qz) = (zirconia(), builtin("quartz"));
    let mut rng = XorShift64::new(21);
    let mut worst = 0.0f64;
    let mut runs = 0;
    for k in 0..50 {
        let newton = k % 2 == 0;
        // every fifth case also on two ranks, atom 1 on rank 0 and atom 2 on rank 1
        let ranks: &[usize] = if k % 5 == 0 { &[1, 2] } else { &[1] };
        let mut case = random_case(&mut rng, newton);
        // every third case a zirconia sphere against a quartz one (pair_coeff 1 2 with two
        // materials)
        let mixed = k % 3 == 1;
        if mixed {
            case.vars.push(("material2".into(), "quartz".into()));
        }
        let t2 = if mixed { &qz } else { &zr };
        for &np in ranks {
            let tag = format!("case{k}-np{np}");
            let (a1, a2, gamma) = run(&s, &case, np, &dir, &tag);
            let want = rust_force(&zr, t2, &a1, &a2, gamma);
            assert!(want.length() > 0.0, "{tag}: no force");
            for (got, want) in [(a1.f, want), (a2.f, -want)] {
                let rel = (got - want).abs().max_element() / want.length();
                worst = worst.max(rel);
                assert!(
                    rel <= 1e-12,
                    "{tag} (newton {newton}): LAMMPS force {got} against Rust {want}: {rel:e} \
                     relative"
                );
            }
            runs += 1;
        }
    }
    eprintln!("{runs} LAMMPS runs, worst relative difference {worst:e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// LAMMPS's quaternions rotate body axes to space axes, as the C ABI's do
/// (`lammps/tests/in.spin`): a quarter turn about z set by `set atom 1 quat 0 0 1 90`, then
/// 0.5 rad more about +z by `fix nve/bpm/sphere` at ω_z = 1000 rad/s for 0.5 ms, ends at the
/// rotation by 45° + 0.25 rad about +z (half angles), to the integrator's error (about 1e-8).
/// With the opposite convention the spin would turn it back towards (1, 0, 0, 0).
#[test]
fn lammps_quaternions_rotate_body_to_space() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-spin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dump = dir.join("spin.dump");
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.spin");
    s.run(
        &input,
        1,
        &dir,
        &[("dump", dump.display().to_string())],
        "spin",
    );
    let text = std::fs::read_to_string(&dump).unwrap();
    let frames: Vec<Vec<f64>> = text
        .lines()
        .zip(text.lines().skip(1))
        .filter(|(head, _)| head.starts_with("ITEM: ATOMS"))
        .map(|(_, l)| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    assert_eq!(frames.len(), 2, "two frames expected in {text}");
    let half = |a: f64| [a.cos(), 0.0, 0.0, a.sin()];
    let expect = [
        half(std::f64::consts::FRAC_PI_4),
        half(std::f64::consts::FRAC_PI_4 + 0.25),
    ];
    for ((frame, want), tol) in frames.iter().zip(expect).zip([1e-15, 1e-6]) {
        let got = &frame[1..5];
        let err = got
            .iter()
            .zip(want)
            .map(|(g, w)| (g - w).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= tol,
            "quaternion {got:?}, expected {want:?} (error {err:e})"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Pair style settings (two materials and γ_n) and orientations survive a restart file: the forces after `read_restart`
/// (`lammps/tests/in.read_restart`) equal those before to the bit, on 1 and 2 ranks.
#[test]
fn restart_gives_the_same_forces() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-restart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = XorShift64::new(2121);
    for np in [1, 2] {
        let tag = format!("restart-np{np}");
        let restart = dir.join(format!("{tag}.restart"));
        let mut case = random_case(&mut rng, np == 1);
        case.vars.push(("material2".into(), "quartz".into()));
        case.vars
            .push(("restart".into(), restart.display().to_string()));
        let (b1, b2, _) = run(&s, &case, np, &dir, &tag);
        let dump = dir.join(format!("{tag}-read.dump"));
        let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.read_restart");
        let vars = [
            ("restart", restart.display().to_string()),
            ("dump", dump.display().to_string()),
        ];
        s.run(&input, np, &dir, &vars, &tag);
        let (a1, a2) = read_dump(&dump, &tag);
        for (before, after) in [(&b1, &a1), (&b2, &a2)] {
            assert_eq!(before.q, after.q, "{tag}: quaternion");
            assert_eq!(before.f, after.f, "{tag}: force");
            assert!(after.f.length() > 0.0, "{tag}: no force");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Fix aniso/hertz/wall against the Rust API (eq 40 with a rigid body 2, eq 41 with R* = R,
/// damping on v·n): atom 1 on the floor, atom 2 under the ceiling (`lammps/tests/in.wall`),
/// random orientations, overlaps, velocities and γ_n, on 1 rank and (every third case) on 2
/// with one atom per rank; the dumped forces and the fix's wall forces must equal the Rust
/// API's to 1e-12 relative.
#[test]
fn walls_match_the_rust_api() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-wall-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.wall");
    let t = zirconia();
    let mut rng = XorShift64::new(4242);
    let (lo, hi) = (-0.003, 0.003);
    let mut worst = 0.0f64;
    for k in 0..12 {
        let mut vars = Vec::new();
        let mut set = |key: &str, v: f64| vars.push((key.to_string(), format!("{v:.17e}")));
        for body in ["1", "2"] {
            let q = rng.uniform_quaternion();
            let axis = DVec3::new(q.x, q.y, q.z).normalize();
            set(&format!("a{body}x"), axis.x);
            set(&format!("a{body}y"), axis.y);
            set(&format!("a{body}z"), axis.z);
            set(
                &format!("t{body}"),
                2.0 * q.w.clamp(-1.0, 1.0).acos().to_degrees(),
            );
            set(
                &format!("d{body}"),
                0.01 * RADIUS * (0.05 + 0.95 * rng.uniform()),
            );
            set(&format!("v{body}z"), 0.5 * rng.symmetric());
        }
        set("gamma", 2.0 * rng.uniform());
        let walls = dir.join(format!("walls{k}.txt"));
        vars.push(("walls".into(), walls.display().to_string()));
        let case = Case { vars };
        let ranks: &[usize] = if k % 3 == 0 { &[1, 2] } else { &[1] };
        for &np in ranks {
            let tag = format!("wall{k}-np{np}");
            let (a1, a2, gamma) = run_input(&s, &input, &case, np, &dir, &tag);
            let on_wall = |a: &Atom, gap: f64, n: DVec3| -> f64 {
                let e = composite_modulus_of_orientations(&t, a.q, None, n).unwrap();
                let (fe, _) = sphere_force(e, a.radius, a.radius - gap);
                (fe + gamma * a.v.dot(n)).max(0.0)
            };
            let f1 = on_wall(&a1, a1.x.z - lo, DVec3::NEG_Z);
            let f2 = on_wall(&a2, hi - a2.x.z, DVec3::Z);
            let text = std::fs::read_to_string(&walls).unwrap();
            let w: Vec<f64> = text
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            for (what, got, want) in [
                ("atom 1 fz", a1.f.z, f1),
                ("atom 2 fz", a2.f.z, -f2),
                ("floor force", w[0], f1),
                ("ceiling force", w[1], -f2),
            ] {
                assert!(want.abs() > 0.0, "{tag}: {what}: no force");
                let rel = (got - want).abs() / want.abs();
                worst = worst.max(rel);
                assert!(
                    rel <= 1e-12,
                    "{tag}: {what}: LAMMPS {got}, Rust {want}: {rel:e}"
                );
            }
            assert_eq!(
                (a1.f.x, a1.f.y, a2.f.x, a2.f.y),
                (0.0, 0.0, 0.0, 0.0),
                "{tag}"
            );
        }
    }
    eprintln!("walls: worst relative difference {worst:e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A loose random packing (`lammps/tests/in.packing`: about 100 zirconia spheres, periodic in x
/// and y, random orientations and velocities, γ_n = 0.5): each atom's step-0 force in LAMMPS
/// equals the sum of the Rust API's pair forces (periodic images as LAMMPS's ghosts, x + L) to
/// 1e-12 of the atom's largest contact force, on 1 and 2 ranks, newton pair on and off. (Not
/// to the bit: the summation order and which side of a periodic pair is the ghost differ.)
#[test]
fn packing_forces_match_the_rust_api() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-pack-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.packing");
    let t = zirconia();
    let gamma = 0.5;
    let length = 0.01; // the box's x and y periods (m), as in.packing
    for (np, newton) in [(1, true), (1, false), (2, true), (2, false)] {
        let tag = format!("packing-np{np}-newton{newton}");
        let case = Case {
            vars: vec![
                ("gamma".into(), format!("{gamma}")),
                ("newton".into(), if newton { "on" } else { "off" }.into()),
            ],
        };
        let dump = dir.join(format!("{tag}.dump"));
        let mut vars: Vec<(&str, String)> = vec![("dump", dump.display().to_string())];
        vars.extend(case.vars.iter().map(|(k, v)| (k.as_str(), v.clone())));
        s.run(&input, np, &dir, &vars, &tag);
        let (atoms, _) = read_atoms(&dump, &tag);
        let atoms: Vec<Atom> = atoms.into_iter().map(|(_, a)| a).collect();
        let mut sum = vec![DVec3::ZERO; atoms.len()];
        let mut largest = vec![0.0f64; atoms.len()];
        let mut contacts = 0;
        for i in 0..atoms.len() {
            for j in i + 1..atoms.len() {
                for sx in [-1.0, 0.0, 1.0] {
                    for sy in [-1.0, 0.0, 1.0] {
                        let mut image = atoms[j].clone();
                        if sx != 0.0 {
                            image.x.x += sx * length;
                        }
                        if sy != 0.0 {
                            image.x.y += sy * length;
                        }
                        let rsum = atoms[i].radius + image.radius;
                        if (atoms[i].x - image.x).length_squared() >= rsum * rsum {
                            continue;
                        }
                        let f = rust_force(&t, &t, &atoms[i], &image, gamma);
                        sum[i] += f;
                        sum[j] -= f;
                        largest[i] = largest[i].max(f.length());
                        largest[j] = largest[j].max(f.length());
                        contacts += 1;
                    }
                }
            }
        }
        assert!(contacts >= 20, "{tag}: only {contacts} contacts");
        let mut worst = 0.0f64;
        for (k, a) in atoms.iter().enumerate() {
            if largest[k] == 0.0 {
                assert_eq!(
                    a.f,
                    DVec3::ZERO,
                    "{tag}: atom {k} has a force but no contact"
                );
                continue;
            }
            let rel = (a.f - sum[k]).abs().max_element() / largest[k];
            worst = worst.max(rel);
            assert!(
                rel <= 1e-12,
                "{tag}: atom index {k}: LAMMPS {} against Rust {}: {rel:e}",
                a.f,
                sum[k]
            );
        }
        eprintln!(
            "{tag}: {} atoms, {contacts} contacts, worst {worst:e}",
            atoms.len()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
