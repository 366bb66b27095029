//! End-to-end tests of `cargo xtask contact`: JSON Lines in, one answer per line out, in order,
//! errors reported per line and in the exit code.

use std::io::Write;
use std::process::{Command, Stdio};

fn run_batch(input: &str) -> (Vec<serde_json::Value>, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["contact", "--batch"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("xtask runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let lines = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("every output line is JSON"))
        .collect();
    (lines, out.status.success())
}

fn data(name: &str) -> String {
    format!("{}/../tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn isotropic_toml_gives_plane_strain_modulus_for_both_laws() {
    let glass = data("isotropic-glass.toml");
    let input = format!(
        "{{\"material\":\"{glass}\",\"normal\":[1,2,3]}}\n{{\"material\":\"{glass}\",\"alpha\":1.0,\"beta\":2.0,\"law\":\"adhoc\"}}\n"
    );
    let (out, ok) = run_batch(&input);
    assert!(ok);
    let expect = 70e9 / (1.0 - 0.22f64 * 0.22);
    for v in &out {
        let e = v["e_star_pa"].as_f64().unwrap();
        assert!(((e - expect) / expect).abs() < 1e-12, "{v}");
    }
    assert!((out[1]["poisson_n"].as_f64().unwrap() - 0.22).abs() < 1e-12);
}

#[test]
fn composite_of_two_bodies_is_eq_40_and_errors_stay_in_order() {
    let q = data("quartz-paper.toml");
    let input = format!(
        "{{\"material\":\"iron\",\"normal\":[0,0,1]}}\n\
         not json\n\
         {{\"material\":\"iron\",\"normal\":[0,0,1],\"body2\":{{\"material\":\"{q}\",\"normal\":[0,0,-1]}}}}\n\
         {{\"material\":\"iron\",\"normal\":[0,0,0]}}\n\
         {{\"material\":\"iron\",\"normal\":[1,0,0],\"law\":\"exactish\"}}\n"
    );
    let (out, ok) = run_batch(&input);
    assert!(!ok, "a failed query makes the exit code non-zero");
    assert_eq!(out.len(), 5);
    assert!(out[1]["error"].as_str().unwrap().contains("line 2"));
    assert!(out[3]["error"].as_str().unwrap().contains("zero vector"));
    assert!(out[4]["error"].as_str().unwrap().contains("unknown law"));
    let e1 = out[2]["e_star_body1_pa"].as_f64().unwrap();
    let e2 = out[2]["e_star_body2_pa"].as_f64().unwrap();
    let ec = out[2]["e_star_pa"].as_f64().unwrap();
    assert!((ec - 1.0 / (1.0 / e1 + 1.0 / e2)).abs() < 1e-6 * ec);
    // Body 1 alone against a rigid flat: iron along [001], published node 215.6671 GPa
    // (the authors' stored look-up table, github.com/smowlavi/AnisotropicGrains).
    assert!((out[0]["e_star_pa"].as_f64().unwrap() / 1e9 - 215.6671).abs() < 1e-4);
    assert_eq!(out[0]["e_star_pa"], out[2]["e_star_body1_pa"]);
}

#[test]
fn forces_for_every_law_and_exact_law_needs_its_axes() {
    let glass = data("isotropic-glass.toml");
    let (m, n, delta) = (1e6_f64, 1e6_f64, 1e-7_f64);
    let input = format!(
        "{{\"material\":\"{glass}\",\"normal\":[0,0,1],\"law\":\"exact\",\"m\":{m},\"n\":{n},\"delta\":{delta}}}\n\
         {{\"material\":\"{glass}\",\"normal\":[0,0,1],\"law\":\"truncated\",\"m\":{m},\"n\":{n},\"delta\":{delta}}}\n\
         {{\"material\":\"zirconia\",\"alpha\":0.3,\"beta\":0.4,\"law\":\"exact\",\"m\":1e6,\"n\":2e6,\"delta\":1e-7,\"body2\":{{\"material\":\"quartz\",\"normal\":[0,0,1]}}}}\n\
         {{\"material\":\"zirconia\",\"alpha\":0.3,\"beta\":0.4,\"law\":\"exact\",\"m\":1e6,\"n\":2e6,\"delta\":1e-7}}\n\
         {{\"material\":\"zirconia\",\"alpha\":0.3,\"beta\":0.4,\"law\":\"exact\",\"m\":1e6,\"n\":2e6}}\n"
    );
    let (out, ok) = run_batch(&input);
    assert!(!ok);
    // Hertz, eq 20: F = 4/3 E* R^½ δ^{3/2} with R = 1/(2M) against a rigid flat.
    let e_star = 70e9 / (1.0 - 0.22f64 * 0.22);
    let hertz = 4.0 / 3.0 * e_star * (0.5 / m).sqrt() * delta.powf(1.5);
    for v in &out[..2] {
        let f = v["force_n"].as_f64().unwrap();
        assert!(((f - hertz) / hertz).abs() < 1e-12, "{v}");
        assert!(v["eccentricity"].as_f64().unwrap() < 1e-12);
    }
    assert_eq!(out[0]["phi_determined"], false);
    assert!(out[2]["error"].as_str().unwrap().contains("body2.gap_x"));
    assert!(out[3]["residual"].as_f64().unwrap() < 1e-9);
    let phi = out[3]["phi_rad"].as_f64().unwrap();
    assert!((-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2).contains(&phi));
    assert!(out[4]["error"].as_str().unwrap().contains("delta"));
}

#[test]
fn table_answers_agree_with_direct_and_bad_tables_are_errors() {
    let root = format!("{}/..", env!("CARGO_MANIFEST_DIR"));
    let corrupt = std::env::temp_dir().join(format!("aniso-corrupt-{}.bin", std::process::id()));
    let mut bytes = std::fs::read(format!("{root}/tables/quartz-truncated.bin")).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&corrupt, &bytes).unwrap();
    let input = format!(
        "{{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"m\":1e6,\"n\":1.5e6,\"delta\":1e-7}}\n\
         {{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"m\":1e6,\"n\":1.5e6,\"delta\":1e-7,\"table\":true}}\n\
         {{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"table\":\"{root}/tables/iron-truncated.bin\"}}\n\
         {{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"table\":\"{}\"}}\n\
         {{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"law\":\"adhoc\",\"table\":\"{root}/tables/quartz-truncated.bin\"}}\n",
        corrupt.display()
    );
    let (out, ok) = run_batch(&input);
    std::fs::remove_file(&corrupt).ok();
    assert!(!ok);
    let (d, t) = (
        out[0]["force_n"].as_f64().unwrap(),
        out[1]["force_n"].as_f64().unwrap(),
    );
    assert!(((t - d) / d).abs() < 1e-5 && t != d, "{d} vs {t}");
    assert_eq!(out[1]["from_table"], true);
    assert!(
        out[2]["error"]
            .as_str()
            .unwrap()
            .contains("other elastic constants"),
        "{}",
        out[2]
    );
    assert!(
        out[3]["error"].as_str().unwrap().contains("corrupted"),
        "{}",
        out[3]
    );
    assert!(
        out[4]["error"].as_str().unwrap().contains("law"),
        "{}",
        out[4]
    );
}
