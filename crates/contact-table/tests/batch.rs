//! The single-precision batched path: `ModulusTable::lookup_many_f32` against the f64 lookup and
//! the direct modulus, and `batch::composite_moduli` against the single-contact law of eq 40, for
//! every batch remainder, two materials, a NaN normal and a grid without the fast path.

use aniso_elastic::{Body, Material, Quadrature};
use contact_table::batch::{composite_moduli, composite_moduli_f32};
use contact_table::law::composite_modulus;
use contact_table::{Grid, Law};
use glam::DVec3;

mod common;
use common::{orientations, table};

/// Fibonacci directions, plus the directions where a face or a cell changes: the ties
/// |x| = |y|, |y| = |z|, |x| = |y| = |z| with every sign, the axes, and the cell boundaries of
/// the default grid on one face.
fn directions(k: usize) -> Vec<DVec3> {
    let mut v = aniso_elastic::modulus::fibonacci_sphere(k, 0.53);
    for (a, b, c) in [
        (1.0, 1.0, 0.3),
        (0.2, 1.0, 1.0),
        (1.0, 1.0, 1.0),
        (1.0, 0.0, 0.0),
    ] {
        for s in 0..8 {
            let sg = |bit: usize| if s >> bit & 1 == 0 { 1.0 } else { -1.0 };
            for perm in 0..3 {
                let w = [sg(0) * a, sg(1) * b, sg(2) * c];
                v.push(DVec3::new(w[perm], w[(perm + 1) % 3], w[(perm + 2) % 3]).normalize());
            }
        }
    }
    for i in 0..=48 {
        let u = -1.0 + 2.0 * i as f64 / 48.0;
        v.push(DVec3::new(1.0, u, -0.7 * u).normalize());
    }
    v
}

fn f32_directions(d: &[DVec3]) -> Vec<[f32; 4]> {
    d.iter()
        .map(|n| [n.x as f32, n.y as f32, n.z as f32, 0.0])
        .collect()
}

/// The single-precision lookups of every default table of iron, quartz and zirconia, for both
/// laws, stay within 3e-7 of the f64 lookups: the f32 rounding of the direction (2⁻²⁴ per
/// component, moving the point by ~cells · 6e-8 of a cell) and of the Horner steps. Measured
/// largest: 1.65e-7 (zirconia, ad hoc). They also stay within 1e-5 of the direct modulus (the
/// tables' accuracy target).
/// The batch lengths leave every remainder modulo the eight lanes.
#[test]
fn f32_lookups_agree_with_f64_lookups() {
    let dirs = directions(20_000);
    let d32 = f32_directions(&dirs);
    for name in ["iron", "quartz", "zirconia"] {
        let body = Body::new(&Material::builtin(name).unwrap().stiffness);
        for law in [Law::Truncated, Law::AdHoc] {
            let t = table(name, law, law.default_grid());
            let mut out = vec![0.0f32; dirs.len()];
            t.lookup_many_f32(&d32, &mut out);
            let mut worst = 0.0_f64;
            for (n, &o) in dirs.iter().zip(&out) {
                worst = worst.max((f64::from(o) / t.lookup(*n) - 1.0).abs());
            }
            assert!(worst < 3e-7, "{name} {law:?}: {worst:e}");
            let mut direct_worst = 0.0_f64;
            for (n, &o) in dirs.iter().zip(&out).step_by(15) {
                let direct = match law {
                    Law::Truncated => body.truncated_modulus(*n, Quadrature::DEFAULT).unwrap(),
                    Law::AdHoc => body.adhoc(*n).unwrap().e_star,
                };
                direct_worst = direct_worst.max((f64::from(o) / direct - 1.0).abs());
            }
            assert!(direct_worst < 1e-5, "{name} {law:?}: {direct_worst:e}");
            eprintln!("{name} {law:?}: f32 vs f64 {worst:.2e}, f32 vs direct {direct_worst:.2e}");
            for len in [0, 1, 7, 8, 9, 63, 64, 65, 130] {
                let mut part = vec![0.0f32; len];
                t.lookup_many_f32(&d32[..len], &mut part);
                assert_eq!(part, out[..len], "{name} {law:?}: length {len}");
            }
        }
    }
}

