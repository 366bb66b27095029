//! Interpolation grids over contact directions (the look-up table of §4.1.2 and Appendix D).
//!
//! - [`Grid::LatLong`]: the paper's grid — equispaced α ∈ [0, 2π] and β ∈ [0, π] (eq 35b),
//!   bilinear interpolation. Its poles β = 0, π collapse a whole row of nodes onto one direction,
//!   where α is undefined; interpolation there is still continuous because every node of a pole row
//!   holds the same value.
//! - [`Grid::CubeMap`]: the direction is projected onto the face of the cube [−1, 1]³ that it
//!   pierces. Because Ẽ*(n) = Ẽ*(−n) only three faces are needed (n and −n land on the same point
//!   of the same face). Each face carries a uniform (u, v) grid with two ghost layers whose nodes are
//!   evaluated at their own (valid) directions beyond the face edge, so a stencil never crosses a
//!   face and there are no poles and no seam. Bilinear or tensor-product cubic Lagrange
//!   interpolation (fourth-order accurate, continuous).
//!
//! The cubic cube map, the default, is looked up through its per-cell polynomials
//! ([`CubicCells`]):
//!
//! - `cells.rs`: the polynomials, the public lookups (each dispatching once on
//!   [`crate::cpu::simd`]) and their portable forms;
//! - `avx2.rs`: the f64 AVX2 + FMA kernels, four directions per register;
//! - `avx2_f32.rs`: the single-precision AVX2 + FMA kernels, eight directions per register.
//!
//! Each SIMD kernel's tests, beside it, compare it with its portable twin.

use glam::DVec3;

mod avx2;
mod avx2_f32;
mod cells;

pub use cells::{CellPolynomial, CubicCells};

/// Interpolation within a cube-map face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Interp {
    Bilinear,
    Cubic,
}

/// A grid of contact directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Grid {
    /// `n_alpha` intervals in α ∈ [0, 2π] and `n_beta` intervals in β ∈ [0, π]; nodes include both
    /// ends ((n_alpha + 1) × (n_beta + 1) values).
    LatLong { n_alpha: usize, n_beta: usize },
    /// `cells` intervals per face side, on 3 faces, with [`GHOST`] ghost layers.
    CubeMap { cells: usize, interp: Interp },
}

/// Ghost layers around each cube-map face.
pub const GHOST: usize = 2;

impl Grid {
    /// Checks the resolution is usable (at least 2 cells, at most 4096).
    pub fn validate(&self) -> Result<(), String> {
        let ok = |n: usize| (2..=4096).contains(&n);
        match *self {
            Grid::LatLong { n_alpha, n_beta } if ok(n_alpha) && ok(n_beta) => Ok(()),
            Grid::CubeMap { cells, .. } if ok(cells) => Ok(()),
            g => Err(format!("grid resolution out of range 2..=4096: {g:?}")),
        }
    }

    /// Number of stored values.
    pub fn len(&self) -> usize {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => (n_alpha + 1) * (n_beta + 1),
            Grid::CubeMap { cells, .. } => 3 * (cells + 1 + 2 * GHOST).pow(2),
        }
    }

    /// Always false: a grid has at least one node.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The direction of every node, in storage order.
    pub fn nodes(&self) -> Vec<DVec3> {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => {
                let mut v = Vec::with_capacity(self.len());
                for j in 0..=n_beta {
                    let beta = std::f64::consts::PI * j as f64 / n_beta as f64;
                    for i in 0..=n_alpha {
                        let alpha = std::f64::consts::TAU * i as f64 / n_alpha as f64;
                        // Pole rows hold the exact pole direction.
                        let n = if j == 0 {
                            DVec3::Z
                        } else if j == n_beta {
                            -DVec3::Z
                        } else {
                            aniso_elastic::modulus::normal_from_angles(alpha, beta)
                        };
                        v.push(n);
                    }
                }
                v
            }
            Grid::CubeMap { cells, .. } => {
                let side = cells + 1 + 2 * GHOST;
                let h = 2.0 / cells as f64;
                let mut v = Vec::with_capacity(self.len());
                for face in 0..3 {
                    let (k, a, b) = FACE_AXES[face];
                    for j in 0..side {
                        let vv = -1.0 + h * (j as f64 - GHOST as f64);
                        for i in 0..side {
                            let uu = -1.0 + h * (i as f64 - GHOST as f64);
                            let mut n = [0.0; 3];
                            n[k] = 1.0;
                            n[a] = uu;
                            n[b] = vv;
                            v.push(DVec3::from_array(n).normalize());
                        }
                    }
                }
                v
            }
        }
    }

    /// Interpolates `values` (in [`Grid::nodes`] order) at the unit direction `n`.
    #[inline(always)]
    pub fn interpolate(&self, values: &[f64], n: DVec3) -> f64 {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => latlong(values, n_alpha, n_beta, n),
            Grid::CubeMap {
                cells,
                interp: Interp::Cubic,
            } => cube_cubic(values, cells, n),
            Grid::CubeMap {
                cells,
                interp: Interp::Bilinear,
            } => cube_bilinear(values, cells, n),
        }
    }
}

