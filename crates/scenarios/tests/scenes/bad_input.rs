//! Bad scenes are refused before any step runs, with a message naming the key, the file's line
//! or the atom id: one case per class of mistake, each checked to write no thermo.csv.

use std::path::{Path, PathBuf};
use std::process::Command;

const DEM: &str = env!("CARGO_BIN_EXE_dem");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "aniso-dem-scene-errors-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A data file of steel spheres of diameter 0.01 m in the box [0, 0.1] × [0, 0.1] × [0, 0.3],
/// from `atoms` lines `id type diameter density x y z`.
fn data_file(count: usize, atoms: &[&str]) -> String {
    format!(
        "test data\n\n{count} atoms\n2 atom types\n\n0 0.1 xlo xhi\n0 0.1 ylo yhi\n0 0.3 zlo zhi\n\nAtoms # sphere\n\n{}\n",
        atoms.join("\n")
    )
}

const GOOD_ATOMS: [&str; 2] = [
    "1 1 0.01 7850 0.05 0.05 0.005",
    "2 1 0.01 7850 0.05 0.05 0.02",
];

/// A scene on `pack.data` (written beside it): steel on a rigid floor.
fn scene(particles: &str, run: &str, extra: &str) -> String {
    format!(
        "[particles]\n{particles}\n\n[[material]]\ntype = 1\nname = \"steel\"\n\n[contact]\ngamma_n = 1.0\n\n\
         [[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\n[run]\n{run}\n\n{extra}\n"
    )
}

const DATA: &str = "data = \"pack.data\"";
const RUN: &str = "dt = 1e-7\nsteps = 10";

