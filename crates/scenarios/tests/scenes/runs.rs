//! Runs of the scene runner: the example scenes at a small size, restarts that reach the
//! uninterrupted run's final state byte for byte, `final.data` read back by the engine's LAMMPS
//! reader and by LAMMPS, the VTK files read back by an independent reader (Python's meshio),
//! signals, and a run that blows up.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const DEM: &str = env!("CARGO_BIN_EXE_dem");

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A fresh temporary directory for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aniso-dem-scenes-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dem(args: &[&str]) -> Output {
    Command::new(DEM).args(args).output().expect("runs dem")
}

fn ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The settle scene's data file, by absolute path (for scenes written into temporary
/// directories).
fn layer_data() -> String {
    scenes_dir().join("settle-layer.data").display().to_string()
}

/// A scene on the settle layer: contacts from the start, random orientations (so the modulus
/// reuse keeps entries a checkpoint must carry), outputs every 100 steps; `floor` adds keys to
/// the floor's `[[wall]]`.
fn layer_scene(dir: &Path, floor: &str) -> PathBuf {
    layer_scene_with(dir, floor, "")
}

/// [`layer_scene`] with `contact` added to `[contact]`.
fn layer_scene_with(dir: &Path, floor: &str, contact: &str) -> PathBuf {
    let text = format!(
        r#"
[particles]
data = "{}"
[box]
periodic = [true, true, false]
[[material]]
type = 1
name = "zirconia"
orientations = "random"
seed = 3
[contact]
gamma_n = 10.0
{contact}
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
{floor}
[run]
dt = 1e-6
steps = 400
[output]
every = 100
checkpoint_every = 200
"#,
        layer_data()
    );
    let path = dir.join("layer.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The pour's generated particles at step 0: the counts, diameters and density of each
/// `[[particles.type]]` (density from the material, zirconia's 5680 kg/m³), all inside the
/// insertion region, none overlapping another (checked over all pairs), moving at the scene's
/// initial velocity.
#[test]
fn generated_particles_have_each_types_sizes_and_no_overlaps() {
    let dir = tmp("generated");
    let out = dir.join("out");
    let scene = scenes_dir().join("pour.toml");
    ok(
        &dem(&[
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--steps",
            "0",
        ]),
        "pour, 0 steps",
    );
    let d =
        dem_core::lammps::parse(&std::fs::read_to_string(out.join("final.data")).unwrap()).unwrap();
    let types = &d.atom_type;
    let of = |t: u32| (0..types.len()).filter(move |&k| types[k] == t);
    assert_eq!((of(1).count(), of(2).count()), (300, 200));
    assert!(of(1).all(|k| d.diameter[k] == 0.01));
    assert!(of(2).all(|k| (0.006..=0.008).contains(&d.diameter[k])));
    assert!(d.density.iter().all(|&r| r == 5680.0));
    for k in 0..d.id.len() {
        let (x, r) = (d.position[k], 0.5 * d.diameter[k]);
        assert!(x.z - r >= 0.05 && x.z + r <= 0.4 && x.x - r >= 0.0 && x.x + r <= 0.08);
        assert_eq!(d.velocity[k], glam::DVec3::new(0.0, 0.0, -0.5));
        for j in 0..k {
            let gap = (x - d.position[j]).length() - r - 0.5 * d.diameter[j];
            assert!(gap >= 0.0, "atom ids {} and {} overlap", d.id[k], d.id[j]);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn example_scenes_run_at_a_small_size() {
    for (scene, steps) in [
        ("pour.toml", "300"),
        ("settle.toml", "200"),
        ("agitated.toml", "200"),
        ("vibrated.toml", "300"),
        ("frictional-pour.toml", "300"),
    ] {
        let out_dir = tmp(&format!("example-{scene}"));
        let path = scenes_dir().join(scene);
        let out = dem(&[
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--steps",
            steps,
        ]);
        ok(&out, scene);
        let s = summary(&out_dir);
        assert_eq!(s["complete"], true, "{scene}");
        assert_eq!(s["final_step"].as_u64().unwrap().to_string(), steps);
        for f in [
            "thermo.csv",
            "final.data",
            "final_orientations.txt",
            "particles.pvd",
        ] {
            assert!(out_dir.join(f).is_file(), "{scene}: no {f}");
        }
        let _ = std::fs::remove_dir_all(&out_dir);
    }
}

/// `velocity_jitter` adds uniform components in ±jitter to the data file's velocities: at step 0
/// (`--steps 0`), final.data's velocities differ from the input's by at most 0.3 m/s per
/// component, fill that range (extremes beyond ±0.29 m/s) and average near zero (440 × 3
/// draws: the mean's standard deviation is 0.3/√(3 · 1320) ≈ 0.005 m/s).
#[test]
fn velocity_jitter_adds_uniform_components_to_the_data_files_velocities() {
    let dir = tmp("jitter");
    let out = dir.join("out");
    let scene = scenes_dir().join("agitated.toml");
    ok(
        &dem(&[
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--steps",
            "0",
        ]),
        "agitated, 0 steps",
    );
    let read = |p: &Path| dem_core::lammps::parse(&std::fs::read_to_string(p).unwrap()).unwrap();
    let (a, b) = (
        read(Path::new(&layer_data())),
        read(&out.join("final.data")),
    );
    assert_eq!(a.id, b.id);
    assert_eq!(a.position, b.position);
    let dv: Vec<f64> = (0..a.id.len())
        .flat_map(|k| (b.velocity[k] - a.velocity[k]).to_array())
        .collect();
    let (lo, hi) = dv
        .iter()
        .fold((0.0_f64, 0.0_f64), |(l, h), &x| (l.min(x), h.max(x)));
    assert!(
        lo >= -0.3 && hi <= 0.3 && lo < -0.29 && hi > 0.29,
        "{lo} {hi}"
    );
    let mean = dv.iter().sum::<f64>() / dv.len() as f64;
    assert!(mean.abs() < 0.025, "mean {mean}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Run 2K steps; run K steps, then restart from checkpoint-K and run to 2K: the final files are
/// the same bytes (with a different thread count for the second run), and thermo.csv too. The
/// floor oscillates, so the restart must also put the moving wall where it was.
#[test]
fn a_restart_reaches_the_uninterrupted_final_state_byte_for_byte() {
    let dir = tmp("restart");
    // Frictionless, and with friction (the tangential histories in the checkpoint, zirconia's
    // tangential tensor, turning grains).
    for (tag, contact) in [("", ""), ("-friction", "friction = 0.5\ngamma_t = 1.0")] {
        let scene = layer_scene_with(
            &dir,
            "oscillate = { amplitude = [0.0, 0.0, 0.0002], frequency = 100.0 }",
            contact,
        );
        let (a, b) = (dir.join(format!("a{tag}")), dir.join(format!("b{tag}")));
        let sc = scene.to_str().unwrap();
        ok(
            &dem(&[
                sc,
                "--out",
                a.to_str().unwrap(),
                "--steps",
                "400",
                "--threads",
                "2",
            ]),
            "a",
        );
        ok(
            &dem(&[
                sc,
                "--out",
                b.to_str().unwrap(),
                "--steps",
                "200",
                "--threads",
                "1",
            ]),
            "b",
        );
        let ck = b.join("checkpoint-200.bin");
        assert!(ck.is_file());
        let first = std::fs::read(b.join("final.data")).unwrap();
        ok(
            &dem(&[
                sc,
                "--out",
                b.to_str().unwrap(),
                "--steps",
                "400",
                "--restart",
                ck.to_str().unwrap(),
            ]),
            "b restarted",
        );
        for f in [
            "final.data",
            "final_orientations.txt",
            "thermo.csv",
            "particles.pvd",
        ] {
            let (x, y) = (
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(b.join(f)).unwrap(),
            );
            assert!(x == y, "{f} differs after the restart{tag}");
        }
        // The run moved (the final state is not the state at the checkpoint).
        assert_ne!(first, std::fs::read(a.join("final.data")).unwrap());
        let s = summary(&b);
        assert_eq!(
            (s["start_step"].as_u64(), s["final_step"].as_u64()),
            (Some(200), Some(400))
        );
    }
    let ck = dir.join("b").join("checkpoint-200.bin");
    // Another scene (the pour's 500 particles) refuses the checkpoint.
    let other = scenes_dir().join("pour.toml");
    let c = dir.join("c");
    let r = dem(&[
        other.to_str().unwrap(),
        "--out",
        c.to_str().unwrap(),
        "--restart",
        ck.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.contains("the checkpoint was not written by a run of this scene")
            && stderr.contains("it has 440 particles, the scene 500"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `final.data` read by the engine's LAMMPS reader gives back, bit for bit, the positions and
/// velocities of the final checkpoint (matched as sets of bit patterns, so the check does not
/// rely on the writer's id mapping), and the ids, types, diameters and densities of the input.
#[test]
fn final_data_reads_back_bit_identically() {
    let dir = tmp("final-data");
    let scene = layer_scene(&dir, "");
    let out = dir.join("out");
    ok(
        &dem(&[
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--steps",
            "150",
        ]),
        "run",
    );
    let text = std::fs::read_to_string(out.join("final.data")).unwrap();
    let back = dem_core::lammps::parse(&text).expect("final.data parses");
    let input = dem_core::lammps::parse(&std::fs::read_to_string(layer_data()).unwrap()).unwrap();
    assert_eq!(back.id, input.id);
    assert_eq!(back.atom_type, input.atom_type);
    assert_eq!(back.diameter, input.diameter);
    assert_eq!(back.density, input.density);
    assert_eq!(
        (back.lo.x, back.hi.x, back.lo.y, back.hi.y),
        (input.lo.x, input.hi.x, input.lo.y, input.hi.y)
    );
    let ck =
        dem_core::Checkpoint::from_bytes(&std::fs::read(out.join("checkpoint-150.bin")).unwrap())
            .unwrap();
    let bits = |x: glam::DVec3, v: glam::DVec3| [x.x, x.y, x.z, v.x, v.y, v.z].map(f64::to_bits);
    let from_file: HashSet<_> = (0..back.id.len())
        .map(|k| bits(back.position[k], back.velocity[k]))
        .collect();
    let from_ck: HashSet<_> = (0..ck.particles.len())
        .map(|i| bits(ck.particles.position[i], ck.particles.velocity[i]))
        .collect();
    assert_eq!(from_file.len(), input.id.len());
    assert!(
        from_file == from_ck,
        "final.data differs from the checkpoint's state"
    );
    // The orientations side file: one unit quaternion per atom, the checkpoint's.
    let q: HashSet<_> = std::fs::read_to_string(out.join("final_orientations.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let t: Vec<f64> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            [t[0], t[1], t[2], t[3]].map(f64::to_bits)
        })
        .collect();
    let q_ck: HashSet<_> = ck
        .particles
        .orientation
        .iter()
        .map(|q| [q.w, q.x, q.y, q.z].map(f64::to_bits))
        .collect();
    assert!(q == q_ck);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The VTK files read by meshio (an independent reader): the last particle snapshot's points
/// are final.data's positions (by atom id, to full precision), its radii half the diameters;
/// the contact network has one line per pair in contact (thermo.csv's count) with positive
/// forces; each .pvd lists every snapshot, in time order, and each file it lists reads.
#[test]
fn vtk_files_read_back_with_meshio() {
    let python = std::env::var("ANISO_DEM_PYTHON").unwrap_or_else(|_| "python3".into());
    let required = std::env::var("ANISO_DEM_REQUIRE_MESHIO").is_ok_and(|v| v == "1");
    let probe = Command::new(&python)
        .args(["-c", "import meshio, numpy"])
        .output();
    if !probe.as_ref().is_ok_and(|o| o.status.success()) {
        let why = match probe {
            Ok(o) => String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("")
                .to_string(),
            Err(e) => e.to_string(),
        };
        assert!(
            !required,
            "ANISO_DEM_REQUIRE_MESHIO=1 but {python} cannot import meshio: {why}"
        );
        eprintln!("skipped: {python} cannot import meshio and numpy ({why}); set ANISO_DEM_PYTHON");
        return;
    }
    let dir = tmp("vtk");
    let scene = layer_scene(&dir, "");
    let out = dir.join("out");
    ok(
        &dem(&[
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--steps",
            "300",
        ]),
        "run",
    );
    let script = r#"
import json, sys, os, xml.etree.ElementTree as ET
import meshio
out = sys.argv[1]
res = {}
for series in ["particles", "contacts"]:
    root = ET.parse(os.path.join(out, series + ".pvd")).getroot()
    sets = root.find("Collection").findall("DataSet")
    res[series + "_times"] = [float(d.get("timestep")) for d in sets]
    files = [d.get("file") for d in sets]
    res[series + "_files"] = files
    meshes = [meshio.read(os.path.join(out, f)) for f in files]
    last = meshes[-1]
    if series == "particles":
        res["cell_types"] = [c.type for c in last.cells]
        res["vertices"] = int(sum(len(c.data) for c in last.cells))
        res["id"] = [int(i) for i in last.point_data["id"].reshape(-1)]
        res["points"] = [[repr(float(v)) for v in p] for p in last.points]
        res["radius"] = [repr(float(r)) for r in last.point_data["radius"].reshape(-1)]
        res["orientation_norms"] = [float(sum(x * x for x in q)) for q in last.point_data["orientation"]]
    else:
        res["line_types"] = [c.type for c in last.cells]
        res["lines"] = int(sum(len(c.data) for c in last.cells))
        res["forces"] = [float(f) for f in last.cell_data["force"][0].reshape(-1)]
print(json.dumps(res))
"#;
    let r = Command::new(&python)
        .args(["-c", script, out.to_str().unwrap()])
        .output()
        .unwrap();
    ok(&r, "the meshio reader");
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    // Snapshots at 0, 100, 200, 300.
    let times: Vec<f64> = v["particles_times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(times.len(), 4);
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    assert!((times[3] - 300.0 * 1e-6).abs() < 1e-12);
    assert_eq!(v["contacts_times"], v["particles_times"]);
    assert_eq!(v["cell_types"], serde_json::json!(["vertex"]));
    let data =
        dem_core::lammps::parse(&std::fs::read_to_string(out.join("final.data")).unwrap()).unwrap();
    let n = data.id.len();
    assert_eq!(v["vertices"].as_u64(), Some(n as u64));
    let ids = v["id"].as_array().unwrap();
    for (k, id) in ids.iter().enumerate() {
        let id = id.as_u64().unwrap();
        let m = data
            .id
            .iter()
            .position(|&i| i == id)
            .expect("an id of final.data");
        let p: Vec<f64> = v["points"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().parse().unwrap())
            .collect();
        assert_eq!(p, data.position[m].to_array().to_vec(), "atom id {id}");
        let r: f64 = v["radius"][k].as_str().unwrap().parse().unwrap();
        assert_eq!(2.0 * r, data.diameter[m]);
        let q = v["orientation_norms"][k].as_f64().unwrap();
        assert!((q - 1.0).abs() < 1e-12);
    }
    let thermo = std::fs::read_to_string(out.join("thermo.csv")).unwrap();
    let header: Vec<&str> = thermo.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = thermo.lines().last().unwrap().split(',').collect();
    let col = header.iter().position(|&h| h == "contact_pairs").unwrap();
    let pairs: u64 = last[col].parse().unwrap();
    assert!(pairs > 0);
    assert_eq!(v["lines"].as_u64(), Some(pairs));
    assert_eq!(v["line_types"], serde_json::json!(["line"]));
    assert!(v["forces"]
        .as_array()
        .unwrap()
        .iter()
        .all(|f| f.as_f64().unwrap() > 0.0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_explains_the_format_and_points_to_the_reference() {
    let out = dem(&["--help"]);
    ok(&out, "--help");
    let text = String::from_utf8_lossy(&out.stdout);
    for key in [
        "docs/scenes.md",
        "[particles]",
        "[[material]]",
        "orientations",
        "[[wall]]",
        "checkpoint_every",
        "friction",
        "--restart",
    ] {
        assert!(text.contains(key), "--help does not mention {key}:\n{text}");
    }
}

/// The largest step among a directory's `checkpoint-<step>.bin` files.
fn last_checkpoint(dir: &Path) -> Option<u64> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_prefix("checkpoint-")?
                .strip_suffix(".bin")?
                .parse()
                .ok()
        })
        .max()
}

/// SIGINT and SIGTERM stop a long run with a checkpoint of the current state and a non-zero
/// exit, keeping what was written (thermo.csv, summary.json with "complete": false); a restart
/// from that checkpoint reaches the state of a run that was never interrupted.
#[test]
fn a_signal_stops_the_run_with_a_checkpoint_that_restarts_exactly() {
    for signal in ["INT", "TERM"] {
        let dir = tmp(&format!("signal-{signal}"));
        let scene = layer_scene(&dir, "");
        let text = std::fs::read_to_string(&scene)
            .unwrap()
            .replace("steps = 400", "steps = 100000000");
        std::fs::write(&scene, text).unwrap();
        let out = dir.join("out");
        let child = Command::new(DEM)
            .args([scene.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until a few snapshots are written.
        let started = std::time::Instant::now();
        while std::fs::read_to_string(out.join("thermo.csv")).map_or(0, |t| t.lines().count()) < 4 {
            assert!(started.elapsed().as_secs() < 120, "no progress");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let thermo_before = std::fs::read_to_string(out.join("thermo.csv")).unwrap();
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let result = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "{signal}: exit 0");
        assert!(
            stderr.contains("interrupted by a signal at step"),
            "{signal}: {stderr}"
        );
        let s = last_checkpoint(&out).expect("a checkpoint");
        let summary = summary(&out);
        assert_eq!(summary["complete"], false);
        assert_eq!(summary["final_step"].as_u64(), Some(s));
        let thermo_after = std::fs::read_to_string(out.join("thermo.csv")).unwrap();
        assert!(
            thermo_after.starts_with(&thermo_before),
            "{signal}: thermo.csv lost rows"
        );
        // Restart to s + 50, against a fresh run to s + 50.
        let target = (s + 50).to_string();
        let ck = out.join(format!("checkpoint-{s}.bin"));
        let sc = scene.to_str().unwrap();
        ok(
            &dem(&[
                sc,
                "--out",
                out.to_str().unwrap(),
                "--steps",
                &target,
                "--restart",
                ck.to_str().unwrap(),
            ]),
            "restart",
        );
        let fresh = dir.join("fresh");
        ok(
            &dem(&[sc, "--out", fresh.to_str().unwrap(), "--steps", &target]),
            "fresh",
        );
        for f in ["final.data", "thermo.csv"] {
            assert!(
                std::fs::read(out.join(f)).unwrap() == std::fs::read(fresh.join(f)).unwrap(),
                "{signal}: {f} differs between the interrupted-and-restarted run and the fresh one"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Two spheres meeting at 10 m/s with an overlap limit of 1% of the radius: the run stops with
/// the engine's diagnostic naming an atom id of the scene, and the last good state (a step
/// before the failure) is in a checkpoint that reads back.
#[test]
fn a_run_that_blows_up_stops_with_the_diagnostic_and_the_last_good_state() {
    let dir = tmp("diverge");
    std::fs::write(
        dir.join("two.data"),
        "two spheres\n\n2 atoms\n1 atom types\n\n-0.1 0.1 xlo xhi\n-0.1 0.1 ylo yhi\n-0.1 0.1 zlo zhi\n\n\
         Atoms # sphere\n\n11 1 0.01 7850 -0.00501 0 0\n12 1 0.01 7850 0.00501 0 0\n\n\
         Velocities\n\n11 5 0 0\n12 -5 0 0\n",
    )
    .unwrap();
    let scene = dir.join("two.toml");
    std::fs::write(
        &scene,
        "[particles]\ndata = \"two.data\"\n[[material]]\ntype = 1\nname = \"steel\"\n\
         [contact]\nmax_overlap_fraction = 0.01\n[run]\ndt = \"auto\"\nsteps = 100000\n\
         gravity = [0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let r = dem(&[scene.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "{stderr}");
    assert!(stderr.contains("run stopped at step"), "{stderr}");
    assert!(
        stderr.contains("atom id 11") || stderr.contains("atom id 12"),
        "{stderr}"
    );
    assert!(stderr.contains("exceeds 0.01 of the radius"), "{stderr}");
    let failed: u64 = stderr
        .split("run stopped at step ")
        .nth(1)
        .and_then(|t| t.split(':').next())
        .and_then(|t| t.parse().ok())
        .expect("the failed step");
    let good = last_checkpoint(&out).expect("a checkpoint of the last good state");
    assert!(
        good < failed && stderr.contains(&format!("checkpoint-{good}.bin")),
        "{stderr}"
    );
    let c = dem_core::Checkpoint::from_bytes(
        &std::fs::read(out.join(format!("checkpoint-{good}.bin"))).unwrap(),
    )
    .unwrap();
    assert_eq!(c.step, good);
    assert_eq!(summary(&out)["complete"], false);
    let _ = std::fs::remove_dir_all(&dir);
}

/// LAMMPS's own `read_data` (atom_style sphere, units si) accepts final.data and keeps every
/// atom: its `write_data` of what it read gives back the ids, types, diameters, densities and
/// positions (to its printing precision, 1e-15 relative). Skipped, saying so, without `lmp`
/// (`ANISO_DEM_LMP` names another executable).
#[test]
fn final_data_is_read_by_lammps() {
    let lmp = std::env::var("ANISO_DEM_LMP").unwrap_or_else(|_| "lmp".into());
    if Command::new(&lmp).arg("-h").output().is_err() {
        eprintln!("skipped: no LAMMPS executable {lmp:?} (set ANISO_DEM_LMP)");
        return;
    }
    let dir = tmp("lammps");
    let scene = layer_scene(&dir, "");
    let out = dir.join("out");
    ok(
        &dem(&[
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--steps",
            "100",
        ]),
        "run",
    );
    let written = dir.join("lammps.data");
    let input = dir.join("in.readback");
    std::fs::write(
        &input,
        format!(
            "units si\natom_style sphere\nboundary p p f\nread_data {}\nwrite_data {}\n",
            out.join("final.data").display(),
            written.display()
        ),
    )
    .unwrap();
    let r = Command::new(&lmp)
        .args([
            "-in",
            input.to_str().unwrap(),
            "-log",
            "none",
            "-screen",
            "none",
        ])
        .output()
        .unwrap();
    ok(&r, "lmp read_data");
    let read = |p: &Path| dem_core::lammps::parse(&std::fs::read_to_string(p).unwrap()).unwrap();
    let (ours, theirs) = (read(&out.join("final.data")), read(&written));
    assert_eq!(ours.id, theirs.id);
    assert_eq!(ours.atom_type, theirs.atom_type);
    assert_eq!(ours.diameter, theirs.diameter);
    assert_eq!(ours.density, theirs.density);
    for k in 0..ours.id.len() {
        let d = (ours.position[k] - theirs.position[k]).abs().max_element();
        assert!(d <= 1e-15 * 0.3, "atom id {}: {d:e} m", ours.id[k]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same for a scene large enough for the engine's spinning team (2,700 spheres, two threads):
/// a touching lattice with random velocities, so contacts open and close; run 300 steps, or 150,
/// a restart and 150 more.
#[test]
fn a_restart_of_a_team_sized_scene_is_exact() {
    let dir = tmp("restart-team");
    let scene = dir.join("lattice.toml");
    std::fs::write(
        &scene,
        "[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.15, 0.15, 0.2]\nperiodic = [true, true, false]\n\
         [particles]\ngenerate = \"lattice\"\nspacing = 1.0\nvelocity_jitter = 0.1\n\
         [[particles.type]]\ntype = 1\ncount = 2700\ndiameter = 0.01\n\
         [[material]]\ntype = 1\nname = \"zirconia\"\norientations = \"random\"\n\
         [contact]\ngamma_n = 10.0\n[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\
         [run]\ndt = \"auto\"\nsteps = 300\n[output]\nvtk = false\n",
    )
    .unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let sc = scene.to_str().unwrap();
    let two = ["--threads", "2"];
    ok(
        &dem(&[&[sc, "--out", a.to_str().unwrap()], &two[..]].concat()),
        "a",
    );
    ok(
        &dem(&[
            &[sc, "--out", b.to_str().unwrap(), "--steps", "150"],
            &two[..],
        ]
        .concat()),
        "b",
    );
    let ck = b.join("checkpoint-150.bin");
    let restart = [
        sc,
        "--out",
        b.to_str().unwrap(),
        "--restart",
        ck.to_str().unwrap(),
    ];
    ok(&dem(&[&restart[..], &two[..]].concat()), "b restarted");
    assert!(summary(&a)["contact_pairs"].as_u64().unwrap() > 0);
    for f in ["final.data", "thermo.csv"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs after the restart");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
