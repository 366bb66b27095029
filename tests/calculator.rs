//! End-to-end tests of `cargo xtask contact`: JSON Lines in, one answer per line out, in order,
//! errors reported per line and in the exit code.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};

fn run_batch(input: impl AsRef<[u8]>) -> (Vec<serde_json::Value>, bool) {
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
        .write_all(input.as_ref())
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

/// One query from flags: the answer (or error) object and whether the exit code was 0.
fn run_flags(args: &[&str]) -> (serde_json::Value, bool) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("contact")
        .args(args)
        .output()
        .expect("xtask runs");
    let text = String::from_utf8(out.stdout).unwrap();
    let v = serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text:?}"));
    (v, out.status.success())
}

#[test]
fn a_line_that_is_not_utf8_is_an_error_for_that_line_only() {
    let mut input = b"{\"material\":\"iron\",\"normal\":[0,0,1]}\n".to_vec();
    input.extend_from_slice(b"{\"material\":\"ir\xffon\",\"normal\":[0,0,1]}\r\n");
    input.extend_from_slice(b"{\"material\":\"iron\",\"normal\":[1,0,0]}\r\n\n");
    input.extend_from_slice(b"\xc3\n{\"material\":\"iron\",\"normal\":[0,1,0]}");
    let (out, ok) = run_batch(&input);
    assert!(!ok, "a failed query makes the exit code non-zero");
    assert_eq!(out.len(), 5, "{out:?}");
    let err = out[1]["error"].as_str().unwrap();
    assert!(
        err.contains("line 2") && err.contains("not valid UTF-8"),
        "{err}"
    );
    assert!(err.contains("0xff"), "{err}");
    let err = out[3]["error"].as_str().unwrap();
    assert!(
        err.contains("line 5") && err.contains("not valid UTF-8"),
        "{err}"
    );
    // Cubic iron: [001], [100] and [010] are the same direction of the crystal.
    for k in [0, 2, 4] {
        assert!(out[k]["e_star_pa"].as_f64().is_some(), "{}", out[k]);
    }
    assert_eq!(out[0]["e_star_pa"], out[2]["e_star_pa"]);
    assert_eq!(out[0]["e_star_pa"], out[4]["e_star_pa"]);
}

