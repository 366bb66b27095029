//! End-to-end tests of `cargo xtask bench-dem` on bad packings: overlapping atoms are named by
//! their ids in the data file, and a time step above the stability estimate names the flag that
//! sets it.

use std::path::PathBuf;
use std::process::{Command, Output};

/// A data file of four 10 mm steel-like spheres in a 0.2 m periodic box, spaced 20 mm apart
/// along x except atoms 17 and 42, whose centres are `gap` m apart.
fn data_file(tag: &str, gap: f64) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-bench-dem-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{tag}.data"));
    let atoms = [(3, 0.05), (17, 0.10), (42, 0.10 + gap), (5, 0.15)]
        .iter()
        .map(|(id, x)| format!("{id} 1 0.01 7800 {x} 0.1 0.1\n"))
        .collect::<String>();
    let text = format!(
        "LAMMPS data\n\n4 atoms\n1 atom types\n0 0.2 xlo xhi\n0 0.2 ylo yhi\n0 0.2 zlo zhi\n\n\
         Atoms # sphere\n\n{atoms}"
    );
    std::fs::write(&p, text).unwrap();
    p
}

fn bench_dem(data: &PathBuf, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("bench-dem")
        .arg("--data")
        .arg(data)
        .args(["--steps", "10", "--threads", "1"])
        .args(extra)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("xtask runs")
}

/// Atoms 17 and 42 at 6.9 mm (radii 5 mm): an overlap of 3.1 mm, 62% of the radius, named by the
/// file's ids (the world's indices differ: particles are sorted spatially), without a backtrace.
/// Before, this was reported as an unstable time step with a hint no flag sets.
#[test]
fn overlapping_atoms_are_named_by_their_ids() {
    let out = bench_dem(&data_file("overlap", 0.0069), &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("atoms 17 and 42 overlap by 62.0% of the smaller radius")
            && err.contains("more than the 20%"),
        "{err}"
    );
    assert!(
        !err.contains("allow_unstable_dt") && !err.contains("backtrace"),
        "{err}"
    );
}

/// Touching at a 1% overlap, the packing starts; with a step of 1 ms it is refused, naming --dt
/// and the estimate.
#[test]
fn a_step_above_the_estimate_names_the_flag() {
    let data = data_file("touching", 0.0099);
    let out = bench_dem(&data, &["--dt", "1e-3"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("--dt 1e-3 s exceeds the stability estimate")
            && err.contains("give --dt below it"),
        "{err}"
    );
    let out = bench_dem(&data, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
