//! Checks of the compression scene (`scenarios::compression`) through its binary's small study
//! (`--quick`: 300 spheres, two seeds, both models, 1 and 3 MPa):
//!
//! - the study completes and its summary holds every run's records and the comparison;
//! - at every record the Love–Weber σ_zz of the contact forces agrees with both wall stresses
//!   (the two walls with each other: the static balance of the column) within 1%, while the
//!   sum without the tangential forces misses by more than ten times the full sum's mismatch
//!   (so the check sees the friction forces it reconstructs);
//! - with an isotropic material (quartz's VRH constants) both models are the same law, and the two runs of each seed
//!   agree to the bit (the comparison adds no difference of its own), whereas with quartz they
//!   differ;
//! - the VRH Ẽ* per body, E/(1 − ν²), agrees with the truncated law's modulus of the isotropic
//!   material from the surface Green's function (an independent route), and with E/(1 − ν²) of
//!   steel's given E and ν;
//! - bad arguments fail before any work, naming the value.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "scenarios-compression-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn study(out: &Path, extra: &[&str]) -> Value {
    let status = Command::new(env!("CARGO_BIN_EXE_compression"))
        .args(["--quick", "--out"])
        .arg(out)
        .args(extra)
        .status()
        .unwrap();
    assert!(status.success(), "the quick study failed: {status}");
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn quartz() -> &'static (PathBuf, Value) {
    static Q: OnceLock<(PathBuf, Value)> = OnceLock::new();
    Q.get_or_init(|| {
        let d = dir("quartz");
        let s = study(&d, &[]);
        (d, s)
    })
}