/// A table file is read once per run: replaced by garbage after the first query that uses it,
/// later queries still get the table's answer; a path that failed to load keeps its error even
/// when the file appears later in the run.
#[test]
fn each_table_file_is_loaded_once_per_run() {
    let root = format!("{}/..", env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("aniso-table-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (copy, late) = (dir.join("quartz.bin"), dir.join("late.bin"));
    let table = std::fs::read(format!("{root}/tables/quartz-truncated.bin")).unwrap();
    std::fs::write(&copy, &table).unwrap();
    let query = |path: &std::path::Path| {
        format!(
            "{{\"material\":\"quartz\",\"normal\":[0.2,0.5,0.7],\"table\":\"{}\"}}\n",
            path.display()
        )
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["contact", "--batch"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("xtask runs");
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut ask = |q: String| -> serde_json::Value {
        stdin.write_all(q.as_bytes()).unwrap();
        stdin.flush().unwrap();
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"))
    };
    let first = ask(query(&copy));
    let missing = ask(query(&late));
    std::fs::write(&copy, b"not a table").unwrap();
    std::fs::write(&late, &table).unwrap();
    let again = ask(query(&copy));
    let still_missing = ask(query(&late));
    drop(stdin);
    let ok = child.wait().unwrap().success();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(first["from_table"], true, "{first}");
    assert_eq!(again, first, "the table was read again");
    let err = missing["error"].as_str().unwrap();
    assert!(err.contains("late.bin"), "{err}");
    assert_eq!(
        still_missing["error"].as_str().unwrap(),
        err.replace("line 2", "line 4")
    );
    assert!(!ok);
}

#[test]
fn non_finite_numbers_are_named_by_field_and_huge_normals_are_directions() {
    let cases: [(&[&str], &str); 5] = [
        (&["--normal", "nan,0,1"], "normal: component 1 is NaN"),
        (&["--normal", "0,inf,1"], "normal: component 2 is inf"),
        (
            &["--alpha", "nan", "--beta", "0.3"],
            "alpha = NaN is not finite",
        ),
        (
            &["--alpha", "0.2", "--beta=-inf"],
            "beta = -inf is not finite",
        ),
        (
            &[
                "--normal", "0,0,1", "--m", "1e6", "--n", "NaN", "--delta", "1e-7",
            ],
            "n = NaN is not finite",
        ),
    ];
    for (args, want) in cases {
        let mut all = vec!["--material", "iron"];
        all.extend_from_slice(args);
        let (v, ok) = run_flags(&all);
        assert!(!ok, "{args:?}");
        assert_eq!(v["error"].as_str(), Some(want), "{args:?}: {v}");
    }
    let (unit, ok) = run_flags(&["--material", "quartz", "--normal", "1,2,3"]);
    assert!(ok, "{unit}");
    for huge in ["1e300,2e300,3e300", "1e-310,2e-310,3e-310"] {
        let (v, ok) = run_flags(&["--material", "quartz", "--normal", huge]);
        assert!(ok, "{huge}: {v}");
        let (a, b) = (
            v["e_star_pa"].as_f64().unwrap(),
            unit["e_star_pa"].as_f64().unwrap(),
        );
        assert!(((a - b) / b).abs() < 1e-14, "{huge}: {a} vs {b}");
    }

    let (out, ok) = run_batch(
        "{\"material\":\"iron\",\"normal\":[null,0,1]}\n\
         {\"material\":\"iron\",\"alpha\":\"nan\",\"beta\":0.3}\n\
         {\"material\":\"iron\",\"normal\":[0,0,1],\"m\":null,\"n\":1e6,\"delta\":1e-7}\n\
         {\"material\":\"iron\",\"normal\":[0,0,1],\"body2\":{\"material\":\"iron\",\"normal\":[0,\"nan\",1]}}\n\
         {\"material\":\"iron\",\"normal\":[0,1]}\n\
         {\"material\":\"quartz\",\"normal\":[1e300,2e300,3e300],\"gap_x\":[3e300,0,-1e300],\"m\":1e6,\"n\":2e6,\"delta\":1e-7}\n\
         {\"material\":\"quartz\",\"normal\":[1,2,3],\"gap_x\":[3,0,-1],\"m\":1e6,\"n\":2e6,\"delta\":1e-7}\n",
    );
    assert!(!ok);
    let err = |k: usize| {
        out[k]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{}", out[k]))
    };
    assert!(err(0).contains("normal: component 1 is null"), "{}", err(0));
    assert!(
        err(1).contains("alpha: expected a finite number, got \"nan\""),
        "{}",
        err(1)
    );
    assert!(
        err(2).contains("m: expected a finite number, got null"),
        "{}",
        err(2)
    );
    assert!(
        err(3).contains("body2.normal: component 2 is \"nan\""),
        "{}",
        err(3)
    );
    assert!(
        err(4).contains("normal: expected 3 components"),
        "{}",
        err(4)
    );
    for key in ["e_star_pa", "force_n", "phi_rad"] {
        let (a, b) = (out[5][key].as_f64().unwrap(), out[6][key].as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-13 * b.abs() + 1e-15,
            "{key}: {a} vs {b}"
        );
    }
}

/// JSON errors that serde reports by column only are named by field: a number beyond the f64
/// range (with the number as written), a null or mistyped field, nested in body2 too; errors at a
/// key or at the end of a line keep serde's own message. The lines after them are answered.
#[test]
fn json_errors_name_the_field() {
    let (out, ok) = run_batch(
        "{\"material\": null, \"normal\": [0, 0, 1]}\n\
         {\"material\": \"iron\", \"normal\": [0, 0, 1], \"m\": 1e6, \"n\": 1e6, \"delta\": 1e400}\n\
         {\"material\": \"iron\", \"normal\": [0, 0, 1], \"body2\": {\"material\": \"iron\", \"normal\": [0, -2e999, 1]}}\n\
         {\"material\": \"iron\", \"law\": 5}\n\
         {\"material\": \"iron\", \"foo\": 1}\n\
         {\"material\": \"iron\",\n\
         {\"material\": \"iron\", \"normal\": [0, 0, 1]}\n",
    );
    assert!(!ok);
    let err = |k: usize| out[k]["error"].as_str().unwrap_or_default().to_string();
    assert!(
        err(0).starts_with("line 1: material: invalid type: null"),
        "{}",
        err(0)
    );
    assert_eq!(
        err(1),
        "line 2: delta: the number 1e400 is beyond the range of f64 (±1.8e308)"
    );
    assert_eq!(
        err(2),
        "line 3: body2.normal: the number -2e999 is beyond the range of f64 (±1.8e308)"
    );
    assert!(
        err(3).starts_with("line 4: law: invalid type: integer `5`"),
        "{}",
        err(3)
    );
    assert!(
        err(4).starts_with("line 5: malformed query: unknown field `foo`"),
        "{}",
        err(4)
    );
    assert!(
        err(5).starts_with("line 6: malformed query: EOF"),
        "{}",
        err(5)
    );
    assert!(out[6]["e_star_pa"].as_f64().unwrap() > 1e11, "{}", out[6]);
}

/// `"tangential": true` from a JSON line and `--tangential` from flags: Mindlin's closed form for
/// isotropic glass (E = 70 GPa, ν = 0.22) on a rigid flat, E_t = 4G/(2 − ν) I with
/// G = E/(2(1 + ν)) (K_t = 2a E_t = 8Ga/(2 − ν)), to 1e-10, κ = 0 to 1e-12; and a wrong type is
/// an error for that line naming the key.
#[test]
fn tangential_moduli_from_lines_and_flags() {
    let glass = data("isotropic-glass.toml");
    let input = format!(
        "{{\"material\":\"{glass}\",\"normal\":[1,2,3],\"gap_x\":[0,0,1],\"tangential\":true}}\n\
         {{\"material\":\"{glass}\",\"normal\":[1,2,3],\"tangential\":\"yes\"}}\n"
    );
    let (out, ok) = run_batch(&input);
    assert!(!ok);
    let (flags, flags_ok) = run_flags(&[
        "--material",
        &glass,
        "--normal",
        "1,2,3",
        "--gap-x",
        "0,0,1",
        "--tangential",
    ]);
    assert!(flags_ok, "{flags}");
    let g = 70e9 / (2.0 * 1.22);
    let e_t = 4.0 * g / (2.0 - 0.22);
    for v in [&out[0], &flags] {
        let m = &v["tangential_modulus_pa"];
        for (i, j, expect) in [(0, 0, e_t), (0, 1, 0.0), (1, 0, 0.0), (1, 1, e_t)] {
            let got = m[i][j].as_f64().unwrap_or_else(|| panic!("{v}"));
            assert!(
                (got - expect).abs() < 1e-10 * e_t,
                "[{i}][{j}] {got} against {expect}"
            );
        }
        assert!(v["coupling"].as_f64().unwrap().abs() < 1e-12, "{v}");
    }
    let message = out[1]["error"].as_str().unwrap();
    assert!(
        message.contains("line 2") && message.contains("tangential: expected true or false"),
        "{message}"
    );
}
