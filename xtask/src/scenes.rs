//! The benchmark scenes of `cargo xtask compare-lammps --scene`, written as LAMMPS data files
//! (`atom_style sphere`) that both engines read, so that they start from the same state to the
//! last digit:
//!
//! - `settled`: the settled packing of `../shared/bench/pack10k.data.gz`, where contacts hardly
//!   change (the modulus reuse almost never refreshes, the list almost never rebuilds);
//! - `shaken`: the same packing with every velocity component drawn uniformly from ±0.3 m/s
//!   (a fixed-seed draw in atom-id order), so contacts open, close and their normals turn every
//!   step;
//! - `pour`: the loose state the packing was settled from (`gen_loose.py`, 10 000 spheres on a
//!   jittered lattice above the floor) thrown down at 1 m/s on top of its own ±0.1 m/s, so the
//!   grains fall, collide and land, and the Verlet list rebuilds every few hundred steps.
//!
//! Larger sizes tile the 10 000-sphere scene in the periodic plane (as `tile.py` does): 100 000 is
//! 5 × 2 tiles, 1 000 000 is 10 × 10. The top of the box is raised by 5 cm so that no grain leaves
//! it during a benchmark (LAMMPS's fixed z boundary loses atoms that do).
//!
//! The same scenes also come as data files of `atom_style bpm/sphere` (a molecule id of 0 per
//! atom, otherwise the same numbers), the atom style of `pair_style aniso/hertz`
//! (`cargo xtask lammps-speed`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use contact_table::random::XorShift64;
use dem_core::lammps::DataFile;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Scene {
    Settled,
    Shaken,
    Pour,
}

impl Scene {
    fn name(self) -> &'static str {
        match self {
            Scene::Settled => "settled",
            Scene::Shaken => "shaken",
            Scene::Pour => "pour",
        }
    }
}

/// The atom style a scene's data file is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtomStyle {
    /// `atom_style sphere`: id type diameter density x y z.
    Sphere,
    /// `atom_style bpm/sphere`: id molecule type diameter density x y z (molecule 0).
    BpmSphere,
}

/// The (nx, ny) tiling of the 10 000-sphere scene for `particles` spheres.
fn tiling(particles: usize) -> Result<(usize, usize)> {
    Ok(match particles {
        10_000 => (1, 1),
        100_000 => (5, 2),
        1_000_000 => (10, 10),
        n => bail!("--size {n}: the scenes come in 10000, 100000 and 1000000 spheres"),
    })
}

/// The data file of `scene` at `particles` spheres in `dir` (written once; an existing file is
/// reused), from the benchmark inputs in `bench` (`pack10k.data.gz`, `gen_loose.py`).
pub fn prepare(scene: Scene, particles: usize, bench: &Path, dir: &Path) -> Result<PathBuf> {
    prepare_as(scene, particles, bench, dir, AtomStyle::Sphere)
}