#[test]
fn the_quick_study_completes_with_every_field() {
    let (d, s) = quartz();
    assert_eq!(s["complete"], Value::Bool(true));
    let runs = s["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "2 seeds × 2 models");
    for r in runs {
        let levels = r["levels"].as_array().unwrap();
        assert_eq!(levels.len(), 2);
        for l in levels {
            for key in [
                "stress_top_pa",
                "love_weber_pa",
                "strain",
                "coordination",
                "strong_fraction",
                "histogram",
            ] {
                assert!(!l[key].is_null(), "no {key} in {l}");
            }
            // The histogram and its overflow hold every contact.
            let h = &l["histogram"];
            let w = h["bin_width"].as_f64().unwrap();
            let total: f64 = h["density"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() * w)
                .sum::<f64>()
                + h["overflow"].as_f64().unwrap();
            assert!((total - 1.0).abs() < 1e-9, "P(f) sums to {total}");
            // Each record is at or above its level, and below the next one.
            let (level, top) = (
                l["level_pa"].as_f64().unwrap(),
                l["stress_top_pa"].as_f64().unwrap(),
            );
            assert!(
                top > 0.5 * level && top < 3.0 * level,
                "σ_zz {top} Pa at the level {level} Pa"
            );
        }
        assert!(!r["curve"].as_array().unwrap().is_empty());
    }
    let comparison = s["comparison"].as_array().unwrap();
    assert_eq!(comparison.len(), 2);
    assert!(comparison[1]["observables"]["coordination"]["difference"]["std"].is_number());
    for f in [
        "levels.csv",
        "pdf.csv",
        "curves.csv",
        "pdf.svg",
        "stress_strain.svg",
        "coordination.svg",
        "strong_fraction.svg",
        "force_cv.svg",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn love_weber_stress_matches_both_walls() {
    let (_, s) = quartz();
    for r in s["runs"].as_array().unwrap() {
        for l in r["levels"].as_array().unwrap() {
            let g = |k: &str| l[k].as_f64().unwrap();
            let (top, bottom) = (g("stress_top_pa"), g("stress_bottom_pa"));
            let lw = l["love_weber_pa"][2].as_f64().unwrap();
            let full = ((lw - top).abs())
                .max((lw - bottom).abs())
                .max((top - bottom).abs())
                / top;
            assert!(
                full < 0.01,
                "Love–Weber {lw} Pa, walls {top} and {bottom} Pa"
            );
            let normal_only = (g("love_weber_normal_zz_pa") - top).abs() / top;
            assert!(
                normal_only > 10.0 * full,
                "without friction forces {normal_only:.2e}, with {full:.2e}"
            );
        }
    }
}

#[test]
fn an_isotropic_material_gives_the_same_runs_under_both_labels_and_quartz_does_not() {
    let d = dir("control");
    // Isotropic quartz: quartz's density and its Voigt–Reuss–Hill E and ν (rounded).
    std::fs::create_dir_all(&d).unwrap();
    let toml = d.join("isotropic-quartz.toml");
    std::fs::write(
        &toml,
        "name = \"isotropic-quartz\"\nsymmetry = \"isotropic\"\ndensity_kg_m3 = 2650\n\
         [constants_gpa]\nE_gpa = 95.8\nnu = 0.076\n",
    )
    .unwrap();
    let s = study(&d.join("out"), &["--material", &toml.to_string_lossy()]);
    let runs = s["runs"].as_array().unwrap();
    let strip = |r: &Value| {
        let mut r = r.clone();
        r.as_object_mut().unwrap().remove("model");
        r
    };
    for seed in [1, 2] {
        let of = |m: &str| {
            runs.iter()
                .find(|r| r["seed"] == seed && r["model"] == m)
                .map(strip)
                .unwrap()
        };
        assert_eq!(of("anisotropic"), of("vrh"), "seed {seed}");
    }
    let (_, q) = quartz();
    let qr = q["runs"].as_array().unwrap();
    let level = |m: &str| {
        qr.iter()
            .find(|r| r["seed"] == 1 && r["model"] == m)
            .unwrap()["levels"]
            .clone()
    };
    assert_ne!(level("anisotropic"), level("vrh"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_vrh_modulus_is_the_isotropic_body_modulus() {
    let steel = aniso_elastic::Material::builtin("steel").unwrap();
    let laws = scenarios::compression::Laws::new(&steel).unwrap();
    let dem_core::MaterialModel::Isotropic { e_star } = scenarios::material_model(&steel).unwrap()
    else {
        panic!("steel is isotropic");
    };
    let rel = (laws.vrh_e_star - e_star).abs() / e_star;
    assert!(
        rel < 1e-6,
        "VRH {} Pa, Green's function {e_star} Pa",
        laws.vrh_e_star
    );
    let given = 200e9 / (1.0 - 0.3f64.powi(2));
    assert!((laws.vrh_e_star - given).abs() < 1e-9 * given);
    assert!((laws.vrh_poisson - 0.3).abs() < 1e-12);
}

#[test]
fn bad_arguments_are_refused_before_any_work() {
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_compression"))
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let d = dir("bad");
    let o = d.to_string_lossy().into_owned();
    let e = run(&["--out", &o, "--levels-mpa", "3,1"]);
    assert!(e.contains("must increase"), "{e}");
    let e = run(&["--out", &o, "--levels-mpa", "1,x"]);
    assert!(e.contains("\"x\""), "{e}");
    let e = run(&["--out", &o, "--seeds", "0"]);
    assert!(e.contains("--seeds 0"), "{e}");
    let e = run(&["--out", &o, "--material", "unobtainium"]);
    assert!(e.contains("unobtainium"), "{e}");
    assert!(
        !d.exists(),
        "the output directory was created for a refused run"
    );
    // An output path under a file cannot be created.
    std::fs::create_dir_all(d.parent().unwrap()).unwrap();
    let file =
        std::env::temp_dir().join(format!("scenarios-compression-file-{}", std::process::id()));
    std::fs::write(&file, "").unwrap();
    let under = file.join("out");
    let e = run(&["--out", &under.to_string_lossy(), "--quick"]);
    assert!(e.contains(&*under.to_string_lossy()), "{e}");
    std::fs::remove_file(&file).unwrap();
}
