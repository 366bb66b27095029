//! Four contacts at a time: numbers and vectors lane by lane (structure of arrays), and the
//! vector operations the batched pass 1 computes on them. Each operation is glam's scalar one,
//! operation for operation, so a lane gives the bits of one contact at a time (the force
//! kernel's determinism invariant, `force`); written as plain loops over four lanes, they
//! compile to one AVX2 instruction per operation where the CPU has it.

use glam::DMat3;

/// Four lanes of numbers, one contact per lane.
pub(super) type Lanes = [f64; 4];
/// Four lanes of vectors (component, lane).
pub(super) type Lanes3 = [Lanes; 3];
/// Four lanes of 3 × 3 matrices (column, component, lane), e.g. crystal-from-global rotations.
pub(super) type RotationLanes = [Lanes3; 3];

#[inline(always)]
pub(super) fn lanes(f: impl FnMut(usize) -> f64) -> Lanes {
    std::array::from_fn(f)
}

/// glam's `DVec3::dot`, lane by lane.
#[inline(always)]
pub(super) fn dot(a: &Lanes3, b: &Lanes3) -> Lanes {
    lanes(|l| (a[0][l] * b[0][l]) + (a[1][l] * b[1][l]) + (a[2][l] * b[2][l]))
}

/// glam's `DMat3 * DVec3`, lane by lane.
#[inline(always)]
pub(super) fn mat_vec(m: &RotationLanes, v: &Lanes3) -> Lanes3 {
    let mut out = [[0.0; 4]; 3];
    for c in 0..3 {
        for l in 0..4 {
            out[c][l] = m[0][c][l] * v[0][l] + m[1][c][l] * v[1][l] + m[2][c][l] * v[2][l];
        }
    }
    out
}

/// The matrices `m` (fewer than four: the rest of the lanes the identity), lane by lane.
#[inline(always)]
pub(super) fn matrix_lanes<'a>(m: impl Iterator<Item = &'a DMat3>) -> RotationLanes {
    let mut out = [[[0.0; 4]; 3]; 3];
    let mut lane = 0;
    for (l, r) in m.take(4).enumerate() {
        for (e, x) in r.to_cols_array().into_iter().enumerate() {
            out[e / 3][e % 3][l] = x;
        }
        lane = l + 1;
    }
    for l in lane..4 {
        for (col, c) in out.iter_mut().enumerate() {
            c[col][l] = 1.0;
        }
    }
    out
}
