//! The stick-compliance table (`contact_table::stick`) against the direct computation
//! (`aniso_elastic::tangential`), measured as for the modulus tables (`tables.rs`): the default
//! cubic cube map of the truncated law (48 cells) over 1500 directions plus axes, edges and corners,
//! for iron, quartz and zirconia. Errors: the largest entry of ΔC relative to the largest entry of
//! C, and the largest entry of ΔE_t relative to the largest of E_t in a contact frame; both must be
//! below the tables' 1e-5 target and above round-off (the interpolation is not trivially exact).
//! Also: n ≡ −n, and two bodies from their orientations against the direct composite.

use aniso_elastic::{Body, ContactBasis, Material, Quadrature};
use contact_table::law::crystal_from_global;
use contact_table::random::XorShift64;
use contact_table::stick::ComplianceTable;
use contact_table::Law;
use glam::{DMat3, DVec3};

mod common;
use common::directions;

fn max_abs(m: DMat3) -> f64 {
    m.to_cols_array()
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
}

fn max2(m: [[f64; 2]; 2]) -> f64 {
    m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()))
}

fn sub2(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] - b[i][j]))
}

/// The table on the modulus tables' default grid (the truncated law's cubic cube map, 48 cells).
fn default_grid_table(material: &Material) -> ComplianceTable {
    ComplianceTable::generate(material, Law::Truncated.default_grid(), Quadrature::DEFAULT).unwrap()
}

#[test]
fn default_grid_accuracy_below_1e_5() {
    for name in ["iron", "quartz", "zirconia"] {
        let material = Material::builtin(name).unwrap();
        let body = Body::new(&material.stiffness);
        let table = default_grid_table(&material);
        let (mut worst_c, mut worst_et) = (0.0_f64, 0.0_f64);
        for n in directions(1500) {
            let basis = ContactBasis::from_normal(n).unwrap();
            let direct = body.stick_moduli(&basis, Quadrature::DEFAULT).unwrap();
            let looked = table.lookup(n).in_basis(&basis);
            worst_c = worst_c
                .max(max_abs(looked.compliance - direct.compliance) / max_abs(direct.compliance));
            let (a, b) = (looked.tangential_modulus(), direct.tangential_modulus());
            worst_et = worst_et.max(max2(sub2(a, b)) / max2(b));
            assert_eq!(
                table.lookup(n).crystal,
                table.lookup(-n).crystal,
                "{name}: n and -n differ"
            );
        }
        eprintln!(
            "{name}: stick table ({:?}, {} KiB) vs direct: C {worst_c:.1e}, E_t {worst_et:.1e}",
            table.grid(),
            table.memory_bytes() / 1024
        );
        assert!(
            worst_c < 1e-5 && worst_et < 1e-5,
            "{name}: C {worst_c:e}, E_t {worst_et:e}"
        );
        assert!(
            worst_c > 1e-9,
            "the interpolation is not trivially exact ({worst_c:e})"
        );
    }
}

/// Two bodies of zirconia in random orientations, the contact frame given globally: the table's
/// composite equals the direct composite built from crystal-frame bases (to the interpolation
/// error), i.e. the rotation into the contact frame is right.
#[test]
fn composite_from_orientations_matches_direct() {
    let material = Material::builtin("zirconia").unwrap();
    let body = Body::new(&material.stiffness);
    let table = default_grid_table(&material);
    let mut rng = XorShift64::new(7);
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        let (q1, q2) = (rng.uniform_quaternion(), rng.uniform_quaternion());
        let n = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()).normalize();
        let x = n.any_orthonormal_vector();
        let from_table = table
            .stick_moduli(q1, n, x)
            .unwrap()
            .composite(Some(&table.stick_moduli(q2, n, x).unwrap()));
        // Direct: each body's basis in its crystal components, v_X = Rᵀ v.
        let direct_one = |q| {
            let rt = crystal_from_global(q).unwrap();
            let basis = ContactBasis::new(rt * n, rt * x).unwrap();
            body.stick_moduli(&basis, Quadrature::DEFAULT).unwrap()
        };
        let direct = direct_one(q1).composite(Some(&direct_one(q2)));
        let err = max_abs(from_table.compliance - direct.compliance) / max_abs(direct.compliance);
        worst = worst.max(err);
    }
    eprintln!("zirconia pairs: table composite vs direct {worst:.1e}");
    assert!(worst < 1e-5, "{worst:e}");
}

/// Batched lookups equal single ones to the bit; both (the per-cell polynomials of the default
/// grid) agree with the node interpolant of the same grid to the polynomials' f32 rounding
/// (≤ 1e-6 of C's largest entry), far below the interpolation error they carry.
#[test]
fn batched_lookups_equal_single_ones_and_the_node_interpolant() {
    let material = Material::builtin("quartz").unwrap();
    let table = default_grid_table(&material);
    let dirs: Vec<DVec3> = directions(203);
    let mut out = vec![[0.0; 6]; dirs.len()];
    table.lookup_many_voigt(&dirs, &mut out);
    let grid = table.grid();
    let nodes = grid.nodes();
    let node_values: Vec<[f64; 6]> = nodes
        .iter()
        .map(|&n| {
            let c = table.lookup(n).crystal;
            [
                c.x_axis.x, c.y_axis.y, c.z_axis.z, c.z_axis.y, c.z_axis.x, c.y_axis.x,
            ]
        })
        .collect();
    let mut worst = 0.0_f64;
    for (k, &n) in dirs.iter().enumerate() {
        let single = table.lookup_voigt(n);
        assert!(
            single
                .iter()
                .zip(&out[k])
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "direction {k}"
        );
        // The node form of the same grid, from the table's values at its nodes.
        let node_form = grid.interpolate_fields(&node_values, n);
        let scale = single.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for (a, b) in single.iter().zip(&node_form) {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    eprintln!("cell polynomials vs node interpolant: {worst:.1e}");
    assert!(worst < 1e-6, "{worst:e}");
}
