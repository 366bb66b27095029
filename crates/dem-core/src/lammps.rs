//! Reader of LAMMPS data files with `atom_style sphere` (columns: id type diameter density x y z),
//! an optional `Velocities` section (id vx vy vz), and the box bounds — how users bring their own
//! packings.
//!
//! The header may hold `N atoms`, `N atom types` and the bounds `lo hi xlo xhi` (likewise y, z),
//! each finite with lo < hi; a tilt line `xy xz yz` is accepted only with all three tilts zero
//! (this reader has no triclinic boxes). The sections read are [`SECTIONS`]; [`IGNORED_SECTIONS`]
//! are skipped on purpose (for `atom_style sphere` each atom's mass comes from its own diameter
//! and density, and coefficients belong to the input script); any other section, or any other
//! header line, is an error naming its line, so that a misspelt section is not skipped. Atom ids
//! are distinct, every velocity belongs to an atom, and every value is finite. Errors name the
//! line and, for an atom, its id in the file.

use glam::DVec3;

use crate::error::DemError;

/// The sections this reader reads.
pub const SECTIONS: &[&str] = &["Atoms", "Velocities"];

/// The sections this reader skips on purpose: per-type masses (unused with `atom_style sphere`,
/// whose per-atom density and diameter are in `Atoms`) and force-field coefficients.
pub const IGNORED_SECTIONS: &[&str] = &["Masses", "Pair Coeffs", "PairIJ Coeffs"];

/// The content of a data file, sorted by atom id: entry k of every array belongs to the atom
/// whose id in the file is `id[k]` (name it so in errors about that atom, whatever order its
/// particle is given later).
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

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Header,
    Atoms,
    Velocities,
    Ignored,
}

struct Atom {
    id: u64,
    line: usize,
    ty: u32,
    diameter: f64,
    density: f64,
    position: DVec3,
}

