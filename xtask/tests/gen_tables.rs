//! End-to-end tests of `cargo xtask gen-tables`: unsafe material names and committed tables are
//! refused before anything is generated or written; a small table is written into `--out`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("xtask-gen-tables-it-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of tests/data/isotropic-glass.toml called `name`, in `dir`.
fn material(dir: &Path, file: &str, name: &str) -> PathBuf {
    let glass = format!(
        "{}/../tests/data/isotropic-glass.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(glass)
        .unwrap()
        .replace("name = \"glass\"", &format!("name = {name:?}"));
    assert!(text.contains(&format!("name = {name:?}")));
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

fn gen_tables(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .current_dir(cwd)
        .arg("gen-tables")
        .args(args)
        .output()
        .expect("xtask runs")
}

#[test]
fn a_name_with_dot_dot_writes_nothing_outside_out() {
    let root = temp_dir("evil");
    let out = root.join("a").join("b");
    std::fs::create_dir_all(&out).unwrap();
    let evil = material(&root, "evil.toml", "../../evil");
    let o = gen_tables(
        &root,
        &[
            "--no-builtins",
            "--law",
            "truncated",
            "--cells",
            "2",
            "--out",
            out.to_str().unwrap(),
            evil.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("evil.toml") && err.contains("../../evil"),
        "{err}"
    );
    assert!(!root.join("evil-truncated.bin").exists());
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

#[test]
fn a_user_material_named_like_a_builtin_is_refused_naming_both() {
    let root = temp_dir("clash");
    let out = root.join("out");
    let user = material(&root, "my-zirconia.toml", "zirconia");
    let o = gen_tables(
        &root,
        &[
            "--law",
            "truncated",
            "--cells",
            "2",
            "--out",
            out.to_str().unwrap(),
            user.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("built-in material zirconia") && err.contains("my-zirconia.toml"),
        "{err}"
    );
    assert!(!out.exists(), "refused before creating --out");
}

/// The default `--out tables`, run from the repository root, is the committed directory: a table
/// named after a built-in is not replaced without `--overwrite-committed`. (Should it be, the
/// committed bytes are put back before the test fails.)
#[test]
fn the_committed_tables_are_not_overwritten_by_default() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let committed = repo.join("tables").join("zirconia-truncated.bin");
    let before = std::fs::read(&committed).expect("committed table");
    let root = temp_dir("committed");
    let user = material(&root, "zr.toml", "zirconia");
    let o = gen_tables(
        &repo,
        &[
            "--no-builtins",
            "--law",
            "truncated",
            "--cells",
            "2",
            user.to_str().unwrap(),
        ],
    );
    let after = std::fs::read(&committed).unwrap();
    if after != before {
        std::fs::write(&committed, &before).unwrap();
    }
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        after == before,
        "the committed table was overwritten: {err}"
    );
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("zr.toml")
            && err.contains("zirconia-truncated.bin")
            && err.contains("--overwrite-committed"),
        "{err}"
    );
}

#[test]
fn a_small_table_is_written_into_out_and_help_names_the_flag() {
    let root = temp_dir("ok");
    let out = root.join("out");
    let glass = material(&root, "glass.toml", "glass");
    let o = gen_tables(
        &root,
        &[
            "--no-builtins",
            "--law",
            "truncated",
            "--cells",
            "2",
            "--out",
            out.to_str().unwrap(),
            glass.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["glass-truncated.bin"]);
    let help = gen_tables(&root, &["--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(
        text.contains("--overwrite-committed") && text.contains("committed"),
        "{text}"
    );
}
