//! Tables: interpolation accuracy of the default grid against the direct modulus, the symmetry
//! n ≡ −n, the file format's error handling, and reproducibility of the committed tables.

use aniso_elastic::{Body, Material, Quadrature};
use contact_exact::{elliptic_hertz, Gap};
use contact_table::format::{self, FORMAT_VERSION};
use contact_table::law::{composite_modulus, sphere_force, EccentricityTable};
use contact_table::{Grid, Interp, Law, TableError};
use glam::{DMat3, DQuat, DVec3};

mod common;
use common::{directions, table};

/// The default grid's largest relative error is below 1e-5 (measured 1.7e-6, docs/tables.md) for
/// both laws, including the poles, cube edges and corners; n and −n give the same value.
#[test]
fn default_grid_accuracy_below_1e_5() {
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for law in [Law::Truncated, Law::AdHoc] {
            let t = table(name, law, law.default_grid());
            let mut worst = 0.0_f64;
            for n in directions(1500) {
                let direct = match law {
                    Law::Truncated => body.truncated_modulus(n, Quadrature::DEFAULT).unwrap(),
                    Law::AdHoc => body.adhoc(n).unwrap().e_star,
                };
                worst = worst.max(((t.lookup(n) - direct) / direct).abs());
                assert_eq!(t.lookup(n), t.lookup(-n), "{name}: n and -n differ");
            }
            assert!(worst < 1e-5, "{name} {law:?}: {worst:e}");
            assert!(
                worst > 1e-9,
                "the interpolation is not trivially exact ({worst:e})"
            );
            assert!(t.memory_bytes() < 256 * 1024, "the stored table is small");
            // What lookups touch (the per-cell polynomials) fits a 1 MiB L2 cache.
            assert!(
                t.lookup_memory_bytes() <= 768 * 1024,
                "{}",
                t.lookup_memory_bytes()
            );
        }
    }
}

/// The paper's grid (bilinear in (α, β)) is continuous across the α = 0 seam and at the poles,
/// and reproduces node values exactly.
#[test]
fn latlong_grid_seam_and_poles() {
    let t = table(
        "zirconia",
        Law::Truncated,
        Grid::LatLong {
            n_alpha: 40,
            n_beta: 20,
        },
    );
    let body = Body::new(&Material::builtin("zirconia").unwrap().stiffness);
    let beta = 0.9;
    let a = t.lookup(aniso_elastic::modulus::normal_from_angles(1e-12, beta));
    let b = t.lookup(aniso_elastic::modulus::normal_from_angles(-1e-12, beta));
    assert!(((a - b) / a).abs() < 1e-10, "seam: {a} vs {b}");
    let pole = body
        .truncated_modulus(DVec3::Z, Quadrature::DEFAULT)
        .unwrap();
    for alpha in [0.0, 1.0, 4.0] {
        let near = t.lookup(aniso_elastic::modulus::normal_from_angles(alpha, 1e-9));
        assert!(
            ((near - pole) / pole).abs() < 1e-7,
            "pole at α = {alpha}: {near} vs {pole}"
        );
    }
    // A node: α = 2π·3/40, β = π·7/20.
    let n = aniso_elastic::modulus::normal_from_angles(
        std::f64::consts::TAU * 3.0 / 40.0,
        std::f64::consts::PI * 7.0 / 20.0,
    );
    let direct = body.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
    assert!(((t.lookup(n) - direct) / direct).abs() < 1e-12);
}

/// Cubic interpolation converges at fourth order: doubling the cells divides the error by ≥ 12.
#[test]
fn cube_cubic_converges_at_fourth_order() {
    let body = Body::new(&Material::builtin("iron").unwrap().stiffness);
    let dirs = directions(400);
    let direct: Vec<f64> = dirs
        .iter()
        .map(|&n| body.truncated_modulus(n, Quadrature::DEFAULT).unwrap())
        .collect();
    let err = |cells| {
        let t = table(
            "iron",
            Law::Truncated,
            Grid::CubeMap {
                cells,
                interp: Interp::Cubic,
            },
        );
        dirs.iter()
            .zip(&direct)
            .map(|(&n, &d)| ((t.lookup(n) - d) / d).abs())
            .fold(0.0, f64::max)
    };
    let (e16, e32) = (err(16), err(32));
    assert!(e16 / e32 > 12.0, "{e16:e} -> {e32:e}");
}

