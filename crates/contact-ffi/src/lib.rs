//! # contact-ffi
//!
//! A C ABI over the contact-table runtime (Mowlavi & Kamrin 2021): open a table of the per-body
//! contact modulus Ẽ*_B(n) (§4.1.2, Appendix D), look a body's modulus up along a global normal
//! (eq 60a with the orientation matrix of eq 62), the composite modulus of two bodies or of a
//! body against a rigid wall (eq 40, Algorithm 3 of Appendix E), one contact at a time or in
//! batches, and the spherical Hertz force with its stiffness (eq 41). The header is
//! `include/aniso_dem.h`, generated from this file by cbindgen (test `header_is_current`).
//!
//! Every function returns a status: [`ANISO_OK`] (0) or a negative code, with a readable
//! message from [`aniso_last_error`]. No function unwinds across the boundary: each body runs
//! inside [`std::panic::catch_unwind`], and a panic becomes [`ANISO_ERR_PANIC`].
//!
//! Results equal the Rust API's to the bit: quaternions go through
//! [`contact_table::law::crystal_from_global`] (eq 62), moduli through
//! [`contact_table::law::body_modulus`] and [`contact_table::law::composite_modulus`], batches
//! through [`contact_table::batch::composite_moduli`], forces through
//! [`contact_table::law::sphere_force`]. The crate depends on the runtime only (contact-table
//! without its `generate` feature): a missing table is an error, never generated.
//!
//! Units are SI: moduli in Pa, lengths in m, forces in N, stiffnesses in N/m.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::Arc;

use contact_table::law::{body_modulus, composite_modulus, crystal_from_global, sphere_force};
use contact_table::{Law, Material, ModulusTable, TableError, TableStore};
use glam::{DMat3, DQuat, DVec3};

/// Success.
pub const ANISO_OK: i32 = 0;
/// A pointer that must not be null was null.
pub const ANISO_ERR_NULL: i32 = -1;
/// An argument's value was refused: a quaternion or normal that is not finite or not of unit
/// length (to 1e-9), a negative overlap, a non-positive radius or modulus, a misaligned array.
pub const ANISO_ERR_ARGUMENT: i32 = -2;
/// A table could not be opened: missing or unreadable file, damaged or mismatched table,
/// unknown material.
pub const ANISO_ERR_TABLE: i32 = -3;
/// An internal error (a Rust panic) was caught at the boundary; the message says what it was.
pub const ANISO_ERR_PANIC: i32 = -4;

/// How far from 1 the length of a quaternion or a normal may be (the Rust API's tolerance for
/// quaternions, [`contact_table::law::crystal_from_global`]).
const UNIT_TOLERANCE: f64 = 1e-9;

/// An opened modulus table: one material's Ẽ*_B(n) for the truncated law (eq 37) or the ad hoc
/// law (eq 43), whichever the file holds.
///
/// Opaque to C. A handle is immutable once opened, so one handle may be used by any number of
/// threads at once (OpenMP threads, for example) without locking; only
/// `aniso_table_close` must not race with a call using the same handle.
pub struct AnisoTable {
    table: Arc<ModulusTable>,
}

/// A refused call: its status and message.
struct Failure {
    status: i32,
    message: String,
}

impl Failure {
    fn null(argument: &str) -> Self {
        Self {
            status: ANISO_ERR_NULL,
            message: format!("{argument}: null pointer"),
        }
    }

    fn argument(message: String) -> Self {
        Self {
            status: ANISO_ERR_ARGUMENT,
            message,
        }
    }

    fn table(message: String) -> Self {
        Self {
            status: ANISO_ERR_TABLE,
            message,
        }
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Runs `body`, turning a refusal or a panic into a status and this thread's last error.
fn guard(body: impl FnOnce() -> Result<(), Failure>) -> i32 {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => ANISO_OK,
        Ok(Err(f)) => {
            set_last_error(&f.message);
            f.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            set_last_error(&format!("internal error in contact-ffi: {what}"));
            ANISO_ERR_PANIC
        }
    }
}

/// The message of the last call that failed on this thread (an empty string if none has).
///
/// The pointer stays valid until the next failing call on this thread; copy the text to keep it.
/// Successful calls leave the message unchanged. Never null.
#[no_mangle]
pub extern "C" fn aniso_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// A NUL-terminated C string as UTF-8.
///
/// # Safety
/// `p`, if not null, points to a NUL-terminated string.
unsafe fn c_str<'a>(p: *const c_char, argument: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::null(argument));
    }
    // SAFETY: not null, and NUL-terminated by the caller's contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str()
        .map_err(|e| Failure::argument(format!("{argument}: {s:?} is not UTF-8 ({e})")))
}