impl Grid {
    /// Interpolates `N` fields stored node by node (`values[node][component]`, in [`Grid::nodes`]
    /// order) at the unit direction `n`: the cell and weights found once for all components,
    /// each component with the operations of [`Grid::interpolate`], so the same bits.
    #[inline(always)]
    pub fn interpolate_fields<const N: usize>(&self, values: &[[f64; N]], n: DVec3) -> [f64; N] {
        match *self {
            Grid::LatLong { n_alpha, n_beta } => std::array::from_fn(|k| {
                let column: Vec<f64> = values.iter().map(|v| v[k]).collect();
                latlong(&column, n_alpha, n_beta, n)
            }),
            Grid::CubeMap {
                cells,
                interp: Interp::Cubic,
            } => cube_cubic_fields(values, cells, n),
            Grid::CubeMap {
                cells,
                interp: Interp::Bilinear,
            } => cube_bilinear_fields(values, cells, n),
        }
    }
}

/// (pierced axis k, u axis, v axis) of the three faces, cyclic.
const FACE_AXES: [(usize, usize, usize); 3] = [(0, 1, 2), (1, 2, 0), (2, 0, 1)];

#[inline]
fn latlong(values: &[f64], n_alpha: usize, n_beta: usize, n: DVec3) -> f64 {
    let (alpha, beta) = aniso_elastic::modulus::angles_from_normal(n);
    let alpha = if alpha < 0.0 {
        alpha + std::f64::consts::TAU
    } else {
        alpha
    };
    let x = alpha / std::f64::consts::TAU * n_alpha as f64;
    let y = beta / std::f64::consts::PI * n_beta as f64;
    let i = (x as i32 as usize).min(n_alpha - 1);
    let j = (y as i32 as usize).min(n_beta - 1);
    let (tx, ty) = (x - i as f64, y - j as f64);
    let row = n_alpha + 1;
    let v00 = values[j * row + i];
    let v10 = values[j * row + i + 1];
    let v01 = values[(j + 1) * row + i];
    let v11 = values[(j + 1) * row + i + 1];
    (1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11)
}

/// Face, and continuous grid coordinates (x, y) measured in cells from the first ghost node
/// (both ≥ GHOST − ε, so truncation toward zero is the floor). Branch-free face selection: random
/// contact normals would make a branch unpredictable.
#[inline(always)]
fn face_coords(n: DVec3, cells: usize) -> (usize, f64, f64) {
    let a = n.abs();
    let x_wins = a.x >= a.y && a.x >= a.z;
    let y_wins = !x_wins && a.y >= a.z;
    let face = if x_wins {
        0
    } else if y_wins {
        1
    } else {
        2
    };
    // Select (k, u, v) components without indexing by a runtime face.
    let k = if x_wins {
        n.x
    } else if y_wins {
        n.y
    } else {
        n.z
    };
    let u = if x_wins {
        n.y
    } else if y_wins {
        n.z
    } else {
        n.x
    };
    let v = if x_wins {
        n.z
    } else if y_wins {
        n.x
    } else {
        n.y
    };
    let inv = 1.0 / k;
    let scale = 0.5 * cells as f64;
    let off = scale + GHOST as f64;
    (face, u * inv * scale + off, v * inv * scale + off)
}

/// Bilinear interpolation on the cube map: [`cube_bilinear_fields`] of the one field.
#[inline(always)]
fn cube_bilinear(values: &[f64], cells: usize, n: DVec3) -> f64 {
    cube_bilinear_fields(values.as_chunks::<1>().0, cells, n)[0]
}

