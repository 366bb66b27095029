//! VTK XML files for ParaView, as plain writers over `std::io::Write`: an UnstructuredGrid
//! (`.vtu`, ASCII, full precision) of the particles as VTK_VERTEX cells with their point data,
//! one of the contact network as VTK_LINE cells with each pair's normal force, and the `.pvd`
//! collection that makes a series of snapshots open in ParaView as one time series.

use std::io::{self, Write};

use dem_core::{SimBox, World};
use glam::DVec3;

/// VTK cell types.
const VTK_VERTEX: u8 = 1;
const VTK_LINE: u8 = 3;

fn header(out: &mut impl Write, points: usize, cells: usize) -> io::Result<()> {
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(out, "<UnstructuredGrid>")?;
    writeln!(
        out,
        "<Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">"
    )
}

fn footer(out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

/// A Float64 data array of `components` per tuple; `{:e}` prints the shortest decimal that reads
/// back to the same f64.
fn array(
    out: &mut impl Write,
    name: &str,
    components: usize,
    values: impl Iterator<Item = f64>,
) -> io::Result<()> {
    writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">"
    )?;
    for (k, v) in values.enumerate() {
        let sep = if (k + 1) % components == 0 { '\n' } else { ' ' };
        write!(out, "{v:e}{sep}")?;
    }
    writeln!(out, "</DataArray>")
}

fn int_array(
    out: &mut impl Write,
    ty: &str,
    name: &str,
    values: impl Iterator<Item = u64>,
) -> io::Result<()> {
    writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    )?;
    for v in values {
        writeln!(out, "{v}")?;
    }
    writeln!(out, "</DataArray>")
}

fn points(out: &mut impl Write, x: &[DVec3]) -> io::Result<()> {
    writeln!(out, "<Points>")?;
    array(out, "Points", 3, x.iter().flat_map(|p| p.to_array()))?;
    writeln!(out, "</Points>")
}

fn vec3s<'a>(v: impl Iterator<Item = &'a DVec3> + 'a) -> impl Iterator<Item = f64> + 'a {
    v.flat_map(|p| p.to_array())
}

/// The particles of `w` at its current state: one vertex per particle, with point data `id`
/// (the input's atom id, `ids[i]`), `type`, `radius` (m), `velocity` (m/s), `orientation` (the
/// quaternion w, x, y, z mapping crystal to global components), `axis_x1`, `axis_x2`,
/// `axis_x3` (the crystal axes in global components), `force` (net force with gravity, N) and
/// `force_sum` (Σ_j |F_ij| over the contacts, N).
pub fn particles(out: &mut impl Write, w: &World, ids: &[u64], types: &[u32]) -> io::Result<()> {
    let p = w.particles();
    let n = p.len();
    header(out, n, n)?;
    points(out, &p.position)?;
    writeln!(out, "<Cells>")?;
    int_array(out, "Int64", "connectivity", 0..n as u64)?;
    int_array(out, "Int64", "offsets", 1..=n as u64)?;
    int_array(out, "UInt8", "types", (0..n).map(|_| VTK_VERTEX as u64))?;
    writeln!(out, "</Cells>")?;
    writeln!(out, "<PointData Scalars=\"radius\" Vectors=\"velocity\">")?;
    int_array(out, "Int64", "id", ids.iter().copied())?;
    int_array(out, "Int32", "type", types.iter().map(|&t| t as u64))?;
    array(out, "radius", 1, p.radius.iter().copied())?;
    array(out, "velocity", 3, vec3s(p.velocity.iter()))?;
    array(
        out,
        "orientation",
        4,
        p.orientation.iter().flat_map(|q| [q.w, q.x, q.y, q.z]),
    )?;
    for (k, name) in ["axis_x1", "axis_x2", "axis_x3"].iter().enumerate() {
        let axes: Vec<DVec3> = p.orientation.iter().map(|q| *q * DVec3::AXES[k]).collect();
        array(out, name, 3, vec3s(axes.iter()))?;
    }
    array(out, "force", 3, vec3s(w.force().iter()))?;
    array(out, "force_sum", 1, w.contact_force_sum().iter().copied())?;
    writeln!(out, "</PointData>")?;
    footer(out)
}