/// `N` doubles from `p`.
///
/// # Safety
/// `p`, if not null, points to `N` readable doubles.
unsafe fn read<const N: usize>(p: *const f64, argument: &str) -> Result<[f64; N], Failure> {
    if p.is_null() {
        return Err(Failure::null(argument));
    }
    // SAFETY: not null, and N readable doubles by the caller's contract; no alignment needed.
    Ok(unsafe { p.cast::<[f64; N]>().read_unaligned() })
}

/// The handle behind `p`.
///
/// # Safety
/// `p`, if not null, was returned by `aniso_table_open*` and not closed.
unsafe fn handle<'a>(p: *const AnisoTable, argument: &str) -> Result<&'a ModulusTable, Failure> {
    if p.is_null() {
        return Err(Failure::null(argument));
    }
    // SAFETY: a live handle by the caller's contract; handles are never mutated.
    Ok(unsafe { &(*p).table })
}

/// The crystal-from-global matrix of eq 62 from (w, x, y, z), refusing what the Rust API refuses.
fn orientation(q: [f64; 4], argument: &str) -> Result<DMat3, Failure> {
    crystal_from_global(DQuat::from_xyzw(q[1], q[2], q[3], q[0]))
        .map_err(|e| Failure::argument(format!("{argument}: {e}")))
}

/// A global unit normal, refused if not finite or not of unit length.
fn normal(n: [f64; 3], argument: &str) -> Result<DVec3, Failure> {
    let v = DVec3::from_array(n);
    let length = v.length();
    if !v.is_finite() || !length.is_finite() {
        return Err(Failure::argument(format!(
            "{argument}: the contact normal (x, y, z) = {n:?} is not finite"
        )));
    }
    if length == 0.0 {
        return Err(Failure::argument(format!(
            "{argument}: the contact normal (x, y, z) = {n:?} has length 0: it has no direction"
        )));
    }
    if (length - 1.0).abs() > UNIT_TOLERANCE {
        return Err(Failure::argument(format!(
            "{argument}: the contact normal (x, y, z) = {n:?} has length {length}, not 1 \
             (to {UNIT_TOLERANCE:e}); normalise it first"
        )));
    }
    Ok(v)
}

/// Stores a new handle in `*out`.
///
/// # Safety
/// `out` is not null and writable.
unsafe fn give(out: *mut *mut AnisoTable, table: ModulusTable) {
    let handle = Box::into_raw(Box::new(AnisoTable {
        table: Arc::new(table),
    }));
    // SAFETY: checked non-null and writable by the caller.
    unsafe { out.write(handle) };
}

/// Opens the table file at `path` (a file written by `cargo xtask gen-tables`, such as
/// `tables/zirconia-truncated.bin`). The file is checked (magic bytes, format version,
/// checksum, values); a damaged file is an error, never repaired or regenerated.
///
/// On success `*out` is a new handle, to be released with `aniso_table_close`; on failure
/// `*out` is set to null. Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_TABLE`.
///
/// # Safety
/// `path` is null or a NUL-terminated UTF-8 string; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn aniso_table_open(path: *const c_char, out: *mut *mut AnisoTable) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: checked non-null, writable by the caller's contract.
        unsafe { out.write(std::ptr::null_mut()) };
        // SAFETY: the caller's contract on `path`.
        let path = unsafe { c_str(path, "path") }?;
        let table = contact_table::format::read(Path::new(path)).map_err(|e| match e {
            // An I/O error already names the file.
            TableError::Io { .. } => Failure::table(format!("path: {e}")),
            e => Failure::table(format!("path: {path}: {e}")),
        })?;
        // SAFETY: `out` checked above.
        unsafe { give(out, table) };
        Ok(())
    })
}

