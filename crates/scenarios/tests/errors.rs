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
