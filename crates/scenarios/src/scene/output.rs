//! A run's text outputs, as plain writers: `final.data` (a LAMMPS `atom_style sphere` data file
//! of the state, full precision), `final_orientations.txt` (the crystal orientations, which that
//! style cannot hold), `final_wall_forces.csv` (each wall's force on each particle it touches) and
//! the rows of `thermo.csv`. Every f64 is printed with `{:e}`, the
//! shortest decimal that reads back to the same number.

use std::io::{self, Write};

use dem_core::{Wall, WallMotion, World};

use super::build::BuiltScene;

/// The header of `thermo.csv`: step, time (s), kinetic and elastic energy (J), pairs in contact,
/// each wall's force (N, three components) and, for a moving wall, its point (m), and the
/// largest overlap over the radius of the particle having it.
pub fn thermo_header(walls: &[Wall]) -> String {
    let mut h = String::from("step,time_s,kinetic_j,elastic_j,contact_pairs");
    for (k, w) in walls.iter().enumerate() {
        for c in ["x", "y", "z"] {
            h.push_str(&format!(",wall{}_f{c}_n", k + 1));
        }
        if w.motion != WallMotion::Fixed {
            for c in ["x", "y", "z"] {
                h.push_str(&format!(",wall{}_{c}_m", k + 1));
            }
        }
    }
    h.push_str(",max_overlap_over_radius\n");
    h
}

/// One `thermo.csv` row of the world's current state.
pub fn thermo_row(w: &World) -> String {
    let (overlap, i) = w.max_overlap();
    let ratio = if w.particles().is_empty() {
        0.0
    } else {
        overlap / w.particles().radius[i]
    };
    let mut r = format!(
        "{},{:e},{:e},{:e},{}",
        w.step(),
        w.time(),
        w.kinetic_energy(),
        w.elastic_energy(),
        w.contact_pairs()
    );
    for (f, wall) in w.wall_force().iter().zip(w.walls()) {
        r.push_str(&format!(",{:e},{:e},{:e}", f.x, f.y, f.z));
        if wall.motion != WallMotion::Fixed {
            let p = wall.point_at(w.time());
            r.push_str(&format!(",{:e},{:e},{:e}", p.x, p.y, p.z));
        }
    }
    r.push_str(&format!(",{ratio:e}\n"));
    r
}

/// The step of a `thermo.csv` row (its first column), if it has one.
pub fn row_step(line: &str) -> Option<u64> {
    line.split(',').next()?.trim().parse().ok()
}

/// `final.data`: the world's state as a LAMMPS data file with `atom_style sphere` (`Atoms`
/// columns id type diameter density x y z; `Velocities` columns id vx vy vz wx wy wz), atoms by
/// increasing id. The box is the scene's; along an open axis it is widened to hold every
/// particle, since LAMMPS's `read_data` drops atoms outside a non-periodic box.
pub fn data_file(out: &mut impl Write, s: &BuiltScene) -> io::Result<()> {
    let w = &s.world;
    let p = w.particles();
    let n = p.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| s.ids[i]);
    let types = s.types.iter().copied().max().unwrap_or(1);
    writeln!(
        out,
        "LAMMPS data file (atom_style sphere, SI units) written by aniso-dem: step {}, time {:e} s",
        w.step(),
        w.time()
    )?;
    writeln!(out, "\n{n} atoms\n{types} atom types\n")?;
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let (mut lo, mut hi) = (s.lo[a], s.hi[a]);
        if !s.periodic[a] {
            for i in 0..n {
                lo = lo.min(p.position[i][a] - p.radius[i]);
                hi = hi.max(p.position[i][a] + p.radius[i]);
            }
        }
        writeln!(out, "{lo:e} {hi:e} {name}lo {name}hi")?;
    }
    writeln!(out, "\nAtoms # sphere\n")?;
    for &i in &order {
        let x = p.position[i];
        writeln!(
            out,
            "{} {} {:e} {:e} {:e} {:e} {:e}",
            s.ids[i],
            s.types[i],
            2.0 * p.radius[i],
            s.density[i],
            x.x,
            x.y,
            x.z
        )?;
    }
    writeln!(out, "\nVelocities\n")?;
    for &i in &order {
        let (v, o) = (p.velocity[i], p.angular_velocity[i]);
        writeln!(
            out,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            s.ids[i], v.x, v.y, v.z, o.x, o.y, o.z
        )?;
    }
    Ok(())
}

/// `final_orientations.txt`: `id w x y z` per atom by increasing id, the unit quaternion that
/// maps its crystal-frame components to global ones (the format `orientations = "file"` reads).
pub fn orientation_file(out: &mut impl Write, s: &BuiltScene) -> io::Result<()> {
    let p = s.world.particles();
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| s.ids[i]);
    writeln!(
        out,
        "# id w x y z: crystal orientation (crystal → global) of each atom of final.data, step {}",
        s.world.step()
    )?;
    for &i in &order {
        let q = p.orientation[i];
        writeln!(out, "{} {:e} {:e} {:e} {:e}", s.ids[i], q.w, q.x, q.y, q.z)?;
    }
    Ok(())
}

/// `final_wall_forces.csv`: `wall,id,fx_n,fy_n,fz_n`, the force each wall (1, 2, … in the
/// scene's order) exerts on each particle it touches at the last step, by wall and atom id.
pub fn wall_forces_file(out: &mut impl Write, s: &BuiltScene) -> io::Result<()> {
    let w = &s.world;
    let mut order: Vec<usize> = (0..w.particles().len()).collect();
    order.sort_by_key(|&i| s.ids[i]);
    writeln!(out, "wall,id,fx_n,fy_n,fz_n")?;
    for k in 0..w.walls().len() {
        let f = w.wall_contact_forces(k);
        for &i in &order {
            if f[i] != glam::DVec3::ZERO {
                let v = f[i];
                writeln!(out, "{},{},{:e},{:e},{:e}", k + 1, s.ids[i], v.x, v.y, v.z)?;
            }
        }
    }
    Ok(())
}