/// Opens the committed truncated-law table (eq 37) of the built-in material named `material`
/// (such as "zirconia" or "quartz"; case-insensitive), found as `TableStore` finds it: in the
/// directories of the environment variable `ANISO_DEM_TABLES`, then the workspace's committed
/// `tables/`. The table is checked against the material's elastic constants. Nothing is
/// generated: a missing table is an error naming every path searched.
///
/// On success `*out` is a new handle, to be released with `aniso_table_close`; on failure
/// `*out` is set to null. Status: `ANISO_OK`, `ANISO_ERR_NULL`, `ANISO_ERR_ARGUMENT` (not
/// UTF-8) or `ANISO_ERR_TABLE` (unknown material, missing or mismatched table).
///
/// # Safety
/// `material` is null or a NUL-terminated string; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn aniso_table_open_builtin(
    material: *const c_char,
    out: *mut *mut AnisoTable,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: checked non-null, writable by the caller's contract.
        unsafe { out.write(std::ptr::null_mut()) };
        // SAFETY: the caller's contract on `material`.
        let name = unsafe { c_str(material, "material") }?;
        let m = Material::builtin(name).ok_or_else(|| {
            Failure::table(format!(
                "material: {name:?} is not a built-in material (built-in: {})",
                Material::builtin_names().join(", ")
            ))
        })?;
        let (table, _path) = TableStore::new()
            .load_existing(&m, Law::Truncated)
            .map_err(|e| Failure::table(format!("material {name:?}: {e}")))?;
        // SAFETY: `out` checked above.
        unsafe { give(out, table) };
        Ok(())
    })
}

/// Releases a handle. Null is allowed and does nothing.
///
/// # Safety
/// `table` is null or a handle from `aniso_table_open*` not yet closed, which no other thread
/// is using; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn aniso_table_close(table: *mut AnisoTable) {
    if table.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a live handle made by `Box::into_raw` in `give`, released once.
        drop(unsafe { Box::from_raw(table) });
    }));
}

/// The per-body modulus Ẽ*_B (Pa) of a body of `table` with orientation `q` along the global
/// unit normal `n`: the lookup at n^X = Rᵀ n (eq 60a), R from `q` by eq 62.
///
/// `q` is (w, x, y, z), a unit quaternion rotating body (crystal) axes to global axes; q and −q
/// are the same orientation. `q` and `n` must be finite and of unit length to 1e-9.
/// Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`; `*e_out` is written on success
/// only.
///
/// # Safety
/// `table` is null or a live handle; `q` is null or points to 4 doubles, `n` to 3; `e_out` is
/// null or writable.
#[no_mangle]
pub unsafe extern "C" fn aniso_body_modulus(
    table: *const AnisoTable,
    q: *const f64,
    n: *const f64,
    e_out: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract on each pointer.
        let (t, q, n) = unsafe {
            (
                handle(table, "table")?,
                read::<4>(q, "q")?,
                read::<3>(n, "n")?,
            )
        };
        if e_out.is_null() {
            return Err(Failure::null("e_out"));
        }
        let rt = orientation(q, "q")?;
        let n = normal(n, "n")?;
        let e = body_modulus(t, &rt, n);
        // SAFETY: checked non-null, writable by the caller's contract.
        unsafe { e_out.write(e) };
        Ok(())
    })
}

/// The composite modulus Ẽ* (Pa) of two bodies in contact along the global unit normal `n`
/// (eq 40: Ẽ* = E₁E₂/(E₁ + E₂) with each body's Ẽ*_B as in `aniso_body_modulus`).
///
/// `t2 = NULL` makes body 2 rigid (a rigid wall: Ẽ* = Ẽ*_B of body 1), and `q2` is then ignored
/// and may be null. An elastic wall of some material is body 2 with that material's table and
/// the wall's orientation. Quaternions are (w, x, y, z), body to global, unit to 1e-9; `n` is
/// unit to 1e-9. Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`; `*e_out` is
/// written on success only.
///
/// # Safety
/// `t1` is null or a live handle, `t2` null or a live handle; `q1` and `q2` are null or point to
/// 4 doubles, `n` to 3; `e_out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn aniso_composite_modulus(
    t1: *const AnisoTable,
    q1: *const f64,
    t2: *const AnisoTable,
    q2: *const f64,
    n: *const f64,
    e_out: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract on each pointer.
        let (t1, q1, n) = unsafe { (handle(t1, "t1")?, read::<4>(q1, "q1")?, read::<3>(n, "n")?) };
        let body2 = if t2.is_null() {
            None
        } else {
            // SAFETY: the caller's contract on `t2` and `q2`.
            Some(unsafe { (handle(t2, "t2")?, read::<4>(q2, "q2")?) })
        };
        if e_out.is_null() {
            return Err(Failure::null("e_out"));
        }
        let r1t = orientation(q1, "q1")?;
        let n = normal(n, "n")?;
        let e = match body2 {
            Some((t2, q2)) => {
                let r2t = orientation(q2, "q2")?;
                composite_modulus(t1, &r1t, Some((t2, &r2t)), n)
            }
            None => composite_modulus(t1, &r1t, None, n),
        };
        // SAFETY: checked non-null, writable by the caller's contract.
        unsafe { e_out.write(e) };
        Ok(())
    })
}

