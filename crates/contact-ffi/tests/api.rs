//! The C functions called from Rust: results against the contact-table API computed directly
//! (to the bit) and against the closed form of eq 41, the error paths (status and a message
//! naming the argument), and concurrent use of one handle.

use std::ffi::{CStr, CString};
use std::ptr;

use contact_ffi::*;
use contact_table::law::{composite_modulus_of_orientations, crystal_from_global, sphere_force};
use contact_table::random::XorShift64;
use contact_table::{Law, Material, ModulusTable, TableStore};
use glam::{DQuat, DVec3};

fn last_error() -> String {
    // SAFETY: aniso_last_error never returns null and its string is NUL-terminated.
    unsafe { CStr::from_ptr(aniso_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn open(material: &str) -> *mut AnisoTable {
    let name = CString::new(material).unwrap();
    let mut t = ptr::null_mut();
    // SAFETY: a NUL-terminated name and a writable out-pointer.
    let status = unsafe { aniso_table_open_builtin(name.as_ptr(), &mut t) };
    assert_eq!(status, ANISO_OK, "{}", last_error());
    assert!(!t.is_null());
    t
}

fn rust_table(material: &str) -> ModulusTable {
    TableStore::new()
        .load_existing(&Material::builtin(material).unwrap(), Law::Truncated)
        .unwrap()
        .0
}

fn wxyz(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Random orientation pairs and unit normals.
fn cases(count: usize, seed: u64) -> Vec<(DQuat, DQuat, DVec3)> {
    let mut rng = XorShift64::new(seed);
    (0..count)
        .map(|_| {
            let (q1, q2) = (rng.uniform_quaternion(), rng.uniform_quaternion());
            let n = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()).normalize();
            (q1, q2, n)
        })
        .collect()
}

fn composite(t1: *const AnisoTable, q1: DQuat, t2: *const AnisoTable, q2: DQuat, n: DVec3) -> f64 {
    let (q1, q2, n) = (wxyz(q1), wxyz(q2), n.to_array());
    let mut e = f64::NAN;
    // SAFETY: live handles (or null t2), arrays of 4, 4 and 3 doubles, a writable output.
    let status =
        unsafe { aniso_composite_modulus(t1, q1.as_ptr(), t2, q2.as_ptr(), n.as_ptr(), &mut e) };
    assert_eq!(status, ANISO_OK, "{}", last_error());
    e
}

#[test]
fn moduli_equal_the_rust_api_to_the_bit() {
    let (zc, qc) = (open("zirconia"), open("quartz"));
    let (zr, qr) = (rust_table("zirconia"), rust_table("quartz"));
    let cases = cases(200, 21);
    for &(q1, q2, n) in &cases {
        let two = composite_modulus_of_orientations(&zr, q1, Some((&qr, q2)), n).unwrap();
        assert_eq!(composite(zc, q1, qc, q2, n).to_bits(), two.to_bits());
        let wall = composite_modulus_of_orientations(&zr, q1, None, n).unwrap();
        assert_eq!(
            composite(zc, q1, ptr::null(), q2, n).to_bits(),
            wall.to_bits()
        );
        let mut body = f64::NAN;
        // SAFETY: a live handle, arrays of 4 and 3 doubles, a writable output.
        let status =
            unsafe { aniso_body_modulus(zc, wxyz(q1).as_ptr(), n.to_array().as_ptr(), &mut body) };
        assert_eq!(status, ANISO_OK);
        let direct = zr.lookup(crystal_from_global(q1).unwrap() * n);
        assert_eq!(body.to_bits(), direct.to_bits());
        // A rigid wall is body 1 alone.
        assert_eq!(body.to_bits(), wall.to_bits());
    }
    // The batched form, with two tables and against a rigid wall.
    let q1s: Vec<f64> = cases.iter().flat_map(|c| wxyz(c.0)).collect();
    let q2s: Vec<f64> = cases.iter().flat_map(|c| wxyz(c.1)).collect();
    let ns: Vec<f64> = cases.iter().flat_map(|c| c.2.to_array()).collect();
    for t2 in [qc as *const AnisoTable, ptr::null()] {
        let mut out = vec![f64::NAN; cases.len()];
        // SAFETY: live handles, arrays of 4n, 4n, 3n and n doubles.
        let status = unsafe {
            aniso_composite_moduli(
                zc,
                t2,
                cases.len(),
                q1s.as_ptr(),
                q2s.as_ptr(),
                ns.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(status, ANISO_OK, "{}", last_error());
        for (k, &(q1, q2, n)) in cases.iter().enumerate() {
            assert_eq!(
                out[k].to_bits(),
                composite(zc, q1, t2, q2, n).to_bits(),
                "contact {k}"
            );
        }
    }
    // SAFETY: handles from aniso_table_open_builtin, closed once.
    unsafe {
        aniso_table_close(zc);
        aniso_table_close(qc);
    }
}

#[test]
fn a_table_file_opens_like_the_builtin_one() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tables/zirconia-truncated.bin"
    );
    let path = CString::new(path).unwrap();
    let mut t = ptr::null_mut();
    // SAFETY: a NUL-terminated path and a writable out-pointer.
    assert_eq!(unsafe { aniso_table_open(path.as_ptr(), &mut t) }, ANISO_OK);
    let builtin = open("zirconia");
    for (q1, q2, n) in cases(20, 7) {
        assert_eq!(
            composite(t, q1, t, q2, n).to_bits(),
            composite(builtin, q1, builtin, q2, n).to_bits()
        );
    }
    // SAFETY: handles from aniso_table_open*, closed once; null is allowed.
    unsafe {
        aniso_table_close(t);
        aniso_table_close(builtin);
        aniso_table_close(ptr::null_mut());
    }
}

#[test]
fn sphere_force_is_eq_41() {
    for &(e_star, r, delta) in &[
        (1.0e11, 2.5e-3, 1e-6),
        (3.7e10, 1e-4, 2.2e-8),
        (2e11, 1.0, 0.0),
    ] {
        let (mut f, mut k) = (f64::NAN, f64::NAN);
        // SAFETY: two writable outputs.
        assert_eq!(
            unsafe { aniso_sphere_force(e_star, r, delta, &mut f, &mut k) },
            ANISO_OK
        );
        let (fr, kr) = sphere_force(e_star, r, delta);
        assert_eq!((f.to_bits(), k.to_bits()), (fr.to_bits(), kr.to_bits()));
        // The closed form F = (4/3) E* R^½ δ^{3/2}, dF/dδ = 2 E* (R δ)^½.
        let closed = 4.0 / 3.0 * e_star * r.sqrt() * delta.powf(1.5);
        assert!((f - closed).abs() <= 1e-14 * closed, "{f} against {closed}");
        let closed_k = 2.0 * e_star * (r * delta).sqrt();
        assert!((k - closed_k).abs() <= 1e-14 * closed_k);
    }
}

/// Asserts a failed call: a negative status `expected` and a message containing each of `words`.
fn assert_fails(status: i32, expected: i32, words: &[&str]) {
    assert_eq!(status, expected, "message: {}", last_error());
    let message = last_error();
    for w in words {
        assert!(message.contains(w), "{message:?} does not mention {w:?}");
    }
}

#[test]
fn errors_name_the_argument() {
    let t = open("zirconia");
    let good_q = [1.0, 0.0, 0.0, 0.0];
    let good_n = [0.0, 0.0, 1.0];
    let mut e = 0.0;
    // SAFETY (all calls below): every non-null pointer is a live handle, an array of the stated
    // length, or writable; the functions must refuse the null ones.
    unsafe {
        // Null pointers.
        let s = aniso_composite_modulus(
            ptr::null(),
            good_q.as_ptr(),
            t,
            good_q.as_ptr(),
            good_n.as_ptr(),
            &mut e,
        );
        assert_fails(s, ANISO_ERR_NULL, &["t1", "null"]);
        let s =
            aniso_composite_modulus(t, ptr::null(), t, good_q.as_ptr(), good_n.as_ptr(), &mut e);
        assert_fails(s, ANISO_ERR_NULL, &["q1"]);
        let s =
            aniso_composite_modulus(t, good_q.as_ptr(), t, ptr::null(), good_n.as_ptr(), &mut e);
        assert_fails(s, ANISO_ERR_NULL, &["q2"]);
        let s =
            aniso_composite_modulus(t, good_q.as_ptr(), t, good_q.as_ptr(), ptr::null(), &mut e);
        assert_fails(s, ANISO_ERR_NULL, &["n"]);
        let s = aniso_composite_modulus(
            t,
            good_q.as_ptr(),
            t,
            good_q.as_ptr(),
            good_n.as_ptr(),
            ptr::null_mut(),
        );
        assert_fails(s, ANISO_ERR_NULL, &["e_out"]);
        let s = aniso_body_modulus(t, good_q.as_ptr(), good_n.as_ptr(), ptr::null_mut());
        assert_fails(s, ANISO_ERR_NULL, &["e_out"]);
        let s = aniso_sphere_force(1e11, 1e-3, 1e-6, ptr::null_mut(), &mut e);
        assert_fails(s, ANISO_ERR_NULL, &["force"]);
        let s = aniso_table_open(ptr::null(), &mut ptr::null_mut());
        assert_fails(s, ANISO_ERR_NULL, &["path"]);

        // Bad quaternions: not unit, not finite; the message names the argument and the value.
        let e_before = e;
        let long = [1.0, 1.0, 0.0, 0.0];
        let s = aniso_composite_modulus(
            t,
            good_q.as_ptr(),
            t,
            long.as_ptr(),
            good_n.as_ptr(),
            &mut e,
        );
        assert_fails(
            s,
            ANISO_ERR_ARGUMENT,
            &["q2", "[1.0, 1.0, 0.0, 0.0]", "1.414"],
        );
        assert_eq!(
            e.to_bits(),
            e_before.to_bits(),
            "the output is written on success only"
        );
        let nan = [f64::NAN, 0.0, 0.0, 0.0];
        let s = aniso_body_modulus(t, nan.as_ptr(), good_n.as_ptr(), &mut e);
        assert_fails(s, ANISO_ERR_ARGUMENT, &["q", "NaN"]);

        // Bad normals: zero, not unit, not finite.
        for (n, word) in [
            ([0.0; 3], "length 0"),
            ([0.0, 0.0, 2.0], "length 2"),
            ([f64::INFINITY, 0.0, 0.0], "not finite"),
        ] {
            let s = aniso_composite_modulus(
                t,
                good_q.as_ptr(),
                ptr::null(),
                ptr::null(),
                n.as_ptr(),
                &mut e,
            );
            assert_fails(s, ANISO_ERR_ARGUMENT, &["n:", word]);
        }

        // The batch names the first bad entry and leaves the output untouched.
        let q1s = [good_q, good_q, [0.0, 0.0, 0.0, 0.5]].concat();
        let ns = [good_n; 3].concat();
        let mut out = [7.0; 3];
        let s = aniso_composite_moduli(
            t,
            t,
            3,
            q1s.as_ptr(),
            q1s.as_ptr(),
            ns.as_ptr(),
            out.as_mut_ptr(),
        );
        assert_fails(s, ANISO_ERR_ARGUMENT, &["q1[2]", "0.5"]);
        assert_eq!(out, [7.0; 3]);
        let s = aniso_composite_moduli(
            t,
            t,
            3,
            q1s.as_ptr(),
            q1s.as_ptr(),
            ns.as_ptr(),
            ptr::null_mut(),
        );
        assert_fails(s, ANISO_ERR_NULL, &["out"]);
        assert_eq!(
            aniso_composite_moduli(
                t,
                t,
                0,
                ptr::null(),
                ptr::null(),
                ptr::null(),
                ptr::null_mut()
            ),
            ANISO_OK
        );

        // Force arguments.
        assert_fails(
            aniso_sphere_force(1e11, 1e-3, -1e-9, &mut e, &mut e),
            ANISO_ERR_ARGUMENT,
            &["delta", "-1e-9"],
        );
        assert_fails(
            aniso_sphere_force(1e11, 0.0, 1e-9, &mut e, &mut e),
            ANISO_ERR_ARGUMENT,
            &["r_eff"],
        );
        assert_fails(
            aniso_sphere_force(f64::NAN, 1e-3, 1e-9, &mut e, &mut e),
            ANISO_ERR_ARGUMENT,
            &["e_star", "NaN"],
        );

        // Missing file, unknown material, and a file that is not a table.
        let mut out_t = ptr::dangling_mut::<AnisoTable>();
        let missing = CString::new("/nonexistent/zirconia-truncated.bin").unwrap();
        assert_fails(
            aniso_table_open(missing.as_ptr(), &mut out_t),
            ANISO_ERR_TABLE,
            &["path", "/nonexistent/zirconia-truncated.bin"],
        );
        assert!(out_t.is_null(), "a failed open leaves a null handle");
        let unknown = CString::new("unobtainium").unwrap();
        assert_fails(
            aniso_table_open_builtin(unknown.as_ptr(), &mut out_t),
            ANISO_ERR_TABLE,
            &["material", "unobtainium", "zirconia"],
        );
        let not_a_table = CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
        assert_fails(
            aniso_table_open(not_a_table.as_ptr(), &mut out_t),
            ANISO_ERR_TABLE,
            &["path", "Cargo.toml"],
        );

        aniso_table_close(t);
    }
}

#[test]
fn one_handle_serves_many_threads_with_the_same_bits() {
    struct Shared(*mut AnisoTable);
    // SAFETY: handles are immutable after opening (documented in the header).
    unsafe impl Sync for Shared {}
    let t = Shared(open("zirconia"));
    let cases = cases(2000, 99);
    let one: Vec<u64> = cases
        .iter()
        .map(|&(q1, q2, n)| composite(t.0, q1, t.0, q2, n).to_bits())
        .collect();
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..4)
            .map(|_| {
                s.spawn(|| {
                    let t = &t;
                    cases
                        .iter()
                        .map(|&(q1, q2, n)| composite(t.0, q1, t.0, q2, n).to_bits())
                        .collect::<Vec<u64>>()
                })
            })
            .collect();
        for w in workers {
            assert_eq!(w.join().unwrap(), one);
        }
    });
    // SAFETY: the threads have finished; closed once.
    unsafe { aniso_table_close(t.0) };
}

