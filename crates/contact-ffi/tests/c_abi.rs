//! The C ABI from C: `tests/c/check.c` and the example `examples/c/force.c` are compiled with
//! the system `cc` against `include/aniso_dem.h` and the static library cargo built for this
//! test (`<target>/<profile>/libcontact_ffi.a`), run, and the check's printed values (`%.17g`)
//! compared with the contact-table API to the bit.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use contact_table::law::{composite_modulus_of_orientations, crystal_from_global, sphere_force};
use contact_table::{Law, Material, TableStore};
use glam::{DQuat, DVec3};

/// The static library cargo built with this test: in the test binary's directory
/// (`<target>/<profile>/deps/`, where `cargo test` leaves it) or its parent (where `cargo build`
/// puts it).
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe.parent().expect("the test binary's directory");
    let candidates: Vec<PathBuf> = [Some(deps), deps.parent()]
        .into_iter()
        .flatten()
        .map(|d| d.join("libcontact_ffi.a"))
        .collect();
    candidates
        .iter()
        .find(|p| p.exists())
        .cloned()
        .unwrap_or_else(|| {
            panic!(
                "no libcontact_ffi.a in {candidates:?}: cargo builds it with the crate \
                 (crate-type staticlib)"
            )
        })
}

/// Compiles `source` into an executable and returns its path; fails naming the compiler's output.
fn compile(source: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let exe = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let output = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(dir.join("include"))
        .arg(dir.join(source))
        .arg(static_library())
        // The system libraries the Rust standard library needs (docs/ffi.md).
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run the C compiler `cc` ({e}): these tests need a system C compiler")
        });
    assert!(
        output.status.success(),
        "cc failed on {source}:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    exe
}

fn run(exe: &Path) -> String {
    let output = Command::new(exe)
        .output()
        .expect("run the compiled C program");
    assert!(
        output.status.success(),
        "{} failed:\n{}{}",
        exe.display(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8 output")
}

#[test]
fn c_check_matches_the_rust_api_to_the_bit() {
    let out = run(&compile("tests/c/check.c", "check"));
    let lines: HashMap<&str, (&str, &str)> = out
        .lines()
        .filter_map(|l| {
            let mut parts = l.splitn(3, ' ');
            Some((parts.next()?, (parts.next()?, parts.next()?)))
        })
        .collect();
    let value = |name: &str| -> f64 {
        let (status, v) = lines
            .get(name)
            .unwrap_or_else(|| panic!("no line {name:?} in the C output:\n{out}"));
        assert_eq!(*status, "0", "{name}: status {status}, output:\n{out}");
        v.parse().unwrap_or_else(|e| panic!("{name}: {v:?} ({e})"))
    };

    let table = TableStore::new()
        .load_existing(&Material::builtin("zirconia").unwrap(), Law::Truncated)
        .unwrap()
        .0;
    let h = 0.5f64.sqrt();
    let q1 = DQuat::from_xyzw(0.0, 0.0, 0.0, 1.0);
    let q2 = DQuat::from_xyzw(0.0, 0.0, h, h);
    let q3 = DQuat::from_xyzw(0.5, 0.5, 0.5, 0.5);
    let n = DVec3::new(0.6, 0.0, 0.8);
    let composite = |a: DQuat, b: Option<DQuat>, n: DVec3| {
        composite_modulus_of_orientations(&table, a, b.map(|b| (&table, b)), n).unwrap()
    };

    let body = table.lookup(crystal_from_global(q3).unwrap() * n);
    assert_eq!(value("body").to_bits(), body.to_bits());
    let e = composite(q1, Some(q2), n);
    assert_eq!(value("composite").to_bits(), e.to_bits());
    let (f, k) = sphere_force(e, 2.5e-3, 1e-6);
    assert_eq!(value("force").to_bits(), f.to_bits());
    assert_eq!(value("stiffness").to_bits(), k.to_bits());
    // Eq 41 in closed form, independently of the library.
    let closed = 4.0 / 3.0 * e * 2.5e-3f64.sqrt() * 1e-6f64.powf(1.5);
    assert!((f - closed).abs() <= 1e-14 * closed);
    assert_eq!(value("wall").to_bits(), composite(q3, None, n).to_bits());
    assert_eq!(value("batch0").to_bits(), e.to_bits());
    let b1 = composite(q3, Some(q1), DVec3::Y);
    assert_eq!(value("batch1").to_bits(), b1.to_bits());

    let (status, message) = lines["refused"];
    assert_eq!(status, "-2", "{out}");
    assert!(
        message.starts_with("q2: ") && message.contains("not 1"),
        "{message}"
    );
}

#[test]
fn c_example_builds_and_runs() {
    let out = run(&compile("examples/c/force.c", "force"));
    assert!(
        out.contains("composite modulus E* = ") && out.contains(" Pa"),
        "{out}"
    );
    assert!(out.contains("force F = ") && out.contains(" N/m"), "{out}");
}