/// A C array of `len` doubles as a slice, refusing null and misaligned pointers.
///
/// # Safety
/// `p`, if not null, points to `len` readable doubles that nothing writes during the call.
unsafe fn doubles<'a>(p: *const f64, len: usize, argument: &str) -> Result<&'a [f64], Failure> {
    if p.is_null() {
        return Err(Failure::null(argument));
    }
    if !p.is_aligned() {
        return Err(Failure::argument(format!(
            "{argument}: {p:?} is not aligned to a double"
        )));
    }
    // SAFETY: non-null, aligned, `len` readable doubles by the caller's contract (so the length
    // in bytes fits the address space).
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// The composite moduli Ẽ* (Pa) of `n` contacts at once, equal to the bit to
/// `aniso_composite_modulus` contact by contact (eq 40 in blocks).
///
/// Contact k is between a body of `t1` with orientation `q1[4k..4k+4]` and a body of `t2` with
/// orientation `q2[4k..4k+4]`, along the normal `normals[3k..3k+3]`; its modulus goes to
/// `out[k]`. `t2 = NULL` makes every body 2 rigid (`q2` is then ignored and may be null).
/// Every quaternion and normal is checked before anything is computed: on failure the message
/// names the first bad entry (such as `q1[7]`) and `out` is left untouched. With `n = 0`
/// nothing is read or written. Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`.
///
/// # Safety
/// `t1` is null or a live handle, `t2` null or a live handle; `q1` and `q2` are null or point to
/// `4n` doubles, `normals` to `3n`, `out` to `n` writable doubles that overlap none of the
/// inputs; all aligned as C aligns doubles.
#[no_mangle]
pub unsafe extern "C" fn aniso_composite_moduli(
    t1: *const AnisoTable,
    t2: *const AnisoTable,
    n: usize,
    q1: *const f64,
    q2: *const f64,
    normals: *const f64,
    out: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract on each pointer.
        let t1 = unsafe { handle(t1, "t1") }?;
        let t2 = if t2.is_null() {
            None
        } else {
            // SAFETY: the caller's contract on `t2`.
            Some(unsafe { handle(t2, "t2") }?)
        };
        if n == 0 {
            return Ok(());
        }
        let too_many = || Failure::argument(format!("n: {n} contacts do not fit in memory"));
        let (n4, n3) = (
            n.checked_mul(4).ok_or_else(too_many)?,
            n.checked_mul(3).ok_or_else(too_many)?,
        );
        // SAFETY: the caller's contract on `q1`, `normals`.
        let (q1s, ns) = unsafe { (doubles(q1, n4, "q1")?, doubles(normals, n3, "normals")?) };
        let q2s = match t2 {
            // SAFETY: the caller's contract on `q2`.
            Some(_) => Some(unsafe { doubles(q2, n4, "q2") }?),
            None => None,
        };
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        if !out.is_aligned() {
            return Err(Failure::argument(format!(
                "out: {out:?} is not aligned to a double"
            )));
        }
        let quaternions = |qs: &[f64], name: &str| -> Result<Vec<DMat3>, Failure> {
            qs.chunks_exact(4)
                .enumerate()
                .map(|(k, q)| orientation([q[0], q[1], q[2], q[3]], &format!("{name}[{k}]")))
                .collect()
        };
        let r1 = quaternions(q1s, "q1")?;
        let normals: Vec<DVec3> = ns
            .chunks_exact(3)
            .enumerate()
            .map(|(k, v)| normal([v[0], v[1], v[2]], &format!("normals[{k}]")))
            .collect::<Result<_, _>>()?;
        // SAFETY: non-null, aligned, `n` writable doubles overlapping no input by the caller's
        // contract.
        let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
        match (t2, q2s) {
            (Some(t2), Some(q2s)) => {
                let r2 = quaternions(q2s, "q2")?;
                contact_table::batch::composite_moduli(
                    t1,
                    t2,
                    |k| (&r1[k], &r2[k], normals[k]),
                    out,
                );
            }
            _ => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = composite_modulus(t1, &r1[k], None, normals[k]);
                }
            }
        }
        Ok(())
    })
}