/// The convention pinned without the library's own matrix: q = 90° about the global z axis
/// turns the crystal x axis onto the global y axis (body to global), so that body's modulus
/// along global y is the unrotated body's along x, and not along y.
#[test]
fn a_quarter_turn_about_z_maps_crystal_x_to_global_y() {
    let t = open("zirconia");
    let h = 0.5f64.sqrt();
    let body = |q: [f64; 4], n: [f64; 3]| {
        let mut e = f64::NAN;
        // SAFETY: a live handle, arrays of 4 and 3 doubles, a writable output.
        assert_eq!(
            unsafe { aniso_body_modulus(t, q.as_ptr(), n.as_ptr(), &mut e) },
            ANISO_OK
        );
        e
    };
    let identity = [1.0, 0.0, 0.0, 0.0];
    let (ex, ey) = (
        body(identity, [1.0, 0.0, 0.0]),
        body(identity, [0.0, 1.0, 0.0]),
    );
    assert!(
        (ex - ey).abs() > 1e-3 * ex,
        "zirconia's Ẽ*_B along x and y differ: {ex}, {ey}"
    );
    let turned = body([h, 0.0, 0.0, h], [0.0, 1.0, 0.0]);
    assert!(
        (turned - ex).abs() <= 1e-12 * ex,
        "{turned} against {ex} (along y: {ey})"
    );
    // SAFETY: opened above, closed once.
    unsafe { aniso_table_close(t) };
}