/// The contact network of `w`: a line between the centres of each pair in contact, with cell
/// data `force` (the pair's normal force magnitude, N) and point data `id`; `bx` is the world's
/// box. A pair touching
/// across a periodic seam is drawn from the first particle to the second's periodic image (an
/// extra point, whose `id` is the second particle's).
pub fn contacts(out: &mut impl Write, w: &World, bx: &SimBox, ids: &[u64]) -> io::Result<()> {
    let p = w.particles();
    let mut x = p.position.clone();
    let mut point_id: Vec<u64> = ids.to_vec();
    let mut lines: Vec<(usize, usize, f64)> = vec![];
    for (i, j, f) in w.pair_forces() {
        if f <= 0.0 {
            continue;
        }
        let (a, b) = (p.position[i], p.position[j]);
        let d = (b - a).length();
        let image = a + bx.delta(a, b);
        let end = if (image - b).length() > 1e-9 * d.max(f64::MIN_POSITIVE) {
            x.push(image);
            point_id.push(ids[j]);
            x.len() - 1
        } else {
            j
        };
        lines.push((i, end, f));
    }
    header(out, x.len(), lines.len())?;
    points(out, &x)?;
    writeln!(out, "<Cells>")?;
    int_array(
        out,
        "Int64",
        "connectivity",
        lines.iter().flat_map(|&(i, j, _)| [i as u64, j as u64]),
    )?;
    int_array(
        out,
        "Int64",
        "offsets",
        (1..=lines.len() as u64).map(|k| 2 * k),
    )?;
    int_array(out, "UInt8", "types", lines.iter().map(|_| VTK_LINE as u64))?;
    writeln!(out, "</Cells>")?;
    writeln!(out, "<PointData>")?;
    int_array(out, "Int64", "id", point_id.into_iter())?;
    writeln!(out, "</PointData>")?;
    writeln!(out, "<CellData Scalars=\"force\">")?;
    array(out, "force", 1, lines.iter().map(|&(_, _, f)| f))?;
    writeln!(out, "</CellData>")?;
    footer(out)
}

/// A `.pvd` collection: each snapshot's simulated time (s) and file name (relative to the
/// `.pvd`).
pub fn collection(out: &mut impl Write, entries: &[(f64, String)]) -> io::Result<()> {
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(out, "<VTKFile type=\"Collection\" version=\"1.0\">")?;
    writeln!(out, "<Collection>")?;
    for (t, file) in entries {
        writeln!(
            out,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        )?;
    }
    writeln!(out, "</Collection>\n</VTKFile>")
}

/// The entries of a `.pvd` written by [`collection`] (time and file of each `DataSet`), to carry
/// a series on across a restart; other lines are skipped.
pub fn read_collection(text: &str) -> Vec<(f64, String)> {
    let attr = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!("{name}=\""))? + name.len() + 2;
        let len = line[start..].find('"')?;
        Some(line[start..start + len].to_string())
    };
    text.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .filter_map(|l| {
            let t = attr(l, "timestep")?.parse().ok()?;
            Some((t, attr(l, "file")?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A collection written and read back gives the same times (to the bit) and files, which a
    /// restart relies on to carry a series on; other lines are skipped.
    #[test]
    fn a_collection_reads_back() {
        let entries = vec![
            (0.0, "particles_0000000000.vtu".to_string()),
            (
                1.000_000_000_000_000_2e-4,
                "particles_0000000100.vtu".into(),
            ),
            (0.1 + 0.2, "particles_0000000200.vtu".into()),
        ];
        let mut b = Vec::new();
        collection(&mut b, &entries).unwrap();
        let text = String::from_utf8(b).unwrap();
        assert_eq!(read_collection(&text), entries);
        assert!(read_collection("<VTKFile>\n<Collection>\n</Collection>").is_empty());
    }
}