/// The crystal-from-global matrices Rᵀ (eq 62) of `n` orientations at once, for
/// `aniso_composite_moduli_indexed`: quaternion k is `q[4k..4k+4]`, (w, x, y, z), unit to 1e-9;
/// its matrix goes to `out[9k..9k+9]` column by column (`out[9k + 3c + r]` = Rᵀ row r,
/// column c), the matrix `aniso_composite_modulus` forms from it. On failure the message names
/// the first bad entry (such as `q[7]`) and `out` is left untouched. With `n = 0`
/// nothing is read or written. Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`.
///
/// # Safety
/// `q` is null or points to `4n` doubles, `out` to `9n` writable doubles that do not overlap
/// `q`; both aligned as C aligns doubles.
#[no_mangle]
pub unsafe extern "C" fn aniso_orientation_matrices(n: usize, q: *const f64, out: *mut f64) -> i32 {
    guard(|| {
        if n == 0 {
            return Ok(());
        }
        let n4 = n.checked_mul(4).ok_or_else(|| {
            Failure::argument(format!("n: {n} orientations do not fit in memory"))
        })?;
        // SAFETY: the caller's contract on `q`.
        let qs = unsafe { doubles(q, n4, "q") }?;
        let out = matrices_mut(out, n)?;
        // Every quaternion is checked before anything is written.
        for (k, q) in qs.chunks_exact(4).enumerate() {
            orientation([q[0], q[1], q[2], q[3]], "q").map_err(|e| indexed(e, "q", k))?;
        }
        for (q, o) in qs.chunks_exact(4).zip(out.iter_mut()) {
            *o = orientation([q[0], q[1], q[2], q[3]], "q")?;
        }
        Ok(())
    })
}

/// A refusal of argument `name` as a refusal of its entry `name[k]` (the message is formed only
/// on failure, so that the checks of a batch allocate nothing).
fn indexed(f: Failure, name: &str, k: usize) -> Failure {
    let rest = f.message.strip_prefix(name).unwrap_or(&f.message);
    Failure {
        status: f.status,
        message: format!("{name}[{k}]{rest}"),
    }
}

/// `n` writable matrices at `p`, refusing null and misaligned pointers.
fn matrices_mut<'a>(p: *mut f64, n: usize) -> Result<&'a mut [DMat3], Failure> {
    if p.is_null() {
        return Err(Failure::null("out"));
    }
    if !p.is_aligned() {
        return Err(Failure::argument(format!(
            "out: {p:?} is not aligned to a double"
        )));
    }
    if n.checked_mul(std::mem::size_of::<DMat3>()).is_none() {
        return Err(Failure::argument(format!(
            "n: {n} matrices do not fit in memory"
        )));
    }
    // SAFETY: `DMat3` is three `DVec3` columns of three f64 (repr(C), align 8, no padding), so
    // `9n` writable doubles that overlap nothing else, by the caller's contract, are `n`
    // matrices.
    Ok(unsafe { std::slice::from_raw_parts_mut(p.cast::<DMat3>(), n) })
}