#[test]
fn file_round_trip_and_every_kind_of_bad_file() {
    let t = table(
        "quartz",
        Law::Truncated,
        Grid::CubeMap {
            cells: 8,
            interp: Interp::Cubic,
        },
    );
    let bytes = format::to_bytes(&t);
    assert_eq!(format::from_bytes(&bytes).unwrap(), t);
    // Not a table.
    assert!(matches!(
        format::from_bytes(b"hello world, not a table"),
        Err(TableError::NotATable { .. })
    ));
    assert!(matches!(
        format::from_bytes(b""),
        Err(TableError::NotATable { .. })
    ));
    // Truncated anywhere.
    for cut in [10, 20, 100, bytes.len() - 1] {
        let e = format::from_bytes(&bytes[..cut]).unwrap_err();
        assert!(matches!(e, TableError::Truncated { .. }), "cut {cut}: {e}");
    }
    // A flipped bit in the payload.
    let mut bad = bytes.clone();
    bad[200] ^= 0x10;
    assert!(matches!(
        format::from_bytes(&bad),
        Err(TableError::Checksum { .. })
    ));
    // Another version.
    let mut old = bytes.clone();
    old[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let e = format::from_bytes(&old).unwrap_err();
    assert!(matches!(e, TableError::Version { .. }) && e.to_string().contains("gen-tables"));
    // Trailing garbage.
    let mut long = bytes.clone();
    long.push(0);
    assert!(format::from_bytes(&long).is_err());
    // Mismatched material and law.
    let quartz = Material::builtin("quartz").unwrap();
    t.check(&quartz, Law::Truncated).unwrap();
    let e = t
        .check(&Material::builtin("iron").unwrap(), Law::Truncated)
        .unwrap_err();
    assert!(matches!(e, TableError::MaterialMismatch { .. }), "{e}");
    let mut q2 = quartz.clone();
    q2.stiffness = Material::from_toml_str(
        &std::fs::read_to_string(format!(
            "{}/../../tests/data/quartz-paper.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
        "q",
    )
    .unwrap()
    .stiffness;
    assert!(
        t.check(&q2, Law::Truncated).is_err(),
        "slightly different constants are a mismatch"
    );
    assert!(matches!(
        t.check(&quartz, Law::AdHoc),
        Err(TableError::LawMismatch { .. })
    ));
    // A payload that decodes but is inconsistent (a NaN value), with a valid checksum.
    let mut broken = t.data().clone();
    broken.values[3] = f64::NAN;
    let e = format::from_bytes(&format::data_to_bytes(&broken)).unwrap_err();
    assert!(matches!(e, TableError::Inconsistent(_)), "{e}");
    let mut short = t.data().clone();
    short.values.pop();
    assert!(matches!(
        format::from_bytes(&format::data_to_bytes(&short)),
        Err(TableError::Inconsistent(_))
    ));
}

/// The committed tables in tables/ are exactly what the generator produces now.
#[test]
fn committed_tables_are_reproducible() {
    let dir = contact_table::TableStore::committed_dir().expect("the committed tables/");
    let mut checked = 0;
    for name in Material::builtin_names() {
        for law in [Law::Truncated, Law::AdHoc] {
            let path = dir.join(format::file_name(name, law));
            let committed =
                std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let fresh = format::to_bytes(&table(name, law, law.default_grid()));
            assert!(
                committed == fresh,
                "{} differs from a fresh generation: run `cargo xtask gen-tables --overwrite-committed`",
                path.display()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * Material::builtin_names().len());
}

/// Algorithm 3 / eq 40 with rotations: rotating a body and the normal together changes nothing;
/// a rigid body 2 gives body 1's modulus; the spherical force is Hertz (eq 41) with its stiffness.
#[test]
fn composite_modulus_and_sphere_force() {
    let t = table("zirconia", Law::Truncated, Law::Truncated.default_grid());
    let body = Body::new(&Material::builtin("zirconia").unwrap().stiffness);
    let q1 = DQuat::from_euler(glam::EulerRot::ZYX, 0.3, 1.1, -0.4);
    let q2 = DQuat::from_euler(glam::EulerRot::ZYX, -2.0, 0.2, 0.9);
    let (r1, r2) = (DMat3::from_quat(q1), DMat3::from_quat(q2));
    let n = DVec3::new(0.3, -0.8, 0.5).normalize();
    let e1 = body
        .truncated_modulus(q1.inverse() * n, Quadrature::DEFAULT)
        .unwrap();
    let e2 = body
        .truncated_modulus(q2.inverse() * n, Quadrature::DEFAULT)
        .unwrap();
    let ec = composite_modulus(&t, &r1.transpose(), Some((&t, &r2.transpose())), n);
    assert!((ec / (e1 * e2 / (e1 + e2)) - 1.0).abs() < 1e-5);
    assert!((composite_modulus(&t, &r1.transpose(), None, n) / e1 - 1.0).abs() < 1e-5);
    let (f, k) = sphere_force(ec, 2.5e-3, 1e-6);
    assert!((f / (4.0 / 3.0 * ec * 2.5e-3f64.sqrt() * 1e-9) - 1.0).abs() < 1e-14);
    let h = 1e-12;
    let (fp, _) = sphere_force(ec, 2.5e-3, 1e-6 + h);
    let (fm, _) = sphere_force(ec, 2.5e-3, 1e-6 - h);
    assert!((k / ((fp - fm) / (2.0 * h)) - 1.0).abs() < 1e-5);
}

/// The 1-D eccentricity table (eq 38) agrees with the Newton solve to 1e-10 (force) over e_g.
#[test]
fn eccentricity_table_matches_newton() {
    let ecc = EccentricityTable::new();
    let mut worst: f64 = 0.0;
    for k in 0..=200 {
        let eg = 0.995 * k as f64 / 200.0 + 1.3e-4;
        let (m, n) = (1e6, 1e6 / (1.0 - eg * eg));
        let fast = ecc.force(2e11, m, n, 1e-7);
        let exact = elliptic_hertz(2e11, Gap::new(m, n).unwrap(), 1e-7).unwrap();
        worst = worst.max((fast.force / exact.force - 1.0).abs());
        assert!(
            (fast.e - exact.e).abs() < 1e-8,
            "e_g = {eg}: {} vs {}",
            fast.e,
            exact.e
        );
    }
    assert!(worst < 1e-10, "{worst:e}");
}

/// The per-cell polynomial form used by lookups (`CubicCells`) is the same interpolant as the node
/// form (cubic Lagrange weights on the 4 × 4 stencil), to the single-precision rounding of its
/// coefficients, everywhere including cube edges, corners and cell boundaries.
#[test]
fn cell_polynomials_equal_the_node_interpolant() {
    for cells in [2, 7, 64] {
        let grid = Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        };
        let t = table("zirconia", Law::Truncated, grid);
        let mut worst = 0.0_f64;
        let mut dirs = directions(3000);
        // Nodes and cell boundaries of face 0 (u = y/x, v = z/x on a grid of spacing 2/cells).
        for a in 0..=cells {
            let u = -1.0 + 2.0 * a as f64 / cells as f64;
            dirs.push(DVec3::new(1.0, u, 0.3).normalize());
            dirs.push(DVec3::new(-1.0, u, u).normalize());
        }
        for n in dirs {
            let node_form = grid.interpolate(&t.data().values, n);
            worst = worst.max((t.lookup(n) / node_form - 1.0).abs());
        }
        // The coefficients are stored in single precision (one cache line per cell): each is
        // rounded by ≤ 2⁻²⁴ ≈ 6e-8 of itself, and their sum is within a few times the value.
        assert!(worst < 2e-7, "{cells} cells: {worst:e}");
    }
}

/// The batched lookup (AVX2 lanes on CPUs with AVX2 + FMA) equals the one-at-a-time lookup to the
/// bit, for every grid; a NaN direction gives NaN, not a panic or a number.
#[test]
fn batched_lookup_equals_single_lookups() {
    let cubic = Grid::CubeMap {
        cells: 16,
        interp: Interp::Cubic,
    };
    let latlong = Grid::LatLong {
        n_alpha: 40,
        n_beta: 20,
    };
    for grid in [cubic, latlong] {
        let t = table("quartz", Law::Truncated, grid);
        let dirs = directions(999);
        let mut out = vec![0.0; dirs.len()];
        t.lookup_many(&dirs, &mut out);
        for (n, b) in dirs.iter().zip(&out) {
            let single = t.lookup(*n);
            assert_eq!(
                b.to_bits(),
                single.to_bits(),
                "{grid:?} at {n}: {b} vs {single}"
            );
        }
    }
    let t = table("quartz", Law::Truncated, cubic);
    let nan = DVec3::new(f64::NAN, 0.0, 1.0);
    assert!(t.lookup(nan).is_nan());
    let mut out = [0.0; 2];
    t.lookup_many(&[DVec3::Z, nan], &mut out);
    assert!(out[0].is_finite() && out[1].is_nan(), "{out:?}");
}

/// The table's gradient on the sphere (`lookup_with_gradient`) is tangent to it and matches the
/// gradient of the direct law, taken by central differences of `truncated_modulus` at a step of
/// 1e-3 rad (an independent computation: no table involved), to 1e-3 of Ẽ* per radian; the
/// gradients themselves are of order Ẽ* per radian for zirconia.
#[test]
fn table_gradient_matches_the_direct_law() {
    let zr = Material::builtin("zirconia").unwrap();
    let body = Body::new(&zr.stiffness);
    let t = table("zirconia", Law::Truncated, Law::Truncated.default_grid());
    let direct = |n: DVec3| body.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
    let mut largest = 0.0_f64;
    for n in directions(60) {
        let (e, g) = t.lookup_with_gradient(n);
        assert_eq!(e, t.lookup(n));
        assert!(g.dot(n).abs() < 1e-9 * e, "{n}: not tangent");
        let (a, b) = n.any_orthonormal_pair();
        let h = 1e-3_f64;
        let d = |u: DVec3| {
            (direct((n + h * u).normalize()) - direct((n - h * u).normalize())) / (2.0 * h.atan())
        };
        let reference = a * d(a) + b * d(b);
        let err = (g - reference).length() / e;
        assert!(
            err < 1e-3,
            "{n}: gradient {g} vs direct {reference} ({err:e})"
        );
        largest = largest.max(reference.length() / e);
    }
    assert!(largest > 0.1, "the modulus varies ({largest})");
}