/// A NaN or zero direction gives NaN and leaves its neighbours alone; the other grids answer
/// through the f64 lookup, rounded to f32.
#[test]
fn f32_lookups_of_bad_directions_and_other_grids() {
    let t = table("quartz", Law::Truncated, Law::Truncated.default_grid());
    for bad in [
        [f32::NAN, 0.0, 1.0, 0.0],
        [1.0, f32::NAN, 0.0, 0.0],
        [0.5, 0.1, f32::NAN, 0.0],
        [0.0; 4],
    ] {
        let mut out = [0.0f32; 3];
        t.lookup_many_f32(&[[0.0, 0.0, 1.0, 0.0], bad, [1.0, 0.0, 0.0, 0.0]], &mut out);
        assert!(
            out[0].is_finite() && out[1].is_nan() && out[2].is_finite(),
            "{bad:?}: {out:?}"
        );
    }
    let latlong = table(
        "quartz",
        Law::Truncated,
        Grid::LatLong {
            n_alpha: 40,
            n_beta: 20,
        },
    );
    let dirs = directions(500);
    let mut out = vec![0.0f32; dirs.len()];
    latlong.lookup_many_f32(&f32_directions(&dirs), &mut out);
    for (n, &o) in dirs.iter().zip(&out) {
        assert!(
            (f64::from(o) / latlong.lookup(*n) - 1.0).abs() < 2e-7,
            "{n}"
        );
    }
}

/// For contacts between iron and zirconia bodies in random orientations, `composite_moduli`
/// equals `composite_modulus` (f64, one contact at a time) to the bit, and `composite_moduli_f32`
/// is within 3e-7 relative of it. This holds for every batch length around the blocks of 64,
/// the groups of eight and the four-wide eq 40, with two tables and with one. A NaN normal gives
/// NaN for that contact only.
#[test]
fn batched_composite_moduli_agree_with_the_single_contact_law() {
    let iron = table("iron", Law::Truncated, Law::Truncated.default_grid());
    let zr = table("zirconia", Law::Truncated, Law::Truncated.default_grid());
    let ra = orientations(300, 0x9e37_79b9_7f4a_7c15);
    let rb = orientations(300, 0x2545_f491_4f6c_dd1d);
    let normals = directions(1200);
    let count = normals.len();
    let pair = |k: usize| (&ra[k % 300], &rb[(7 * k) % 300], normals[k]);
    for (t1, t2) in [(&iron, &zr), (&zr, &zr)] {
        let mut exact = vec![0.0; count];
        let mut fast = vec![0.0; count];
        composite_moduli(t1, t2, pair, &mut exact);
        composite_moduli_f32(t1, t2, pair, &mut fast);
        let mut worst = 0.0_f64;
        for k in 0..count {
            let (r1, r2, n) = pair(k);
            let single = composite_modulus(t1, r1, Some((t2, r2)), n);
            assert_eq!(exact[k].to_bits(), single.to_bits(), "contact {k}");
            worst = worst.max((fast[k] / single - 1.0).abs());
        }
        assert!(worst < 3e-7, "{worst:e}");
        eprintln!("composite moduli: f32 batch vs single {worst:.2e}");
        for len in [0, 1, 3, 4, 5, 8, 63, 64, 65, 127, 129] {
            let mut part = vec![0.0; len];
            composite_moduli(t1, t2, pair, &mut part);
            assert_eq!(part, exact[..len], "length {len}");
            composite_moduli_f32(t1, t2, pair, &mut part);
            assert_eq!(part, fast[..len], "f32, length {len}");
        }
    }
    let nan = DVec3::new(f64::NAN, 0.0, 1.0);
    for batch in [composite_moduli, composite_moduli_f32] {
        let mut out = [0.0; 3];
        batch(
            &iron,
            &zr,
            |k| (&ra[k], &rb[k], [DVec3::Z, nan, DVec3::X][k]),
            &mut out,
        );
        assert!(
            out[0].is_finite() && out[1].is_nan() && out[2].is_finite(),
            "{out:?}"
        );
    }
}

/// With a table that has no per-cell polynomials (the paper's latitude–longitude grid), both
/// batches are the single-contact law itself, to the bit.
#[test]
fn batched_composite_moduli_without_the_fast_path_are_the_single_law() {
    let latlong = table(
        "zirconia",
        Law::Truncated,
        Grid::LatLong {
            n_alpha: 40,
            n_beta: 20,
        },
    );
    let r = orientations(50, 7);
    let normals = directions(100);
    let pair = |k: usize| (&r[k % 50], &r[(k + 1) % 50], normals[k]);
    for batch in [composite_moduli, composite_moduli_f32] {
        let mut out = vec![0.0; normals.len()];
        batch(&latlong, &latlong, pair, &mut out);
        for (k, &e) in out.iter().enumerate() {
            let (r1, r2, n) = pair(k);
            let single = composite_modulus(&latlong, r1, Some((&latlong, r2)), n);
            assert_eq!(e.to_bits(), single.to_bits(), "contact {k}");
        }
    }
}