/// The composite moduli Ẽ* (Pa) of `n` contacts between bodies given by index, equal to the bit
/// to `aniso_composite_modulus` contact by contact (eq 40 in blocks, as
/// `aniso_composite_moduli`).
///
/// `matrices` holds `n_bodies` crystal-from-global matrices as `aniso_orientation_matrices`
/// writes them (9 doubles each). Contact k is between body `body1[k]`, of table `t1`, and body
/// `body2[k]`, of table `t2`, along the global unit normal `normals[3k..3k+3]`; its modulus
/// goes to `out[k]`. `t2 = NULL` makes every body 2 rigid (`body2` is then ignored and may be
/// null). Every index (in 0..n_bodies) and normal is checked before anything is computed: on
/// failure the message names the first bad entry (such as `body2[7]` or `normals[7]`) and
/// `out` is left untouched. With `n = 0` nothing is read or written. Status: `ANISO_OK`,
/// `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`.
///
/// # Safety
/// `t1` is null or a live handle, `t2` null or a live handle; `matrices` is null or points to
/// `9 n_bodies` doubles, `body1` and `body2` to `n` ints, `normals` to `3n` doubles, `out` to `n`
/// writable doubles that overlap none of the inputs; all aligned as C aligns them.
#[no_mangle]
pub unsafe extern "C" fn aniso_composite_moduli_indexed(
    t1: *const AnisoTable,
    t2: *const AnisoTable,
    n_bodies: usize,
    matrices: *const f64,
    n: usize,
    body1: *const i32,
    body2: *const i32,
    normals: *const f64,
    out: *mut f64,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract on the handles.
        let t1 = unsafe { handle(t1, "t1") }?;
        let t2 = if t2.is_null() {
            None
        } else {
            // SAFETY: the caller's contract on `t2`.
            Some(unsafe { handle(t2, "t2") }?)
        };
        if n == 0 {
            return Ok(());
        }
        let too_many = || Failure::argument(format!("n: {n} contacts do not fit in memory"));
        let n3 = n.checked_mul(3).ok_or_else(too_many)?;
        let nine = n_bodies.checked_mul(9).ok_or_else(|| {
            Failure::argument(format!("n_bodies: {n_bodies} do not fit in memory"))
        })?;
        // SAFETY: the caller's contract on `matrices` and `normals`.
        let (m, ns) = unsafe {
            (
                doubles(matrices, nine, "matrices")?,
                doubles(normals, n3, "normals")?,
            )
        };
        // SAFETY: as in `matrices_mut`: 9 n_bodies aligned doubles are n_bodies matrices.
        let m = unsafe { std::slice::from_raw_parts(m.as_ptr().cast::<DMat3>(), n_bodies) };
        let indices = |p: *const i32, name: &str| -> Result<&[i32], Failure> {
            if p.is_null() {
                return Err(Failure::null(name));
            }
            if !p.is_aligned() {
                return Err(Failure::argument(format!(
                    "{name}: {p:?} is not aligned to an int"
                )));
            }
            // SAFETY: non-null, aligned, `n` readable ints by the caller's contract.
            let b = unsafe { std::slice::from_raw_parts(p, n) };
            if let Some((k, i)) = b
                .iter()
                .enumerate()
                .find(|(_, &i)| i < 0 || i as usize >= n_bodies)
            {
                return Err(Failure::argument(format!(
                    "{name}[{k}]: body {i} is not in 0..{n_bodies}"
                )));
            }
            Ok(b)
        };
        let b1 = indices(body1, "body1")?;
        let b2 = match t2 {
            Some(_) => Some(indices(body2, "body2")?),
            None => None,
        };
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        if !out.is_aligned() {
            return Err(Failure::argument(format!(
                "out: {out:?} is not aligned to a double"
            )));
        }
        for (k, v) in ns.chunks_exact(3).enumerate() {
            normal([v[0], v[1], v[2]], "normals").map_err(|e| indexed(e, "normals", k))?;
        }
        let nk = |k: usize| DVec3::new(ns[3 * k], ns[3 * k + 1], ns[3 * k + 2]);
        // SAFETY: non-null, aligned, `n` writable doubles overlapping no input by the caller's
        // contract.
        let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
        match (t2, b2) {
            (Some(t2), Some(b2)) => contact_table::batch::composite_moduli(
                t1,
                t2,
                |k| (&m[b1[k] as usize], &m[b2[k] as usize], nk(k)),
                out,
            ),
            _ => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = composite_modulus(t1, &m[b1[k] as usize], None, nk(k));
                }
            }
        }
        Ok(())
    })
}

/// The checks of `aniso_sphere_force` on one contact's arguments.
fn force_arguments(e_star: f64, r_eff: f64, delta: f64, at: &str) -> Result<(), Failure> {
    if !(e_star.is_finite() && e_star > 0.0) {
        return Err(Failure::argument(format!(
            "e_star{at}: the composite modulus {e_star:e} Pa is not finite and positive"
        )));
    }
    if !(r_eff.is_finite() && r_eff > 0.0) {
        return Err(Failure::argument(format!(
            "r_eff{at}: the composite radius {r_eff:e} m is not finite and positive"
        )));
    }
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(Failure::argument(format!(
            "delta{at}: the overlap {delta:e} m is not finite and non-negative"
        )));
    }
    Ok(())
}

