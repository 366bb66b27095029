//! Observers a scene attaches as it needs: a CSV time series, legacy-VTK snapshots for ParaView
//! (positions, radii, velocities, the crystal axes of each orientation and Σ_j |F_ij|), and the
//! contact list. Plain writers over `std::io::Write`; nothing here runs unless a scene calls it.

use std::io::Write;

use crate::world::World;

/// One row of the time series: time (s), kinetic, elastic and gravitational energy (J), and the
/// force each wall receives (N, z component of the first wall if any).
pub fn csv_header(out: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "time_s,step,kinetic_j,elastic_j,potential_j,wall0_fz_n,contact_pairs"
    )
}

pub fn csv_row(out: &mut impl Write, w: &World) -> std::io::Result<()> {
    let fz = w.wall_force().first().map_or(0.0, |f| f.z);
    writeln!(
        out,
        "{:.9e},{},{:.9e},{:.9e},{:.9e},{:.9e},{}",
        w.time(),
        w.step(),
        w.kinetic_energy(),
        w.elastic_energy(),
        w.potential_energy(),
        fz,
        w.contact_pairs()
    )
}

/// A legacy-VTK polydata snapshot (one vertex per particle) with point data `radius`,
/// `velocity`, `force_sum` (Σ_j |F_ij|, N) and the crystal axes `axis_x1`, `axis_x2`, `axis_x3`
/// (the body frame's unit vectors in global components), for glyphs in ParaView.
pub fn vtk_snapshot(out: &mut impl Write, w: &World) -> std::io::Result<()> {
    let p = w.particles();
    let n = p.len();
    writeln!(
        out,
        "# vtk DataFile Version 3.0\naniso-dem step {} t = {:e} s\nASCII\nDATASET POLYDATA",
        w.step(),
        w.time()
    )?;
    writeln!(out, "POINTS {n} double")?;
    for x in &p.position {
        writeln!(out, "{:e} {:e} {:e}", x.x, x.y, x.z)?;
    }
    writeln!(out, "VERTICES {n} {}", 2 * n)?;
    for i in 0..n {
        writeln!(out, "1 {i}")?;
    }
    writeln!(
        out,
        "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default"
    )?;
    for r in &p.radius {
        writeln!(out, "{r:e}")?;
    }
    writeln!(out, "SCALARS force_sum double 1\nLOOKUP_TABLE default")?;
    for f in w.contact_force_sum() {
        writeln!(out, "{f:e}")?;
    }
    writeln!(out, "VECTORS velocity double")?;
    for v in &p.velocity {
        writeln!(out, "{:e} {:e} {:e}", v.x, v.y, v.z)?;
    }
    for (k, name) in ["axis_x1", "axis_x2", "axis_x3"].iter().enumerate() {
        writeln!(out, "VECTORS {name} double")?;
        for q in &p.orientation {
            let a = *q * glam::DVec3::AXES[k];
            writeln!(out, "{:e} {:e} {:e}", a.x, a.y, a.z)?;
        }
    }
    Ok(())
}

/// The contact list: `i,j,force_n` for every pair in contact at the last step.
pub fn contact_list(out: &mut impl Write, w: &World) -> std::io::Result<()> {
    writeln!(out, "i,j,force_n")?;
    for (i, j, f) in w.pair_forces() {
        if f > 0.0 {
            writeln!(out, "{i},{j},{f:.9e}")?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MaterialModel, Params, Particles, SimBox, Sphere, Wall};
    use glam::DVec3;

    #[test]
    fn writers_produce_consistent_files() {
        let mut p = Particles::default();
        p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.00499), 0.01, 5680.0));
        p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.01498), 0.01, 5680.0));
        let bx = SimBox {
            lo: DVec3::splat(-1.0),
            hi: DVec3::splat(1.0),
            periodic: [false; 3],
        };
        let w = World::new(
            p,
            vec![MaterialModel::Isotropic { e_star: 2e11 }],
            vec![Wall::floor(0.0)],
            bx,
            Params::default(),
        )
        .unwrap();
        let mut v = Vec::new();
        vtk_snapshot(&mut v, &w).unwrap();
        let text = String::from_utf8(v).unwrap();
        assert!(
            text.starts_with("# vtk DataFile Version 3.0")
                && text.contains("POINTS 2 double")
                && text.contains("VECTORS axis_x3 double")
        );
        let mut c = Vec::new();
        contact_list(&mut c, &w).unwrap();
        let c = String::from_utf8(c).unwrap();
        assert_eq!(c.lines().count(), 2, "{c}");
        assert!(c.lines().nth(1).unwrap().starts_with("0,1,"));
        let mut s = Vec::new();
        csv_header(&mut s).unwrap();
        csv_row(&mut s, &w).unwrap();
        let s = String::from_utf8(s).unwrap();
        let row: Vec<&str> = s.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(row.len(), 7);
        assert!(
            row[5].parse::<f64>().unwrap() < 0.0,
            "the floor is pushed down"
        );
    }
}
