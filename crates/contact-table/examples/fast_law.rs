//! The fast contact law from Rust, start to finish:
//!
//! 1. find a material's table (the committed one, or one in `$ANISO_DEM_TABLES`) and check it
//!    against its material;
//! 2. compute the composite modulus (eq 40) of one contact, of a batch of contacts (f64, the same
//!    bits) and of the same batch in single precision;
//! 3. turn the modulus into the spherical Hertz force and stiffness (eq 41).
//!
//! Run: `cargo run --release -p contact-table --example fast_law`.
use aniso_elastic::Material;
use contact_table::batch::{composite_moduli, composite_moduli_f32};
use contact_table::law::{composite_modulus, crystal_from_global, sphere_force};
use contact_table::{Law, TableStore};
use glam::{DMat3, DQuat, DVec3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A table file is checked against the material that uses it: a table of another material or
    // law, or a damaged file, is an error here rather than a wrong force later.
    let zirconia = Material::builtin("zirconia").ok_or("zirconia is built in")?;
    let (table, path) = TableStore::new().load_existing(&zirconia, Law::Truncated)?;
    println!(
        "{}: {:?}, {} KiB of cell polynomials",
        path.display(),
        table.grid(),
        table.lookup_memory_bytes() / 1024
    );

    // Bodies' orientations: unit quaternions mapping crystal to global axes (App. G). The law
    // takes the crystal-from-global matrices Rᵀ (eq 62 transposed; eq 60a: n^X = Rᵀ n), built
    // once per body; a quaternion that is not of unit length is an error.
    let orientations = [
        DQuat::IDENTITY,
        DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        DQuat::from_axis_angle(DVec3::Y, 1.9),
    ];
    let rt = orientations
        .iter()
        .map(|q| crystal_from_global(*q))
        .collect::<Result<Vec<DMat3>, _>>()?;

    // Two spheres of radius 5 mm (composite radius 2.5 mm) overlapping by 1 µm along n.
    let (r_eff, delta) = (2.5e-3, 1e-6);
    let n = DVec3::new(0.3, -0.5, 0.8).normalize();
    let e = composite_modulus(&table, &rt[0], Some((&table, &rt[1])), n);
    let (force, stiffness) = sphere_force(e, r_eff, delta);
    println!(
        "one contact: E* = {:.4} GPa, F = {force:.4} N, dF/dδ = {stiffness:.4e} N/m",
        e / 1e9
    );
    // The same sphere against a rigid wall: the wall adds no compliance.
    let e_wall = composite_modulus(&table, &rt[0], None, n);
    println!("against a rigid wall: E* = {:.4} GPa", e_wall / 1e9);

    // A batch: contact k between bodies pairs[k] along normals[k]. The closure is how the batch
    // reads contacts, so it works on any contact storage.
    let pairs = [(0, 1), (1, 2), (2, 0), (0, 2), (1, 0)];
    let normals: Vec<DVec3> = (0..pairs.len())
        .map(|k| DVec3::new(1.0, k as f64, 0.5 - k as f64).normalize())
        .collect();
    let contact = |k: usize| (&rt[pairs[k].0], &rt[pairs[k].1], normals[k]);
    let mut exact = vec![0.0; pairs.len()];
    let mut fast = vec![0.0; pairs.len()];
    composite_moduli(&table, &table, contact, &mut exact);
    composite_moduli_f32(&table, &table, contact, &mut fast);
    println!("contact  E* f64 (GPa)  E* f32 (GPa)  relative difference");
    for k in 0..pairs.len() {
        let (r1, r2, nk) = contact(k);
        // The f64 batch is the single-contact law to the bit.
        assert_eq!(
            exact[k],
            composite_modulus(&table, r1, Some((&table, r2)), nk)
        );
        println!(
            "{k:7}  {:12.6}  {:12.6}  {:.1e}",
            exact[k] / 1e9,
            fast[k] / 1e9,
            (fast[k] / exact[k] - 1.0).abs()
        );
    }
    Ok(())
}
