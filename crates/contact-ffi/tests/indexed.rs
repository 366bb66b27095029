//! The per-body batch of the C ABI (`aniso_orientation_matrices`,
//! `aniso_composite_moduli_indexed`, `aniso_sphere_forces`), which the LAMMPS pair style calls
//! once per step: the same bits as the single-contact calls, and errors naming the entry.

use std::ffi::{CStr, CString};
use std::ptr;

use contact_ffi::*;
use contact_table::law::crystal_from_global;
use contact_table::random::XorShift64;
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
    t
}

fn wxyz(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// `bodies` random orientations, flattened, and `contacts` random body pairs with unit normals.
struct Scene {
    q: Vec<f64>,
    b1: Vec<i32>,
    b2: Vec<i32>,
    normals: Vec<f64>,
}

fn scene(bodies: usize, contacts: usize, seed: u64) -> Scene {
    let mut rng = XorShift64::new(seed);
    let q = (0..bodies)
        .flat_map(|_| wxyz(rng.uniform_quaternion()))
        .collect();
    let pick = |rng: &mut XorShift64| ((rng.symmetric() + 1.0) * 0.5 * bodies as f64) as i32;
    let (mut b1, mut b2, mut normals) = (vec![], vec![], vec![]);
    for _ in 0..contacts {
        b1.push(pick(&mut rng).min(bodies as i32 - 1));
        b2.push(pick(&mut rng).min(bodies as i32 - 1));
        let n = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()).normalize();
        normals.extend(n.to_array());
    }
    Scene { q, b1, b2, normals }
}

fn matrices(q: &[f64]) -> Vec<f64> {
    let n = q.len() / 4;
    let mut m = vec![f64::NAN; 9 * n];
    // SAFETY: 4n quaternion doubles, 9n writable doubles.
    let status = unsafe { aniso_orientation_matrices(n, q.as_ptr(), m.as_mut_ptr()) };
    assert_eq!(status, ANISO_OK, "{}", last_error());
    m
}

#[test]
fn indexed_moduli_and_forces_equal_the_single_calls_to_the_bit() {
    let (zr, qz) = (open("zirconia"), open("quartz"));
    // 203 contacts: three full blocks of 64 and a partial one.
    let s = scene(57, 203, 0x1d_e7ed);
    let m = matrices(&s.q);
    for (k, q) in s.q.chunks_exact(4).enumerate() {
        let r = crystal_from_global(DQuat::from_xyzw(q[1], q[2], q[3], q[0])).unwrap();
        let cols = r.to_cols_array();
        assert_eq!(&m[9 * k..9 * k + 9], &cols, "matrix {k}");
    }
    let n = s.b1.len();
    for (t1, t2) in [(zr, zr), (zr, qz), (qz, ptr::null_mut())] {
        let mut e = vec![f64::NAN; n];
        // SAFETY: live handles (t2 may be null), arrays of the stated lengths.
        let status = unsafe {
            aniso_composite_moduli_indexed(
                t1,
                t2,
                s.q.len() / 4,
                m.as_ptr(),
                n,
                s.b1.as_ptr(),
                s.b2.as_ptr(),
                s.normals.as_ptr(),
                e.as_mut_ptr(),
            )
        };
        assert_eq!(status, ANISO_OK, "{}", last_error());
        for k in 0..n {
            let (i, j) = (s.b1[k] as usize, s.b2[k] as usize);
            let mut single = f64::NAN;
            // SAFETY: live handles, arrays of 4, 4 and 3 doubles, a writable output.
            let status = unsafe {
                aniso_composite_modulus(
                    t1,
                    s.q[4 * i..].as_ptr(),
                    t2,
                    s.q[4 * j..].as_ptr(),
                    s.normals[3 * k..].as_ptr(),
                    &mut single,
                )
            };
            assert_eq!(status, ANISO_OK, "{}", last_error());
            assert_eq!(e[k].to_bits(), single.to_bits(), "contact {k}");
        }
        // The forces of these moduli, with and without the stiffness.
        let r_eff: Vec<f64> = (0..n).map(|k| 1e-3 * (1.0 + k as f64 / n as f64)).collect();
        let delta: Vec<f64> = (0..n).map(|k| 1e-6 * k as f64).collect();
        let (mut f, mut st, mut f_only) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        // SAFETY: n doubles in each array.
        unsafe {
            let status = aniso_sphere_forces(
                n,
                e.as_ptr(),
                r_eff.as_ptr(),
                delta.as_ptr(),
                f.as_mut_ptr(),
                st.as_mut_ptr(),
            );
            assert_eq!(status, ANISO_OK, "{}", last_error());
            let status = aniso_sphere_forces(
                n,
                e.as_ptr(),
                r_eff.as_ptr(),
                delta.as_ptr(),
                f_only.as_mut_ptr(),
                ptr::null_mut(),
            );
            assert_eq!(status, ANISO_OK, "{}", last_error());
        }
        for k in 0..n {
            let (mut f1, mut k1) = (0.0, 0.0);
            // SAFETY: writable outputs.
            let status = unsafe { aniso_sphere_force(e[k], r_eff[k], delta[k], &mut f1, &mut k1) };
            assert_eq!(status, ANISO_OK, "{}", last_error());
            assert_eq!(f[k].to_bits(), f1.to_bits(), "force {k}");
            assert_eq!(
                f_only[k].to_bits(),
                f1.to_bits(),
                "force {k} without stiffness"
            );
            assert_eq!(st[k].to_bits(), k1.to_bits(), "stiffness {k}");
        }
    }
    // SAFETY: handles from aniso_table_open_builtin, closed once.
    unsafe {
        aniso_table_close(zr);
        aniso_table_close(qz);
    }
}

