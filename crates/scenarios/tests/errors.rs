//! The scene binaries report an expected failure as a message, also when the user's environment
//! asks for backtraces: `RUST_BACKTRACE=1` used to turn every clean error into a full backtrace.

use std::process::Command;

#[test]
fn expected_errors_are_messages_even_with_rust_backtrace() {
    let out_dir = std::env::temp_dir().join(format!("aniso-dem-errors-{}", std::process::id()));
    for (bin, args) in [
        // A precompression far beyond small strain (refused before any step).
        (env!("CARGO_BIN_EXE_chain"), vec!["--f0", "1e9"]),
        // An empty arrangement list.
        (env!("CARGO_BIN_EXE_pyramid"), vec!["--arrangements", ""]),
    ] {
        let out = Command::new(bin)
            .args(&args)
            .arg("--out")
            .arg(&out_dir)
            .env("RUST_BACKTRACE", "1")
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{bin} {args:?} succeeded");
        assert!(stderr.starts_with("error: "), "{bin} {args:?}: {stderr}");
        assert!(!stderr.contains("backtrace"), "{bin} {args:?}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// An output directory that exists but takes no files (`/proc`, even for root) is refused, naming
/// the directory, by a check that runs before the scene is built; before, the pyramid built and
/// ran its scene, then failed with "No such file or directory (os error 2)", naming no path.
#[test]
fn an_unwritable_output_directory_is_named_before_any_work() {
    let proc_dir = std::path::Path::new("/proc");
    if !proc_dir.is_dir() {
        return; // not Linux: no directory that refuses files to everyone
    }
    for bin in [env!("CARGO_BIN_EXE_pyramid"), env!("CARGO_BIN_EXE_chain")] {
        let out = Command::new(bin)
            .args(["--out", "/proc"])
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{bin}: {stderr}");
        assert!(
            stderr.contains("output directory /proc: cannot write into it"),
            "{bin}: {stderr}"
        );
    }
}

/// A chain refused for its precompression leaves no output directory behind (every case is
/// checked before the directory is created).
#[test]
fn a_refused_chain_creates_no_output_directory() {
    let out_dir = std::env::temp_dir().join(format!("aniso-dem-refused-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out_dir);
    let out = Command::new(env!("CARGO_BIN_EXE_chain"))
        .args(["--f0", "1e9", "--out"])
        .arg(&out_dir)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("overlap"),
        "{stderr}"
    );
    assert!(!out_dir.exists(), "{} was created", out_dir.display());
}

/// SIGINT during the pyramid's first arrangement: the earlier run's files are intact (before,
/// `final_<k>.vtk` was truncated to 0 bytes), and its complete summary has been replaced by one
/// marked incomplete that names this run's parameters and lists none of the old files as its own.
#[test]
fn an_interrupted_pyramid_keeps_earlier_files_and_marks_its_summary() {
    let dir = std::env::temp_dir().join(format!("aniso-dem-sigint-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("summary.json"), r#"{"complete": true, "a": {}}"#).unwrap();
    std::fs::write(dir.join("final_a.vtk"), "an earlier run's state\n").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_pyramid"))
        .args(["--arrangements", "a", "--force-tolerance", "1e-12", "--out"])
        .arg(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    // Wait until the run has marked its summary, then interrupt it.
    let read = || std::fs::read_to_string(dir.join("summary.json")).unwrap_or_default();
    let start = std::time::Instant::now();
    while !read().contains("\"complete\": false") {
        assert!(start.elapsed().as_secs() < 120, "the run never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    assert!(!child.wait().unwrap().success());
    let summary: serde_json::Value = serde_json::from_str(&read()).unwrap();
    assert_eq!(summary["complete"], serde_json::json!(false));
    assert_eq!(
        summary["parameters"]["force_tolerance"],
        serde_json::json!(1e-12)
    );
    assert_eq!(summary["files"], serde_json::json!([]));
    assert_eq!(
        std::fs::read_to_string(dir.join("final_a.vtk")).unwrap(),
        "an earlier run's state\n"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
