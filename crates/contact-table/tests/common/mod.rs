//! Helpers shared by the integration tests: tables (generated in memory, or the committed ones)
//! and random orientations.
#![allow(dead_code)] // each test file uses a part

use aniso_elastic::Material;
use contact_table::random::XorShift64;
use contact_table::{Law, ModulusTable, TableStore};
use glam::{DMat3, DQuat, DVec3};

/// The interpolation tests' directions: a Fibonacci sphere of `k` plus the poles, an axis, a cube
/// corner and a point next to a cube edge.
pub fn directions(k: usize) -> Vec<DVec3> {
    let mut v = aniso_elastic::modulus::fibonacci_sphere(k, 0.37);
    v.extend([
        DVec3::Z,
        -DVec3::Z,
        DVec3::X,
        DVec3::ONE.normalize(),
        DVec3::new(1.0, -1.0, 1e-9).normalize(),
    ]);
    v
}

/// A table of a built-in material, generated in memory.
#[cfg(feature = "generate")]
pub fn table(name: &str, law: Law, grid: contact_table::Grid) -> ModulusTable {
    ModulusTable::generate(
        &Material::builtin(name).unwrap(),
        law,
        grid,
        aniso_elastic::Quadrature::DEFAULT,
        &|_, _| {},
    )
    .unwrap()
}

/// A built-in material's table on its law's default grid: the committed one, which is what
/// generation gives to the byte (test `committed_tables_are_reproducible`).
pub fn default_table(name: &str, law: Law) -> ModulusTable {
    let store = TableStore::with_env(None);
    let (t, _) = store
        .load_existing(&Material::builtin(name).unwrap(), law)
        .unwrap();
    assert_eq!(t.grid(), law.default_grid());
    t
}

/// `k` random unit quaternions from a xorshift stream started at `seed` (normalised draws from
/// the cube [−1, 1]⁴: not uniform on the rotations, which no test here needs).
pub fn quaternions(k: usize, seed: u64) -> Vec<DQuat> {
    assert_ne!(seed, 0, "xorshift has no stream from 0");
    let mut rng = XorShift64::new(seed);
    (0..k).map(|_| rng.cube_quaternion()).collect()
}

/// `k` random crystal-from-global matrices (Rᵀ, as the law takes them) from [`quaternions`].
pub fn orientations(k: usize, seed: u64) -> Vec<DMat3> {
    quaternions(k, seed)
        .into_iter()
        .map(|q| DMat3::from_quat(q).transpose())
        .collect()
}