/// [`prepare`] for the atom style `style` (`<scene><k>k.data` for `sphere`,
/// `<scene><k>k-bpm.data` for `bpm/sphere`).
pub fn prepare_as(
    scene: Scene,
    particles: usize,
    bench: &Path,
    dir: &Path,
    style: AtomStyle,
) -> Result<PathBuf> {
    let (nx, ny) = tiling(particles)?;
    let suffix = match style {
        AtomStyle::Sphere => "",
        AtomStyle::BpmSphere => "-bpm",
    };
    let path = dir.join(format!(
        "{}{}k{suffix}.data",
        scene.name(),
        particles / 1000
    ));
    if path.is_file() {
        return Ok(path);
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let base = match scene {
        Scene::Settled | Scene::Shaken => {
            let gz = bench.join("pack10k.data.gz");
            let out = std::process::Command::new("gzip")
                .arg("-dc")
                .arg(&gz)
                .output()
                .with_context(|| format!("running gzip -dc {}", gz.display()))?;
            if !out.status.success() {
                bail!(
                    "gzip -dc {}: {}",
                    gz.display(),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            String::from_utf8(out.stdout).context("pack10k.data is not UTF-8")?
        }
        Scene::Pour => {
            let script = bench.join("gen_loose.py");
            let tmp = dir.join(format!(".loose10k-{}.data", std::process::id()));
            let status = std::process::Command::new("python3")
                .arg(&script)
                .args(["10000", "0.2", "12345"])
                .arg(&tmp)
                .stdout(std::process::Stdio::null())
                .status()
                .with_context(|| format!("running python3 {}", script.display()))?;
            if !status.success() {
                bail!("python3 {} failed ({status})", script.display());
            }
            let text = std::fs::read_to_string(&tmp)?;
            std::fs::remove_file(&tmp)?;
            text
        }
    };
    let mut d = dem_core::lammps::parse(&base).context("the benchmark's data file")?;
    match scene {
        Scene::Settled => {}
        Scene::Shaken => {
            let mut rng = XorShift64::new(0x5eed_0003);
            for v in &mut d.velocity {
                *v = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.3;
            }
        }
        Scene::Pour => {
            for v in &mut d.velocity {
                v.z -= 1.0;
            }
        }
    }
    d.hi.z += 0.05;
    let d = tiled(&d, nx, ny);
    let title = format!("aniso-dem benchmark scene {}", scene.name());
    let text = to_data_text(&d, &title, style);
    scenarios::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// `d` repeated nx × ny times in the x–y plane (ids renumbered from 1, copy by copy).
fn tiled(d: &DataFile, nx: usize, ny: usize) -> DataFile {
    let l = d.hi - d.lo;
    let mut t = DataFile {
        lo: d.lo,
        hi: DVec3::new(d.lo.x + nx as f64 * l.x, d.lo.y + ny as f64 * l.y, d.hi.z),
        id: vec![],
        atom_type: vec![],
        diameter: vec![],
        density: vec![],
        position: vec![],
        velocity: vec![],
    };
    for iy in 0..ny {
        for ix in 0..nx {
            let shift = DVec3::new(ix as f64 * l.x, iy as f64 * l.y, 0.0);
            for k in 0..d.id.len() {
                t.id.push(t.id.len() as u64 + 1);
                t.atom_type.push(d.atom_type[k]);
                t.diameter.push(d.diameter[k]);
                t.density.push(d.density[k]);
                t.position.push(d.position[k] + shift);
                t.velocity.push(d.velocity[k]);
            }
        }
    }
    t
}

/// A data file LAMMPS's `read_data` and [`dem_core::lammps::parse`] read back to the same bits
/// (Rust's shortest round-trip form of every number).
fn to_data_text(d: &DataFile, title: &str, style: AtomStyle) -> String {
    let types = d.atom_type.iter().copied().max().unwrap_or(1);
    let mut s = format!("{title}\n\n{} atoms\n{types} atom types\n\n", d.id.len());
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{:?} {:?} {name}lo {name}hi", d.lo[a], d.hi[a]);
    }
    let (header, molecule) = match style {
        AtomStyle::Sphere => ("sphere", ""),
        AtomStyle::BpmSphere => ("bpm/sphere", " 0"),
    };
    let _ = write!(s, "\nAtoms # {header}\n\n");
    for k in 0..d.id.len() {
        let p = d.position[k];
        let _ = writeln!(
            s,
            "{}{molecule} {} {:?} {:?} {:?} {:?} {:?}",
            d.id[k], d.atom_type[k], d.diameter[k], d.density[k], p.x, p.y, p.z
        );
    }
    s.push_str("\nVelocities\n\n");
    for k in 0..d.id.len() {
        let v = d.velocity[k];
        let _ = writeln!(s, "{} {:?} {:?} {:?} 0 0 0", d.id[k], v.x, v.y, v.z);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written file reads back to the same bits, and tiling keeps every particle's
    /// neighbourhood: the copy of a particle sits one box length away, with the same velocity.
    #[test]
    fn data_text_round_trips_and_tiles_shift_by_the_box() {
        let d = DataFile {
            lo: DVec3::new(0.0, -0.1, 0.0),
            hi: DVec3::new(0.2, 0.1, 0.3),
            id: vec![4, 9],
            atom_type: vec![1, 1],
            diameter: vec![0.01, 0.011],
            density: vec![5680.0, 5680.0],
            position: vec![
                DVec3::new(0.1 / 3.0, 0.0, 0.005),
                DVec3::new(0.19, 0.07, 1e-2),
            ],
            velocity: vec![DVec3::new(0.3 * 0.7, -1.0 / 7.0, 0.0), DVec3::ZERO],
        };
        let back = dem_core::lammps::parse(&to_data_text(&d, "t", AtomStyle::Sphere)).unwrap();
        assert_eq!(back, d);
        // bpm/sphere: the same lines with a molecule id of 0 after the atom id.
        let bpm = to_data_text(&d, "t", AtomStyle::BpmSphere);
        assert!(bpm.contains("Atoms # bpm/sphere"), "{bpm}");
        let line = bpm.lines().find(|l| l.starts_with("9 ")).unwrap();
        assert_eq!(line, "9 0 1 0.011 5680.0 0.19 0.07 0.01");
        let t = tiled(&d, 3, 2);
        assert_eq!(t.id, vec![1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]);
        assert!(
            (t.hi - DVec3::new(0.6, 0.3, 0.3)).abs().max_element() < 1e-15,
            "{}",
            t.hi
        );
        // Tiles run x fastest: particle 1 of tile (ix, iy) = (1, 1) is entry (1 · 3 + 1) · 2 + 1.
        let shift = t.position[9] - d.position[1];
        assert!(
            (shift - DVec3::new(0.2, 0.2, 0.0)).abs().max_element() < 1e-15,
            "{shift}"
        );
        assert_eq!(t.velocity[11], d.velocity[1]);
    }
}
