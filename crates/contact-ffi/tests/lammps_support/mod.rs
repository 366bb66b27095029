//! What the LAMMPS tests share: the plugin's set-up (`cargo xtask lammps-plugin`'s JSON, named by
//! `ANISO_DEM_LAMMPS_PLUGIN`), running an input on some MPI ranks, and reading `dump custom`
//! files by column name.

#![allow(dead_code)] // each test file uses its part

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The paths `cargo xtask lammps-plugin` prints.
pub struct Setup {
    pub plugin: PathBuf,
    pub lmp: PathBuf,
    pub mpirun: PathBuf,
}

/// The set-up named by `ANISO_DEM_LAMMPS_PLUGIN`, or None (saying why) when it is not set.
pub fn setup() -> Option<Setup> {
    let Some(json) = std::env::var_os("ANISO_DEM_LAMMPS_PLUGIN") else {
        eprintln!(
            "skipped: ANISO_DEM_LAMMPS_PLUGIN is not set (point it at the JSON printed by \
             `cargo xtask lammps-plugin`)"
        );
        return None;
    };
    let text = std::fs::read_to_string(&json)
        .unwrap_or_else(|e| panic!("ANISO_DEM_LAMMPS_PLUGIN={json:?}: cannot read it: {e}"));
    let v: serde_json::Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("ANISO_DEM_LAMMPS_PLUGIN={json:?}: not JSON ({e}): {text}"));
    let path = |key: &str| -> PathBuf {
        v[key]
            .as_str()
            .map(PathBuf::from)
            .unwrap_or_else(|| panic!("{json:?} has no string \"{key}\": {text}"))
    };
    Some(Setup {
        plugin: path("plugin"),
        lmp: path("lmp"),
        mpirun: path("mpirun"),
    })
}

impl Setup {
    /// `lmp` on one rank, or the wheel's `mpirun -np ranks lmp`.
    pub fn command(&self, ranks: usize) -> Command {
        if ranks == 1 {
            Command::new(&self.lmp)
        } else {
            let mut c = Command::new(&self.mpirun);
            c.arg("-np").arg(ranks.to_string()).arg(&self.lmp);
            c
        }
    }

    /// Runs `input` in `dir` on `ranks` ranks with `-var plugin PATH` and the given variables;
    /// panics with LAMMPS's output if it fails.
    pub fn run(&self, input: &Path, ranks: usize, dir: &Path, vars: &[(&str, String)], tag: &str) {
        let mut cmd = self.command(ranks);
        cmd.current_dir(dir)
            .args(["-log", "none", "-nocite", "-screen", "none", "-in"])
            .arg(input)
            .arg("-var")
            .arg("plugin")
            .arg(&self.plugin);
        for (k, v) in vars {
            cmd.arg("-var").arg(k).arg(v);
        }
        let out = cmd.output().expect("cannot start LAMMPS");
        assert!(
            out.status.success(),
            "{tag}: LAMMPS failed ({}): {cmd:?}\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// One snapshot of a `dump custom` file: its step and each column by name, rows in the dump's
/// order (`dump_modify sort id` makes that the id order).
pub struct Frame {
    pub step: u64,
    pub columns: HashMap<String, Vec<f64>>,
}

impl Frame {
    /// The column `name`; panics naming the columns there are.
    pub fn col(&self, name: &str) -> &[f64] {
        self.columns.get(name).unwrap_or_else(|| {
            panic!(
                "no column {name} in the dump of step {} (columns: {:?})",
                self.step,
                self.columns.keys().collect::<Vec<_>>()
            )
        })
    }

    /// Three columns as vectors, e.g. `("x", "y", "z")`.
    pub fn vec3(&self, names: [&str; 3]) -> Vec<glam::DVec3> {
        let [a, b, c] = names.map(|n| self.col(n));
        (0..a.len())
            .map(|k| glam::DVec3::new(a[k], b[k], c[k]))
            .collect()
    }

    pub fn len(&self) -> usize {
        self.columns.values().next().map_or(0, Vec::len)
    }
}

/// Every snapshot of a `dump custom` file.
pub fn read_frames(dump: &Path) -> Vec<Frame> {
    let text = std::fs::read_to_string(dump)
        .unwrap_or_else(|e| panic!("cannot read the dump {dump:?}: {e}"));
    let mut frames = vec![];
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        if line != "ITEM: TIMESTEP" {
            continue;
        }
        let step = lines.next().unwrap().trim().parse().unwrap();
        let names: Vec<String> = loop {
            let l = lines.next().expect("a dump frame without ITEM: ATOMS");
            if let Some(rest) = l.strip_prefix("ITEM: ATOMS ") {
                break rest.split_whitespace().map(String::from).collect();
            }
        };
        let mut cols = vec![vec![]; names.len()];
        while let Some(l) = lines.peek() {
            if l.starts_with("ITEM:") {
                break;
            }
            for (c, t) in cols.iter_mut().zip(l.split_whitespace()) {
                c.push(
                    t.parse::<f64>()
                        .unwrap_or_else(|e| panic!("{dump:?}: {l:?}: {e}")),
                );
            }
            lines.next();
        }
        frames.push(Frame {
            step,
            columns: names.into_iter().zip(cols).collect(),
        });
    }
    frames
}
