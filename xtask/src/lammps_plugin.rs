//! `cargo xtask lammps-plugin`: the LAMMPS plugin of pair style `aniso/hertz` (and fix
//! `aniso/hertz/wall`) on a fresh machine.
//!
//! 1. a virtual environment `<target>/lammps/venv` with the pinned PyPI wheel
//!    `lammps[mpi]==2025.7.22.4.0` (LAMMPS stable 22 Jul 2025 update 4 with PLUGIN, GRANULAR, BPM;
//!    the `mpich` wheel brings `mpicxx`, `mpirun` and `mpi.h`), skipped when a stamp file says it
//!    is there;
//! 2. `contact-ffi` as a release static library;
//! 3. the plugin `<target>/lammps/aniso_hertz.so` from `crates/contact-ffi/lammps/*.cpp`, compiled
//!    with the venv's `mpicxx` (never the system MPI), skipped when newer than its inputs;
//! 4. a check that LAMMPS loads it and registers pair style `aniso/hertz` and fix
//!    `aniso/hertz/wall`;
//!
//! then prints one JSON object `{"plugin", "lmp", "mpirun", "lammps_version"}` on stdout
//! (everything else goes to stderr). `<target>` is `$CARGO_TARGET_DIR`, else the workspace's
//! `target/`.

use std::os::fd::AsFd;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::SystemTime;

use anyhow::{bail, Context, Result};
use serde_json::json;

/// The pinned wheel: LAMMPS's plugin struct layout (`crates/contact-ffi/lammps/lammpsplugin.h`)
/// is declared for this version only.
const WHEEL: &str = "lammps[mpi]==2025.7.22.4.0";
/// The version `lmp` must report (the first line of its output).
const LAMMPS_VERSION: &str = "22 Jul 2025 - Update 4";

#[derive(clap::Args)]
pub struct Args {
    /// Python used to create the virtual environment (3.8 or newer).
    #[arg(long, default_value = "python3")]
    python: String,
    /// Recreate the virtual environment and rebuild the plugin even if they look current.
    #[arg(long)]
    force: bool,
}

/// Standard output of a child process sent to our stderr, so that stdout carries only the JSON.
fn to_stderr() -> Result<Stdio> {
    Ok(Stdio::from(std::io::stderr().as_fd().try_clone_to_owned()?))
}

