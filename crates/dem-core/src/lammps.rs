//! Reader of LAMMPS data files with `atom_style sphere` (columns: id type diameter density x y z),
//! an optional `Velocities` section (id vx vy vz), and the box bounds — how users bring their own
//! packings.

use glam::DVec3;

use crate::error::DemError;

/// The content of a data file, sorted by atom id.
#[derive(Clone, Debug, PartialEq)]
pub struct DataFile {
    pub lo: DVec3,
    pub hi: DVec3,
    pub id: Vec<u64>,
    pub atom_type: Vec<u32>,
    pub diameter: Vec<f64>,
    pub density: Vec<f64>,
    pub position: Vec<DVec3>,
    pub velocity: Vec<DVec3>,
}

pub fn parse(text: &str) -> Result<DataFile, DemError> {
    let err = |line: usize, message: String| DemError::DataFile { line, message };
    let mut natoms = None;
    let (mut lo, mut hi) = (DVec3::ZERO, DVec3::ZERO);
    let mut atoms: Vec<(u64, u32, f64, f64, DVec3)> = vec![];
    let mut vels: Vec<(u64, DVec3)> = vec![];
    let mut section = "";
    let lines: Vec<&str> = text.lines().collect();
    let num = |t: &str, line: usize| {
        t.parse::<f64>()
            .map_err(|e| err(line, format!("{t:?}: {e}")))
    };
    for (k, raw) in lines.iter().enumerate().skip(1) {
        let ln = k + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.as_slice() {
            [n, "atoms"] => natoms = Some(n.parse::<usize>().map_err(|e| err(ln, e.to_string()))?),
            [a, b, "xlo", "xhi"] => (lo.x, hi.x) = (num(a, ln)?, num(b, ln)?),
            [a, b, "ylo", "yhi"] => (lo.y, hi.y) = (num(a, ln)?, num(b, ln)?),
            [a, b, "zlo", "zhi"] => (lo.z, hi.z) = (num(a, ln)?, num(b, ln)?),
            ["Atoms"] => {
                // The style hint is a comment: "Atoms # sphere".
                let style = raw.split('#').nth(1).map(str::trim).unwrap_or("sphere");
                if style != "sphere" {
                    return Err(err(
                        ln,
                        format!("atom style {style:?}; only `sphere` is supported"),
                    ));
                }
                section = "atoms";
            }
            ["Velocities"] => section = "velocities",
            [w, ..] if w.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) => {
                section = "other"
            }
            _ => match section {
                "atoms" => {
                    if t.len() < 7 {
                        return Err(err(
                            ln,
                            format!(
                                "expected `id type diameter density x y z`, got {} columns",
                                t.len()
                            ),
                        ));
                    }
                    let id = t[0].parse::<u64>().map_err(|e| err(ln, e.to_string()))?;
                    let ty = t[1].parse::<u32>().map_err(|e| err(ln, e.to_string()))?;
                    let (d, rho) = (num(t[2], ln)?, num(t[3], ln)?);
                    if !(d > 0.0 && rho > 0.0) {
                        return Err(err(
                            ln,
                            format!("diameter {d} and density {rho} must be positive"),
                        ));
                    }
                    let p = DVec3::new(num(t[4], ln)?, num(t[5], ln)?, num(t[6], ln)?);
                    atoms.push((id, ty, d, rho, p));
                }
                "velocities" => {
                    if t.len() < 4 {
                        return Err(err(ln, "expected `id vx vy vz`".into()));
                    }
                    let id = t[0].parse::<u64>().map_err(|e| err(ln, e.to_string()))?;
                    vels.push((
                        id,
                        DVec3::new(num(t[1], ln)?, num(t[2], ln)?, num(t[3], ln)?),
                    ));
                }
                _ => {}
            },
        }
    }
    let n = natoms.ok_or_else(|| err(0, "no `N atoms` line in the header".into()))?;
    if atoms.len() != n {
        return Err(err(
            0,
            format!(
                "the header announces {n} atoms, the Atoms section has {}",
                atoms.len()
            ),
        ));
    }
    atoms.sort_by_key(|a| a.0);
    vels.sort_by_key(|v| v.0);
    let mut velocity = vec![DVec3::ZERO; n];
    if !vels.is_empty() {
        if vels.len() != n {
            return Err(err(0, format!("{} velocities for {n} atoms", vels.len())));
        }
        for (k, (id, v)) in vels.into_iter().enumerate() {
            if id != atoms[k].0 {
                return Err(err(0, format!("velocity for unknown atom id {id}")));
            }
            velocity[k] = v;
        }
    }
    Ok(DataFile {
        lo,
        hi,
        id: atoms.iter().map(|a| a.0).collect(),
        atom_type: atoms.iter().map(|a| a.1).collect(),
        diameter: atoms.iter().map(|a| a.2).collect(),
        density: atoms.iter().map(|a| a.3).collect(),
        position: atoms.iter().map(|a| a.4).collect(),
        velocity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sphere_data_with_velocities_and_rejects_bad_files() {
        let text = "LAMMPS data\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 2 zlo zhi\n\nAtoms # sphere\n\n2 1 0.01 5680 0.5 0.5 0.2\n1 1 0.02 5680 0.1 0.1 0.1\n\nVelocities\n\n1 0 0 -1\n2 0 0 0\n";
        let d = parse(text).unwrap();
        assert_eq!(d.id, vec![1, 2]);
        assert_eq!(d.diameter, vec![0.02, 0.01]);
        assert_eq!(d.velocity[0], DVec3::new(0.0, 0.0, -1.0));
        assert_eq!(d.hi, DVec3::new(1.0, 1.0, 2.0));
        assert!(parse(&text.replace("2 atoms", "3 atoms")).is_err());
        assert!(parse(&text.replace("0.01 5680", "-0.01 5680")).is_err());
        assert!(parse(&text.replace("Atoms # sphere", "Atoms # atomic")).is_err());
        let e = parse(&text.replace("0.5 0.5 0.2", "0.5 x 0.2"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 11"), "{e}");
    }
}