pub fn parse(text: &str) -> Result<DataFile, DemError> {
    let err = |line: usize, message: String| DemError::DataFile { line, message };
    let mut natoms = None;
    // Each bound and the line that set it.
    let mut bounds: [Option<(f64, f64)>; 3] = [None; 3];
    let mut atoms: Vec<Atom> = vec![];
    let mut vels: Vec<(u64, usize, DVec3)> = vec![];
    let mut section = Section::Header;
    let num = |t: &str, line: usize, what: &str| {
        let v = t
            .parse::<f64>()
            .map_err(|e| err(line, format!("{what} {t:?}: {e}")))?;
        if !v.is_finite() {
            return Err(err(line, format!("{what} {t:?} is not finite")));
        }
        Ok(v)
    };
    let vec3 = |t: &[&str], line: usize, what: &str| -> Result<DVec3, DemError> {
        Ok(DVec3::new(
            num(t[0], line, &format!("{what} x"))?,
            num(t[1], line, &format!("{what} y"))?,
            num(t[2], line, &format!("{what} z"))?,
        ))
    };
    let id_of = |t: &str, line: usize| {
        t.parse::<u64>()
            .map_err(|e| err(line, format!("atom id {t:?}: {e}")))
    };
    // The first line is a title.
    for (k, raw) in text.lines().enumerate().skip(1) {
        let ln = k + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let t: Vec<&str> = line.split_whitespace().collect();
        if t[0].chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
            // A section keyword (possibly of two words, "Pair Coeffs").
            let name = t.join(" ");
            section = match name.as_str() {
                "Atoms" => {
                    // The style hint is a comment: "Atoms # sphere".
                    let style = raw.split('#').nth(1).map(str::trim).unwrap_or("sphere");
                    if style != "sphere" {
                        return Err(err(
                            ln,
                            format!("atom style {style:?}; only `sphere` is supported"),
                        ));
                    }
                    Section::Atoms
                }
                "Velocities" => Section::Velocities,
                n if IGNORED_SECTIONS.contains(&n) => Section::Ignored,
                n => {
                    return Err(err(
                        ln,
                        format!(
                            "unknown section {n:?}: this reader reads {} and skips {}",
                            SECTIONS.join(", "),
                            IGNORED_SECTIONS.join(", ")
                        ),
                    ))
                }
            };
            continue;
        }
        match section {
            Section::Header => match t.as_slice() {
                [n, "atoms"] => {
                    natoms = Some(
                        n.parse::<usize>()
                            .map_err(|e| err(ln, format!("atom count {n:?}: {e}")))?,
                    )
                }
                [n, "atom", "types"] => {
                    n.parse::<u32>()
                        .map_err(|e| err(ln, format!("atom type count {n:?}: {e}")))?;
                }
                [a, b, lo_name, hi_name]
                    if matches!(
                        (*lo_name, *hi_name),
                        ("xlo", "xhi") | ("ylo", "yhi") | ("zlo", "zhi")
                    ) =>
                {
                    let axis = match *lo_name {
                        "xlo" => 0,
                        "ylo" => 1,
                        _ => 2,
                    };
                    let (lo, hi) = (num(a, ln, lo_name)?, num(b, ln, hi_name)?);
                    if lo >= hi {
                        return Err(err(
                            ln,
                            format!("box bounds {lo} {hi}: {lo_name} must be below {hi_name}"),
                        ));
                    }
                    if bounds[axis].is_some() {
                        return Err(err(ln, format!("a second `{lo_name} {hi_name}` line")));
                    }
                    bounds[axis] = Some((lo, hi));
                }
                [a, b, c, "xy", "xz", "yz"] => {
                    let tilt = [num(a, ln, "xy")?, num(b, ln, "xz")?, num(c, ln, "yz")?];
                    if tilt != [0.0; 3] {
                        return Err(err(
                            ln,
                            format!(
                                "triclinic box (tilts {line:?}): only orthogonal boxes are \
                                 supported"
                            ),
                        ));
                    }
                }
                _ => {
                    return Err(err(
                        ln,
                        format!(
                            "unrecognised header line {line:?} (this reader knows `N atoms`, \
                             `N atom types`, `lo hi xlo xhi` (and y, z) and `xy xz yz`)"
                        ),
                    ))
                }
            },
            Section::Atoms => {
                if t.len() < 7 {
                    return Err(err(
                        ln,
                        format!(
                            "expected `id type diameter density x y z`, got {} columns in {line:?}",
                            t.len()
                        ),
                    ));
                }
                let id = id_of(t[0], ln)?;
                let at = |e: DemError| match e {
                    DemError::DataFile { line, message } => DemError::DataFile {
                        line,
                        message: format!("atom id {id}: {message}"),
                    },
                    e => e,
                };
                let ty = t[1]
                    .parse::<u32>()
                    .map_err(|e| err(ln, format!("atom type {:?}: {e}", t[1])))
                    .map_err(at)?;
                let diameter = num(t[2], ln, "diameter").map_err(at)?;
                let density = num(t[3], ln, "density").map_err(at)?;
                if !(diameter > 0.0 && density > 0.0) {
                    return Err(at(err(
                        ln,
                        format!("diameter {diameter} and density {density} must be positive"),
                    )));
                }
                let position = vec3(&t[4..7], ln, "position").map_err(at)?;
                atoms.push(Atom {
                    id,
                    line: ln,
                    ty,
                    diameter,
                    density,
                    position,
                });
            }
            Section::Velocities => {
                if t.len() < 4 {
                    return Err(err(ln, format!("expected `id vx vy vz`, got {line:?}")));
                }
                let id = id_of(t[0], ln)?;
                let v = vec3(&t[1..4], ln, "velocity").map_err(|e| match e {
                    DemError::DataFile { line, message } => DemError::DataFile {
                        line,
                        message: format!("atom id {id}: {message}"),
                    },
                    e => e,
                })?;
                vels.push((id, ln, v));
            }
            Section::Ignored => {}
        }
    }
    let n = natoms.ok_or_else(|| err(0, "no `N atoms` line in the header".into()))?;
    let mut lo = DVec3::ZERO;
    let mut hi = DVec3::ZERO;
    for (axis, b) in bounds.iter().enumerate() {
        let name = ["xlo xhi", "ylo yhi", "zlo zhi"][axis];
        let (l, h) = b.ok_or_else(|| err(0, format!("no `{name}` line in the header")))?;
        lo[axis] = l;
        hi[axis] = h;
    }
    if atoms.len() != n {
        return Err(err(
            0,
            format!(
                "the header announces {n} atoms, the Atoms section has {}",
                atoms.len()
            ),
        ));
    }
    atoms.sort_by_key(|a| a.id);
    for w in atoms.windows(2) {
        if w[0].id == w[1].id {
            let (first, second) = (w[0].line.min(w[1].line), w[0].line.max(w[1].line));
            return Err(err(
                second,
                format!("atom id {} again (first on line {first})", w[0].id),
            ));
        }
    }
    vels.sort_by_key(|v| v.0);
    for w in vels.windows(2) {
        if w[0].0 == w[1].0 {
            let (first, second) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
            return Err(err(
                second,
                format!(
                    "a second velocity for atom id {} (first on line {first})",
                    w[0].0
                ),
            ));
        }
    }
    let mut velocity = vec![DVec3::ZERO; n];
    for &(id, line, v) in &vels {
        match atoms.binary_search_by_key(&id, |a| a.id) {
            Ok(k) => velocity[k] = v,
            Err(_) => {
                return Err(err(
                    line,
                    format!("velocity for atom id {id}, which is not in the Atoms section"),
                ))
            }
        }
    }
    if !vels.is_empty() && vels.len() != n {
        let missing = atoms
            .iter()
            .find(|a| vels.binary_search_by_key(&a.id, |v| v.0).is_err())
            .map_or(0, |a| a.id);
        return Err(err(
            0,
            format!(
                "{} velocities for {n} atoms (none for atom id {missing})",
                vels.len()
            ),
        ));
    }
    Ok(DataFile {
        lo,
        hi,
        id: atoms.iter().map(|a| a.id).collect(),
        atom_type: atoms.iter().map(|a| a.ty).collect(),
        diameter: atoms.iter().map(|a| a.diameter).collect(),
        density: atoms.iter().map(|a| a.density).collect(),
        position: atoms.iter().map(|a| a.position).collect(),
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

    /// The error of `text` with `from` replaced by `to`, which must name `line` and contain
    /// every one of `words`.
    fn fails(text: &str, from: &str, to: &str, line: usize, words: &[&str]) {
        assert!(text.contains(from), "{from:?}");
        let e = parse(&text.replacen(from, to, 1)).unwrap_err();
        assert!(
            matches!(e, DemError::DataFile { line: l, .. } if l == line),
            "{from:?} -> {to:?}: {e}"
        );
        let m = e.to_string();
        for w in words {
            assert!(m.contains(w), "{from:?} -> {to:?}: {m}");
        }
    }

    const GOOD: &str = "LAMMPS data\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 2 zlo zhi\n\nAtoms # sphere\n\n2 1 0.01 5680 0.5 0.5 0.2\n1 1 0.02 5680 0.1 0.1 0.1\n\nVelocities\n\n1 0 0 -1\n2 0 0 0\n";

    #[test]
    fn rejects_triclinic_boxes_unknown_sections_bad_bounds_and_ids_by_line() {
        let good = parse(GOOD).unwrap();
        // A zero tilt is an orthogonal box; Masses and coefficients are skipped.
        let extra = GOOD
            .replace("0 2 zlo zhi\n", "0 2 zlo zhi\n0 0 0 xy xz yz\n")
            .replace(
                "Atoms # sphere",
                "Masses\n\n1 3.5\n\nPair Coeffs # granular\n\n1 1 hertz\n\nAtoms # sphere",
            );
        assert_eq!(parse(&extra).unwrap(), good);
        fails(
            GOOD,
            "0 2 zlo zhi\n",
            "0 2 zlo zhi\n0.1 0 0 xy xz yz\n",
            8,
            &["triclinic", "0.1 0 0"],
        );
        fails(
            GOOD,
            "Velocities",
            "Velocity",
            14,
            &["\"Velocity\"", "Atoms, Velocities", "Masses"],
        );
        fails(
            GOOD,
            "Atoms # sphere",
            "Bonds\n\n1 1 1 2\n\nAtoms # sphere",
            9,
            &["\"Bonds\""],
        );
        fails(
            GOOD,
            "0 1 ylo yhi",
            "0 nan ylo yhi",
            6,
            &["yhi", "nan", "not finite"],
        );
        fails(
            GOOD,
            "0 1 ylo yhi",
            "1 0 ylo yhi",
            6,
            &["ylo must be below yhi"],
        );
        fails(GOOD, "0 1 ylo yhi\n", "", 0, &["ylo yhi"]);
        fails(
            GOOD,
            "1 atom types",
            "1 atom typos",
            4,
            &["\"1 atom typos\""],
        );
        fails(
            GOOD,
            "1 1 0.02",
            "2 1 0.02",
            12,
            &["atom id 2 again", "line 11"],
        );
        fails(
            GOOD,
            "1 0 0 -1",
            "3 0 0 -1",
            16,
            &["atom id 3", "not in the Atoms"],
        );
        fails(
            GOOD,
            "2 0 0 0",
            "1 0 0 0",
            17,
            &["second velocity for atom id 1", "line 16"],
        );
        fails(
            GOOD,
            "2 0 0 0\n",
            "",
            0,
            &["1 velocities for 2 atoms", "atom id 2"],
        );
        fails(
            GOOD,
            "0.5 0.5 0.2",
            "0.5 inf 0.2",
            11,
            &["atom id 2", "position y", "inf"],
        );
        fails(
            GOOD,
            "0 0 -1",
            "0 NaN -1",
            16,
            &["atom id 1", "velocity y", "NaN"],
        );
        fails(GOOD, "0.01 5680", "0.01 inf", 11, &["atom id 2", "density"]);
    }
}