#[test]
fn indexed_errors_name_the_entry() {
    let zr = open("zirconia");
    let mut s = scene(5, 8, 7);
    s.q[4 * 3] = 2.0;
    let mut m = vec![0.0; 9 * 5];
    // SAFETY: 20 quaternion doubles, 45 writable doubles.
    let status = unsafe { aniso_orientation_matrices(5, s.q.as_ptr(), m.as_mut_ptr()) };
    assert_eq!(status, ANISO_ERR_ARGUMENT);
    assert!(last_error().starts_with("q[3]: "), "{}", last_error());
    assert!(m.iter().all(|&x| x == 0.0), "out untouched on failure");
    // SAFETY: n = 0 reads and writes nothing.
    assert_eq!(
        unsafe { aniso_orientation_matrices(0, ptr::null(), ptr::null_mut()) },
        ANISO_OK
    );

    let m = matrices(&scene(5, 8, 7).q);
    let call = |b2: &[i32], normals: &[f64], out: &mut [f64]| {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            aniso_composite_moduli_indexed(
                zr,
                zr,
                5,
                m.as_ptr(),
                8,
                s.b1.as_ptr(),
                b2.as_ptr(),
                normals.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    };
    let mut out = vec![-1.0; 8];
    let mut b2 = s.b2.clone();
    b2[6] = 5;
    assert_eq!(call(&b2, &s.normals, &mut out), ANISO_ERR_ARGUMENT);
    assert_eq!(last_error(), "body2[6]: body 5 is not in 0..5");
    let mut normals = s.normals.clone();
    normals[3 * 4] *= 2.0;
    assert_eq!(call(&s.b2, &normals, &mut out), ANISO_ERR_ARGUMENT);
    assert!(last_error().starts_with("normals[4]: "), "{}", last_error());
    assert!(out.iter().all(|&e| e == -1.0), "out untouched on failure");

    let (e, r, mut d) = ([1e11; 3], [1e-3; 3], [1e-6; 3]);
    d[2] = -1e-9;
    let mut f = [0.0; 3];
    // SAFETY: 3 doubles in each array, stiffness null.
    let status = unsafe {
        aniso_sphere_forces(
            3,
            e.as_ptr(),
            r.as_ptr(),
            d.as_ptr(),
            f.as_mut_ptr(),
            ptr::null_mut(),
        )
    };
    assert_eq!(status, ANISO_ERR_ARGUMENT);
    assert!(
        last_error().starts_with("delta[2]: the overlap"),
        "{}",
        last_error()
    );
    assert_eq!(f, [0.0; 3], "nothing written on failure");
    // SAFETY: a handle from aniso_table_open_builtin, closed once.
    unsafe { aniso_table_close(zr) };
}