/// Runs the scene `text` with `data` as pack.data; expects a failure whose message holds every
/// one of `expect`, no thermo.csv, and no output directory.
fn refused(name: &str, text: &str, data: &str, expect: &[&str]) {
    let dir = tmp(name);
    std::fs::write(dir.join("pack.data"), data).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    let out_dir = dir.join("out");
    let out = Command::new(DEM)
        .arg(&path)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{name}: accepted:\n{text}");
    assert!(stderr.starts_with("error: "), "{name}: {stderr}");
    for e in expect {
        assert!(
            stderr.contains(e),
            "{name}: the message lacks {e:?}:\n{stderr}"
        );
    }
    assert!(!out_dir.join("thermo.csv").exists(), "{name}: a step ran");
    assert!(
        !out_dir.exists(),
        "{name}: --out was created for a refused scene"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_good_scene_of_these_cases_runs() {
    let dir = tmp("good");
    std::fs::write(dir.join("pack.data"), data_file(2, &GOOD_ATOMS)).unwrap();
    std::fs::write(dir.join("scene.toml"), scene(DATA, RUN, "")).unwrap();
    let out = Command::new(DEM)
        .arg(dir.join("scene.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("out/thermo.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scene_file_mistakes_name_the_key() {
    let good = data_file(2, &GOOD_ATOMS);
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown key",
            scene(DATA, RUN, "").replace("gamma_n", "gama_n"),
            vec!["gama_n", "unknown field", "line 9"],
        ),
        (
            "unknown table",
            scene(DATA, RUN, "[ouput]\nevery = 1"),
            vec!["ouput", "unknown field"],
        ),
        (
            "negative friction",
            scene(DATA, RUN, "").replace("gamma_n = 1.0", "gamma_n = 1.0\nfriction = -0.5"),
            vec!["[contact] friction = -0.5", "non-negative"],
        ),
        (
            "tangential damping without friction",
            scene(DATA, RUN, "").replace("gamma_n = 1.0", "gamma_n = 1.0\ngamma_t = 2.0"),
            vec!["[contact] gamma_t = 2", "without friction"],
        ),
        (
            "rolling resistance without friction",
            scene(DATA, RUN, "").replace("gamma_n = 1.0", "gamma_n = 1.0\nrolling = 0.1"),
            vec!["[contact] rolling = 0.1", "without friction"],
        ),
        (
            "negative rolling resistance",
            scene(DATA, RUN, "").replace("gamma_n = 1.0", "gamma_n = 1.0\nfriction = 0.5\nrolling = -0.1"),
            vec!["[contact] rolling = -0.1", "non-negative"],
        ),
        (
            "tangential law without friction",
            scene(DATA, RUN, "").replace("gamma_n = 1.0", "gamma_n = 1.0\ntangential = \"mindlin\""),
            vec!["[contact] tangential = Mindlin", "without friction"],
        ),
        (
            "unknown tangential law",
            scene(DATA, RUN, "").replace(
                "gamma_n = 1.0",
                "gamma_n = 1.0\nfriction = 0.5\ntangential = \"mindlyn\"",
            ),
            vec!["mindlyn", "anisotropic", "mindlin"],
        ),
        (
            "wrong type",
            scene(DATA, "dt = 1e-7\nsteps = \"ten\"", ""),
            vec!["steps", "invalid type", "line"],
        ),
        (
            "unknown material",
            scene(DATA, RUN, "").replace("\"steel\"", "\"unobtainium\""),
            vec!["[[material]] type = 1", "unobtainium"],
        ),
        (
            "unknown orientations",
            scene(DATA, RUN, "").replace(
                "name = \"steel\"",
                "name = \"steel\"\norientations = \"randum\"",
            ),
            vec![
                "[[material]] type = 1: orientations",
                "randum",
                "\"random\"",
            ],
        ),
        (
            "time step above the estimate",
            scene(DATA, "dt = 1e-3\nsteps = 10", ""),
            vec![
                "[run] dt = 1e-3 s exceeds",
                "set [run] dt below it or dt = \"auto\"",
            ],
        ),
        (
            "time step word",
            scene(DATA, "dt = \"fast\"\nsteps = 10", ""),
            vec!["[run] dt = \"fast\""],
        ),
        (
            "wall moving two ways",
            scene(DATA, RUN, "").replace(
                "normal = [0.0, 0.0, 1.0]",
                "normal = [0.0, 0.0, 1.0]\nvelocity = [0.0, 0.0, 0.1]\n\
                 oscillate = { amplitude = [0.0, 0.0, 0.001], frequency = 10.0 }",
            ),
            vec!["[[wall]] 1: give velocity or oscillate, not both"],
        ),
        (
            "oscillation key misspelt",
            scene(DATA, RUN, "").replace(
                "normal = [0.0, 0.0, 1.0]",
                "normal = [0.0, 0.0, 1.0]\noscillate = { amplitude = [0.0, 0.0, 0.001], freq = 10.0 }",
            ),
            vec!["freq", "unknown field"],
        ),
        (
            "missing data file",
            scene("data = \"nope.data\"", RUN, ""),
            vec!["[particles] data = \"nope.data\"", "cannot read"],
        ),
        (
            "neither data nor generator",
            scene("seed = 3", RUN, ""),
            vec!["[particles]", "generate"],
        ),
        (
            "generated zero diameter",
            scene(
                "generate = \"lattice\"\n[[particles.type]]\ntype = 1\ncount = 4\ndiameter = 0.0",
                RUN,
                "[box]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.1, 0.1]",
            ),
            vec!["[[particles.type]] type = 1", "diameter"],
        ),
        (
            "generator without a box",
            scene(
                "generate = \"random\"\n[[particles.type]]\ntype = 1\ncount = 4\ndiameter = 0.01",
                RUN,
                "",
            ),
            vec!["[box] lo and hi are required"],
        ),
    ];
    for (name, text, expect) in cases {
        refused(name, &text, &good, &expect);
    }
}

#[test]
fn data_file_mistakes_name_the_line_or_the_atom_id() {
    let s = scene(DATA, RUN, "");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "wrong counts",
            data_file(3, &GOOD_ATOMS),
            vec!["announces 3 atoms", "pack.data"],
        ),
        (
            "NaN coordinate",
            data_file(2, &[GOOD_ATOMS[0], "2 1 0.01 7850 0.05 nan 0.02"]),
            vec!["line 13", "atom id 2", "not finite"],
        ),
        (
            "zero diameter",
            data_file(2, &[GOOD_ATOMS[0], "2 1 0 7850 0.05 0.05 0.02"]),
            vec!["line 13", "atom id 2", "diameter 0"],
        ),
        (
            "outside the box",
            data_file(2, &[GOOD_ATOMS[0], "2 1 0.01 7850 0.05 0.05 0.5"]),
            vec!["atom id 2", "outside the box"],
        ),
        (
            "overlapping",
            data_file(2, &[GOOD_ATOMS[0], "7 1 0.01 7850 0.05 0.05 0.01"]),
            vec![
                "atom ids 1 and 7",
                "overlap by",
                "[contact] max_overlap_fraction = 0.2",
            ],
        ),
        (
            "behind a wall",
            data_file(2, &[GOOD_ATOMS[0], "9 1 0.01 7850 0.05 0.05 -0.001"])
                .replace("0 0.3 zlo", "-0.1 0.3 zlo"),
            vec!["atom id 9", "behind [[wall]] 1"],
        ),
        (
            "type without a material",
            data_file(2, &[GOOD_ATOMS[0], "5 2 0.01 7850 0.05 0.05 0.02"]),
            vec!["atom id 5", "atom type 2", "[[material]]"],
        ),
    ];
    for (name, data, expect) in cases {
        refused(name, &s, &data, &expect);
    }
    // A box periodic in x narrower than twice the interaction range (0.02 m < 2 × 0.011 m).
    refused(
        "periodic box too narrow",
        &scene(DATA, RUN, "[box]\nperiodic = [true, false, false]"),
        &data_file(2, &GOOD_ATOMS).replace("0 0.1 xlo xhi", "0.04 0.06 xlo xhi"),
        &[
            "[box] periodic = [true, false, false]",
            "along x",
            "interaction range",
        ],
    );
}

/// The output directory is checked before the scene is built.
#[test]
fn an_unwritable_output_directory_is_named() {
    if !Path::new("/proc").is_dir() {
        return;
    }
    let dir = tmp("proc");
    std::fs::write(dir.join("pack.data"), data_file(2, &GOOD_ATOMS)).unwrap();
    std::fs::write(dir.join("scene.toml"), scene(DATA, RUN, "")).unwrap();
    let out = Command::new(DEM)
        .arg(dir.join("scene.toml"))
        .args(["--out", "/proc"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("output directory /proc: cannot write into it"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
