//! The pyramid of §6.2 written as a scene (`scenes/pyramid.toml`, arrangement (d) of Fig 11)
//! gives the floor reactions of the pyramid module (`scenarios::pyramid::run`, which the
//! `pyramid` binary runs), and its committed inputs are the module's sites and orientations.
//!
//! `ANISO_DEM_BLESS=1 cargo test -p scenarios --test scenes pyramid` rewrites the inputs
//! (`pyramid.data`, `pyramid-d-orientations.txt`) from the module.

use std::path::{Path, PathBuf};
use std::process::Command;

use scenarios::pyramid::{self, Arrangement, PyramidConfig};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// The module's pyramid and arrangement (d): data file and orientation file texts.
fn inputs() -> (String, String) {
    let cfg = PyramidConfig::default();
    let sites = pyramid::sites(&cfg);
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = scenarios::orientation::band_pole(&table);
    let qs = pyramid::orientations(&sites, Arrangement::D, pole);
    let l = cfg.base as f64 * cfg.diameter;
    let mut data = format!(
        "The zirconia pyramid of Mowlavi & Kamrin (2021) §6.2 (scenarios::pyramid::sites; atom id = \
         site + 1, base first), atom_style sphere, SI units\n\n{} atoms\n1 atom types\n\n",
        sites.len()
    );
    for a in ["x", "y", "z"] {
        data.push_str(&format!("{:e} {:e} {a}lo {a}hi\n", -l, 2.0 * l));
    }
    data.push_str("\nAtoms # sphere\n\n");
    for (k, s) in sites.iter().enumerate() {
        let x = s.position;
        data.push_str(&format!(
            "{} 1 {:e} {:e} {:e} {:e} {:e}\n",
            k + 1,
            cfg.diameter,
            cfg.density,
            x.x,
            x.y,
            x.z
        ));
    }
    let mut q = String::from(
        "# id w x y z: arrangement (d) of Fig 11 (scenarios::pyramid::orientations)\n",
    );
    for (k, o) in qs.iter().enumerate() {
        q.push_str(&format!(
            "{} {:e} {:e} {:e} {:e}\n",
            k + 1,
            o.w,
            o.x,
            o.y,
            o.z
        ));
    }
    (data, q)
}

#[test]
fn the_pyramid_scenes_inputs_are_the_pyramid_modules() {
    let (data, q) = inputs();
    let (data_path, q_path) = (
        scenes_dir().join("pyramid.data"),
        scenes_dir().join("pyramid-d-orientations.txt"),
    );
    if std::env::var("ANISO_DEM_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&data_path, &data).unwrap();
        std::fs::write(&q_path, &q).unwrap();
    }
    assert!(
        std::fs::read_to_string(&data_path).unwrap() == data
            && std::fs::read_to_string(&q_path).unwrap() == q,
        "the committed pyramid scene inputs differ from scenarios::pyramid's; rewrite them with \
         ANISO_DEM_BLESS=1"
    );
}

/// The scene run for as many steps as the module took to settle arrangement (d) gives every
/// base sphere's floor reaction to 1e-9 of the module's, and the same total.
#[test]
fn the_pyramid_scene_gives_the_pyramid_modules_floor_reactions() {
    let cfg = PyramidConfig::default();
    let zr = aniso_elastic::Material::builtin("zirconia").unwrap();
    let table = scenarios::truncated_table(&zr).unwrap();
    let pole = scenarios::orientation::band_pole(&table);
    let (r, world) = pyramid::run(&cfg, table, Arrangement::D, pole, &|_| {}).unwrap();
    assert!(r.settled);
    let mg = world.particles().mass[0] * world.params().gravity.length();
    let out = std::env::temp_dir().join(format!("aniso-dem-scene-pyramid-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_dem"))
        .arg(scenes_dir().join("pyramid.toml"))
        .arg("--out")
        .arg(&out)
        .args(["--steps", &r.steps.to_string()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(out.join("final_wall_forces.csv")).unwrap();
    let mut floor = std::collections::HashMap::new();
    for line in text.lines().skip(1) {
        let t: Vec<&str> = line.split(',').collect();
        if t[0] == "1" {
            floor.insert(t[1].parse::<usize>().unwrap(), t[4].parse::<f64>().unwrap());
        }
    }
    assert_eq!(floor.len(), r.base.len(), "base spheres touching the floor");
    let mut worst = 0.0_f64;
    for (k, b) in r.base.iter().enumerate() {
        let fz = floor[&(k + 1)] / mg;
        worst = worst.max((fz - b.fz_over_mg).abs() / b.fz_over_mg.abs());
    }
    eprintln!("largest relative difference of a floor reaction: {worst:e}");
    assert!(
        worst <= 1e-9,
        "floor reactions differ by {worst:e} (relative)"
    );
    let total: f64 = floor.values().sum();
    assert!((total - r.floor_reaction_sum_n).abs() <= 1e-9 * r.floor_reaction_sum_n);
    let _ = std::fs::remove_dir_all(&out);
}