/// `aniso_sphere_force` for `n` contacts at once, the same bits: contact k's force goes to
/// `force[k]` and, unless `stiffness` is null, its stiffness to `stiffness[k]`, from
/// `e_star[k]`, `r_eff[k]` and `delta[k]`. Every argument is checked first: on failure the
/// message names the first bad entry (such as `delta[7]`) and nothing is written. With `n = 0`
/// nothing is read or written. Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`.
///
/// # Safety
/// `e_star`, `r_eff` and `delta` are null or point to `n` doubles; `force` and `stiffness` are
/// null or point to `n` writable doubles that overlap none of the inputs nor each other; all
/// aligned as C aligns doubles.
#[no_mangle]
pub unsafe extern "C" fn aniso_sphere_forces(
    n: usize,
    e_star: *const f64,
    r_eff: *const f64,
    delta: *const f64,
    force: *mut f64,
    stiffness: *mut f64,
) -> i32 {
    guard(|| {
        if n == 0 {
            return Ok(());
        }
        // SAFETY: the caller's contract on the inputs.
        let (e, r, d) = unsafe {
            (
                doubles(e_star, n, "e_star")?,
                doubles(r_eff, n, "r_eff")?,
                doubles(delta, n, "delta")?,
            )
        };
        let writable = |p: *mut f64, name: &str| -> Result<(), Failure> {
            if p.is_null() {
                return Err(Failure::null(name));
            }
            if !p.is_aligned() {
                return Err(Failure::argument(format!(
                    "{name}: {p:?} is not aligned to a double"
                )));
            }
            Ok(())
        };
        writable(force, "force")?;
        if !stiffness.is_null() {
            writable(stiffness, "stiffness")?;
        }
        for k in 0..n {
            force_arguments(e[k], r[k], d[k], "").map_err(|f| {
                let (name, rest) = f.message.split_once(':').unwrap_or(("", &f.message));
                Failure::argument(format!("{name}[{k}]:{rest}"))
            })?;
        }
        // SAFETY: checked non-null and aligned; `n` writable doubles overlapping nothing else by
        // the caller's contract.
        let f = unsafe { std::slice::from_raw_parts_mut(force, n) };
        for k in 0..n {
            f[k] = sphere_force(e[k], r[k], d[k]).0;
        }
        if !stiffness.is_null() {
            // SAFETY: as for `force`.
            let s = unsafe { std::slice::from_raw_parts_mut(stiffness, n) };
            for k in 0..n {
                s[k] = sphere_force(e[k], r[k], d[k]).1;
            }
        }
        Ok(())
    })
}

/// The spherical Hertz force (N) and stiffness dF/dδ (N/m) of eq 41:
/// F = (4/3) Ẽ* R^½ δ^{3/2}, dF/dδ = 2 Ẽ* (R δ)^½, for the composite modulus `e_star` (Pa,
/// finite and > 0), the composite radius `r_eff` = R₁R₂/(R₁ + R₂) (m, finite and > 0; the
/// sphere's radius against a flat wall) and the overlap `delta` (m, finite and ≥ 0).
/// Status: `ANISO_OK`, `ANISO_ERR_NULL` or `ANISO_ERR_ARGUMENT`; the outputs are written on
/// success only.
///
/// # Safety
/// `force` and `stiffness` are null or writable.
#[no_mangle]
pub unsafe extern "C" fn aniso_sphere_force(
    e_star: f64,
    r_eff: f64,
    delta: f64,
    force: *mut f64,
    stiffness: *mut f64,
) -> i32 {
    guard(|| {
        if force.is_null() {
            return Err(Failure::null("force"));
        }
        if stiffness.is_null() {
            return Err(Failure::null("stiffness"));
        }
        force_arguments(e_star, r_eff, delta, "")?;
        let (f, k) = sphere_force(e_star, r_eff, delta);
        // SAFETY: both checked non-null, writable by the caller's contract.
        unsafe {
            force.write(f);
            stiffness.write(k);
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests;