fn run_checked(cmd: &mut Command, what: &str) -> Result<()> {
    eprintln!("lammps-plugin: {what}: {cmd:?}");
    let status = cmd
        .stdout(to_stderr()?)
        .status()
        .with_context(|| format!("{what}: cannot start {:?}", cmd.get_program()))?;
    if !status.success() {
        bail!("{what}: {:?} failed with {status}", cmd.get_program());
    }
    Ok(())
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The venv's LAMMPS header directory (`lib/python3.X/site-packages/lammps/include/lammps`).
fn lammps_includes(venv: &Path) -> Result<PathBuf> {
    let lib = venv.join("lib");
    for entry in std::fs::read_dir(&lib).with_context(|| format!("reading {}", lib.display()))? {
        let dir = entry?.path();
        let name = dir
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let include = dir.join("site-packages/lammps/include/lammps");
        if name.starts_with("python3") && include.join("pair.h").is_file() {
            return Ok(include);
        }
    }
    bail!(
        "no site-packages/lammps/include/lammps/pair.h under {}: is {WHEEL} installed there?",
        lib.display()
    )
}

fn ensure_venv(python: &str, venv: &Path, force: bool) -> Result<()> {
    let stamp = venv.join("aniso-dem-wheel.txt");
    let current = std::fs::read_to_string(&stamp).ok();
    if !force
        && current.as_deref().map(str::trim) == Some(WHEEL)
        && venv.join("bin/lmp").is_file()
        && venv.join("bin/mpicxx").is_file()
    {
        eprintln!("lammps-plugin: {} has {WHEEL}", venv.display());
        return Ok(());
    }
    if venv.exists() {
        std::fs::remove_dir_all(venv)
            .with_context(|| format!("removing the stale venv {}", venv.display()))?;
    }
    run_checked(
        Command::new(python).arg("-m").arg("venv").arg(venv),
        "creating the virtual environment",
    )?;
    run_checked(
        Command::new(venv.join("bin/pip"))
            .arg("install")
            .arg("--no-input")
            .arg(WHEEL),
        "installing the LAMMPS wheel",
    )?;
    std::fs::write(&stamp, format!("{WHEEL}\n"))
        .with_context(|| format!("writing {}", stamp.display()))?;
    Ok(())
}

/// Compiles the plugin unless it is newer than every input. Returns its path.
fn build_plugin(
    root: &Path,
    venv: &Path,
    staticlib: &Path,
    out: &Path,
    force: bool,
) -> Result<PathBuf> {
    let src = root.join("crates/contact-ffi/lammps");
    let ffi_include = root.join("crates/contact-ffi/include");
    let sources = [
        "pair_aniso_hertz.cpp",
        "fix_aniso_hertz_wall.cpp",
        "plugin.cpp",
    ]
    .map(|s| src.join(s));
    let inputs: Vec<PathBuf> = sources
        .iter()
        .cloned()
        .chain(
            [
                "pair_aniso_hertz.h",
                "fix_aniso_hertz_wall.h",
                "lammpsplugin.h",
            ]
            .map(|s| src.join(s)),
        )
        .chain([ffi_include.join("aniso_dem.h"), staticlib.to_path_buf()])
        .collect();
    let newest_input = inputs
        .iter()
        .map(|p| modified(p).with_context(|| format!("missing input {}", p.display())))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .max();
    if !force && modified(out).is_some_and(|t| Some(t) >= newest_input) {
        eprintln!("lammps-plugin: {} is current", out.display());
        return Ok(out.to_path_buf());
    }
    let includes = lammps_includes(venv)?;
    let tmp = out.with_extension("so.tmp");
    let mut cmd = Command::new(venv.join("bin/mpicxx"));
    cmd.args([
        "-std=c++17",
        "-O2",
        "-fPIC",
        "-shared",
        "-DLAMMPS_SMALLBIG",
        "-Wall",
    ])
    .arg(format!("-I{}", includes.display()))
    .arg(format!("-I{}", ffi_include.display()))
    .arg(format!("-I{}", src.display()))
    .args(&sources)
    .arg(staticlib)
    .args(["-lpthread", "-ldl", "-lm", "-o"])
    .arg(&tmp);
    run_checked(&mut cmd, "compiling the plugin")?;
    std::fs::rename(&tmp, out)
        .with_context(|| format!("moving the plugin to {}", out.display()))?;
    Ok(out.to_path_buf())
}

/// Loads the plugin in LAMMPS and returns LAMMPS's version string.
fn check_plugin(lmp: &Path, plugin: &Path, dir: &Path) -> Result<String> {
    let input = dir.join("check-plugin.in");
    std::fs::write(
        &input,
        format!("plugin load {}\nplugin list\n", plugin.display()),
    )?;
    let out = Command::new(lmp)
        .current_dir(dir)
        .args(["-log", "none", "-nocite", "-in"])
        .arg(&input)
        .output()
        .with_context(|| format!("cannot start {}", lmp.display()))?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success()
        || !text.contains("pair style plugin aniso/hertz")
        || !text.contains("fix style plugin aniso/hertz/wall")
    {
        bail!(
            "{} did not load {} (status {}):\n{text}{}",
            lmp.display(),
            plugin.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    if let Some(w) = text.lines().find(|l| l.contains("WARNING")) {
        bail!("loading the plugin gave a warning (version or layout mismatch?): {w}");
    }
    let version = text
        .lines()
        .find_map(|l| l.strip_prefix("LAMMPS (")?.strip_suffix(')'))
        .with_context(|| format!("no 'LAMMPS (version)' line in the output of lmp:\n{text}"))?
        .to_string();
    if version != LAMMPS_VERSION {
        bail!("LAMMPS reports version '{version}', the plugin is declared for '{LAMMPS_VERSION}'");
    }
    Ok(version)
}

/// The paths `cargo xtask lammps-plugin` prints.
pub struct Plugin {
    pub plugin: PathBuf,
    pub lmp: PathBuf,
    pub mpirun: PathBuf,
    pub version: String,
    /// `<target>/lammps`, the directory of the venv and the plugin.
    pub dir: PathBuf,
}

/// The workspace root (the parent of xtask's manifest directory).
pub fn workspace_root() -> Result<PathBuf> {
    Ok(Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask has no parent directory")?
        .to_path_buf())
}

/// Steps 1 to 4 of the module documentation; what is current is reused.
pub fn build(python: &str, force: bool) -> Result<Plugin> {
    let root = workspace_root()?;
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(t) => root.join(t),
        None => root.join("target"),
    };
    let dir = target.join("lammps");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let venv = dir.join("venv");
    ensure_venv(python, &venv, force)?;

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run_checked(
        Command::new(cargo)
            .current_dir(&root)
            .env("CARGO_TARGET_DIR", &target)
            .args(["build", "--release", "--quiet", "-p", "contact-ffi"]),
        "building contact-ffi",
    )?;
    let staticlib = target.join("release/libcontact_ffi.a");

    let plugin = build_plugin(&root, &venv, &staticlib, &dir.join("aniso_hertz.so"), force)?;
    // The venv's `lmp` is the wheel's launcher: it puts the mpich wheel's library directory on
    // LD_LIBRARY_PATH before starting the real executable.
    let lmp = venv.join("bin/lmp");
    let version = check_plugin(&lmp, &plugin, &dir)?;
    Ok(Plugin {
        plugin,
        lmp,
        mpirun: venv.join("bin/mpirun"),
        version,
        dir,
    })
}

/// The LAMMPS of an existing venv (made by [`build`]) with another plugin file, checked to load.
pub fn existing(plugin: &Path) -> Result<Plugin> {
    let root = workspace_root()?;
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(t) => root.join(t),
        None => root.join("target"),
    };
    let dir = target.join("lammps");
    let lmp = dir.join("venv/bin/lmp");
    if !lmp.is_file() {
        bail!(
            "{} is missing: run cargo xtask lammps-plugin first",
            lmp.display()
        );
    }
    let plugin = std::fs::canonicalize(plugin)
        .with_context(|| format!("the plugin {} is missing", plugin.display()))?;
    let version = check_plugin(&lmp, &plugin, &dir)?;
    Ok(Plugin {
        plugin,
        lmp,
        mpirun: dir.join("venv/bin/mpirun"),
        version,
        dir,
    })
}

pub fn run(args: Args) -> Result<ExitCode> {
    let p = build(&args.python, args.force)?;
    let report = json!({
        "plugin": p.plugin,
        "lmp": p.lmp,
        "mpirun": p.mpirun,
        "lammps_version": p.version,
    });
    println!("{report}");
    Ok(ExitCode::SUCCESS)
}
