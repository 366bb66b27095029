//! Helpers shared by the integration tests: tables generated in memory and random orientations.
#![allow(dead_code)] // each test file uses a part

use aniso_elastic::{Material, Quadrature};
use contact_table::{Grid, Law, ModulusTable};
use glam::{DMat3, DQuat};

/// A table of a built-in material, generated in memory.
pub fn table(name: &str, law: Law, grid: Grid) -> ModulusTable {
    ModulusTable::generate(
        &Material::builtin(name).unwrap(),
        law,
        grid,
        Quadrature::DEFAULT,
        &|_, _| {},
    )
    .unwrap()
}

/// A built-in material's table on its law's default grid.
pub fn default_table(name: &str, law: Law) -> ModulusTable {
    table(name, law, law.default_grid())
}

/// `k` random unit quaternions from a xorshift stream started at `seed` (normalised draws from
/// the cube [−1, 1]⁴: not uniform on the rotations, which no test here needs).
pub fn quaternions(k: usize, seed: u64) -> Vec<DQuat> {
    let mut s = seed;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..k)
        .map(|_| DQuat::from_xyzw(u(), u(), u(), u()).normalize())
        .collect()
}

/// `k` random crystal-from-global matrices (Rᵀ, as the law takes them) from [`quaternions`].
pub fn orientations(k: usize, seed: u64) -> Vec<DMat3> {
    quaternions(k, seed)
        .into_iter()
        .map(|q| DMat3::from_quat(q).transpose())
        .collect()
}