/// Cubic Lagrange weights for nodes −1, 0, 1, 2 at t ∈ [0, 1].
#[inline(always)]
fn lagrange4(t: f64) -> [f64; 4] {
    let (tm1, tm2, tp1) = (t - 1.0, t - 2.0, t + 1.0);
    [
        -t * tm1 * tm2 * (1.0 / 6.0),
        tp1 * tm1 * tm2 * 0.5,
        -tp1 * t * tm2 * 0.5,
        tp1 * t * tm1 * (1.0 / 6.0),
    ]
}

/// Tensor-product cubic Lagrange interpolation on the cube map: [`cube_cubic_fields`] of the one
/// field.
#[inline(always)]
fn cube_cubic(values: &[f64], cells: usize, n: DVec3) -> f64 {
    cube_cubic_fields(values.as_chunks::<1>().0, cells, n)[0]
}

/// Bilinear interpolation within the cell of the face `n` pierces, for `N` fields at once.
#[inline(always)]
fn cube_bilinear_fields<const N: usize>(values: &[[f64; N]], cells: usize, n: DVec3) -> [f64; N] {
    let side = cells + 1 + 2 * GHOST;
    let (face, x, y) = face_coords(n, cells);
    let i = (x as i32 as usize).min(cells + GHOST - 1);
    let j = (y as i32 as usize).min(cells + GHOST - 1);
    let (tx, ty) = (x - i as f64, y - j as f64);
    let base = face * side * side + j * side + i;
    let v = &values[base..base + side + 2];
    std::array::from_fn(|k| {
        let (v00, v10, v01, v11) = (v[0][k], v[1][k], v[side][k], v[side + 1][k]);
        (1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11)
    })
}

/// Tensor-product cubic Lagrange interpolation on the 4 × 4 stencil around the cell of the face
/// `n` pierces (the stencil stays within the ghost layers), for `N` fields at once.
#[inline(always)]
fn cube_cubic_fields<const N: usize>(values: &[[f64; N]], cells: usize, n: DVec3) -> [f64; N] {
    let side = cells + 1 + 2 * GHOST;
    let (face, x, y) = face_coords(n, cells);
    // The cell [i, i+1] with i in GHOST..GHOST+cells−1: the stencil i−1 … i+2 stays in the ghosts.
    let i = (x as i32 as usize).max(GHOST).min(GHOST + cells - 1);
    let j = (y as i32 as usize).max(GHOST).min(GHOST + cells - 1);
    let wx = lagrange4(x - i as f64);
    let wy = lagrange4(y - j as f64);
    let base = face * side * side + (j - 1) * side + (i - 1);
    // One bounds check for the whole 4 × 4 stencil.
    let block = &values[base..base + 3 * side + 4];
    let mut acc = [0.0; N];
    for (r, wyr) in wy.iter().enumerate() {
        let row: &[[f64; N]; 4] = block[r * side..r * side + 4].try_into().unwrap();
        for (k, a) in acc.iter_mut().enumerate() {
            *a += wyr
                * (wx[0] * row[0][k] + wx[1] * row[1][k] + wx[2] * row[2][k] + wx[3] * row[3][k]);
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Several fields interpolated together give each field's single interpolation to the bit,
    /// on every grid, at directions on every face, edge and corner.
    #[test]
    fn fields_together_equal_each_field_alone() {
        let grids = [
            Grid::LatLong {
                n_alpha: 12,
                n_beta: 7,
            },
            Grid::CubeMap {
                cells: 6,
                interp: Interp::Cubic,
            },
            Grid::CubeMap {
                cells: 5,
                interp: Interp::Bilinear,
            },
        ];
        for g in grids {
            let nodes = g.nodes();
            let fields: Vec<[f64; 3]> = nodes
                .iter()
                .map(|n| {
                    [
                        n.x * n.x + 0.3 * n.y,
                        (n.z * n.y).sin(),
                        1.0 + n.x * n.y * n.z,
                    ]
                })
                .collect();
            let column = |k: usize| -> Vec<f64> { fields.iter().map(|v| v[k]).collect() };
            let dirs = [
                DVec3::new(0.3, -0.5, 0.8),
                DVec3::new(1.0, 1.0, 1.0),
                DVec3::new(-1.0, 1.0, 0.0),
                DVec3::new(0.0, 0.0, -1.0),
                DVec3::new(0.9, 0.1, -0.2),
            ];
            for d in dirs.map(DVec3::normalize) {
                let together = g.interpolate_fields(&fields, d);
                for (k, v) in together.iter().enumerate() {
                    let alone = g.interpolate(&column(k), d);
                    assert_eq!(v.to_bits(), alone.to_bits(), "{g:?} at {d}, field {k}");
                }
            }
        }
    }
}
