//! The elasticity (stiffness) tensor ℂ of §3.2 (the constitutive law σ_ij = ℂ_ijkl ε_kl; eq 21
//! of the paper prints ε = ℂσ by mistake, see docs/errata.md), its Voigt form, its compliance 𝕊 and its
//! rotation.
//!
//! # Voigt convention
//!
//! The 6 × 6 matrix `C` uses the index order 1 = 11, 2 = 22, 3 = 33, 4 = 23, 5 = 13, 6 = 12 and acts
//! on *engineering* strains (γ_23 = 2ε_23, …), so that `σ_α = C_αβ ε_β` with
//! `ε = (ε11, ε22, ε33, 2ε23, 2ε13, 2ε12)`. With that convention the fourth-order tensor is read off
//! without any factor, `ℂ_ijkl = C_{α(ij) β(kl)}`, and the stored energy is `½ εᵀ C ε`, so Born
//! stability is exactly "the Voigt matrix is positive definite".
//!
//! The compliance matrix `s = C⁻¹` acts the other way, `ε_α = s_αβ σ_β`, and the fourth-order
//! compliance carries the engineering-strain factors: `𝕊_ijkl = s_αβ / (f_α f_β)` with `f = 1` for
//! α ≤ 3 and `f = 2` for α ≥ 4 (so `𝕊_2323 = s_44 / 4`, `𝕊_1123 = s_14 / 2`).
//!
//! All values are in pascals.

use glam::{DMat3, DQuat, DVec3};

use crate::error::ElasticError;

/// Voigt index of the tensor index pair (i, j), 0-based: 11→0, 22→1, 33→2, 23→3, 13→4, 12→5.
#[inline]
pub const fn voigt_index(i: usize, j: usize) -> usize {
    match (i, j) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (1, 2) | (2, 1) => 3,
        (0, 2) | (2, 0) => 4,
        _ => 5,
    }
}

/// Relative tolerance on the symmetry C_αβ = C_βα of a Voigt matrix.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// A validated stiffness tensor: finite, symmetric and positive definite (Born-stable).
#[derive(Clone, Debug, PartialEq)]
pub struct Stiffness {
    voigt: [[f64; 6]; 6],
}

/// The full fourth-order tensor ℂ_ijkl (Pa), stored densely for fast contractions.
pub type Tensor4 = [[[[f64; 3]; 3]; 3]; 3];

impl Stiffness {
    /// Validates a 6 × 6 Voigt stiffness matrix (Pa).
    ///
    /// Errors name the failing condition: a non-finite entry, an asymmetric pair (relative
    /// difference above [`SYMMETRY_TOLERANCE`]), or a non-positive-definite matrix (with its
    /// smallest eigenvalue). The stored matrix is the exact input.
    pub fn from_voigt(c: [[f64; 6]; 6]) -> Result<Self, ElasticError> {
        for (a, row) in c.iter().enumerate() {
            for (b, &v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ElasticError::NonFinite {
                        entry: format!("C{}{}", a + 1, b + 1),
                        value: v,
                    });
                }
            }
        }
        let scale = c
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        for a in 0..6 {
            for b in (a + 1)..6 {
                if (c[a][b] - c[b][a]).abs() > SYMMETRY_TOLERANCE * scale {
                    return Err(ElasticError::Asymmetric {
                        i: a + 1,
                        j: b + 1,
                        cij: c[a][b],
                        cji: c[b][a],
                    });
                }
            }
        }
        let eig = symmetric_eigenvalues(c);
        let min = eig.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = eig.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        // A positive definite matrix whose condition number exceeds 1e12 is numerically singular
        // for everything downstream; treat it as not positive definite.
        if min <= 1e-12 * max.abs() || max <= 0.0 {
            return Err(ElasticError::NotPositiveDefinite {
                min_eigenvalue: min,
                max_eigenvalue: max,
            });
        }
        Ok(Self { voigt: c })
    }

    /// Isotropic stiffness from Young's modulus `e` (Pa) and Poisson's ratio `nu`
    /// (−1 < ν < ½ for stability).
    pub fn isotropic(e: f64, nu: f64) -> Result<Self, ElasticError> {
        if !(e.is_finite() && nu.is_finite()) || e <= 0.0 || nu <= -1.0 || nu >= 0.5 {
            return Err(ElasticError::InvalidIsotropic { e, nu });
        }
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = e / (2.0 * (1.0 + nu));
        let mut c = [[0.0; 6]; 6];
        for (a, row) in c.iter_mut().enumerate().take(3) {
            for (b, v) in row.iter_mut().enumerate().take(3) {
                *v = if a == b { lambda + 2.0 * mu } else { lambda };
            }
        }
        for a in 3..6 {
            c[a][a] = mu;
        }
        Self::from_voigt(c)
    }

    /// The Voigt matrix (Pa), order 11, 22, 33, 23, 13, 12, engineering shear strains.
    pub fn voigt(&self) -> &[[f64; 6]; 6] {
        &self.voigt
    }

    /// Voigt entry C_ab with 1-based indices as written in the literature (`c(1, 1)` is C11).
    pub fn c(&self, a: usize, b: usize) -> f64 {
        self.voigt[a - 1][b - 1]
    }

    /// The fourth-order tensor ℂ_ijkl (Pa).
    pub fn tensor(&self) -> Tensor4 {
        let mut t = [[[[0.0; 3]; 3]; 3]; 3];
        for (i, ti) in t.iter_mut().enumerate() {
            for (j, tij) in ti.iter_mut().enumerate() {
                for (k, tijk) in tij.iter_mut().enumerate() {
                    for (l, v) in tijk.iter_mut().enumerate() {
                        *v = self.voigt[voigt_index(i, j)][voigt_index(k, l)];
                    }
                }
            }
        }
        t
    }

    /// The Voigt compliance matrix s = C⁻¹ (1/Pa), acting on stresses to give engineering strains.
    pub fn compliance_voigt(&self) -> [[f64; 6]; 6] {
        invert6(self.voigt)
    }

    /// The fourth-order compliance 𝕊_ijkl (1/Pa), with ε_ij = 𝕊_ijkl σ_kl.
    pub fn compliance_tensor(&self) -> Tensor4 {
        let s = self.compliance_voigt();
        let f = |a: usize| if a < 3 { 1.0 } else { 2.0 };
        let mut t = [[[[0.0; 3]; 3]; 3]; 3];
        for (i, ti) in t.iter_mut().enumerate() {
            for (j, tij) in ti.iter_mut().enumerate() {
                for (k, tijk) in tij.iter_mut().enumerate() {
                    for (l, v) in tijk.iter_mut().enumerate() {
                        let (a, b) = (voigt_index(i, j), voigt_index(k, l));
                        *v = s[a][b] / (f(a) * f(b));
                    }
                }
            }
        }
        t
    }

    /// The tensor of a crystal rotated by `r`: ℂ'_ijkl = R_ia R_jb R_kc R_ld ℂ_abcd.
    ///
    /// `r` maps crystal-frame components to the new frame (v' = R v); it must be a proper rotation
    /// (orthonormal to 1e-9, determinant +1).
    pub fn rotated(&self, r: DMat3) -> Result<Self, ElasticError> {
        check_rotation(r)?;
        let c = self.tensor();
        let rm = |i: usize, a: usize| r.col(a)[i];
        let mut out = [[0.0; 6]; 6];
        // Only the 21 independent Voigt entries are needed.
        for p in 0..6 {
            for q in p..6 {
                let (i, j) = VOIGT_PAIRS[p];
                let (k, l) = VOIGT_PAIRS[q];
                let mut sum = 0.0;
                for (a, ca) in c.iter().enumerate() {
                    let ra = rm(i, a);
                    if ra == 0.0 {
                        continue;
                    }
                    for (b, cab) in ca.iter().enumerate() {
                        let rab = ra * rm(j, b);
                        if rab == 0.0 {
                            continue;
                        }
                        for (cc, cabc) in cab.iter().enumerate() {
                            let rabc = rab * rm(k, cc);
                            for (d, v) in cabc.iter().enumerate() {
                                sum += rabc * rm(l, d) * v;
                            }
                        }
                    }
                }
                out[p][q] = sum;
                out[q][p] = sum;
            }
        }
        Self::from_voigt(out)
    }

    /// The tensor rotated by a unit quaternion (see [`Stiffness::rotated`]).
    pub fn rotated_by_quat(&self, q: DQuat) -> Result<Self, ElasticError> {
        let len = q.length();
        if !len.is_finite() || (len - 1.0).abs() > 1e-9 {
            return Err(ElasticError::InvalidRotation(format!(
                "quaternion is not of unit length (|q| = {len})"
            )));
        }
        self.rotated(DMat3::from_quat(q))
    }

    /// Zener's anisotropy ratio 2C44/(C11 − C12) (eq 51), meaningful for cubic crystals.
    pub fn zener_ratio(&self) -> f64 {
        2.0 * self.c(4, 4) / (self.c(1, 1) - self.c(1, 2))
    }

    /// The symmetric contraction {ab}_jk = a_i ℂ_ijkm b_m of eq 24.
    pub fn ab(&self, a: DVec3, b: DVec3) -> DMat3 {
        ab_matrix(&self.tensor(), a, b)
    }
}

/// Tensor index pairs of the six Voigt indices.
pub const VOIGT_PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];

/// {ab}_jk = a_i ℂ_ijkm b_m (eq 24), returned as a glam matrix with element (j, k) in column k.
#[inline]
pub fn ab_matrix(c: &Tensor4, a: DVec3, b: DVec3) -> DMat3 {
    let a = a.to_array();
    let b = b.to_array();
    let mut m = [[0.0; 3]; 3]; // m[k][j] (column-major)
    for (i, ci) in c.iter().enumerate() {
        for (j, cij) in ci.iter().enumerate() {
            for (k, cijk) in cij.iter().enumerate() {
                let mut s = 0.0;
                for (mm, v) in cijk.iter().enumerate() {
                    s += v * b[mm];
                }
                m[k][j] += a[i] * s;
            }
        }
    }
    DMat3::from_cols_array_2d(&m)
}

/// Checks that `r` is a proper rotation matrix to 1e-9.
pub fn check_rotation(r: DMat3) -> Result<(), ElasticError> {
    let rt_r = r.transpose() * r;
    let err = (rt_r - DMat3::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let det = r.determinant();
    if !err.is_finite() || err > 1e-9 || (det - 1.0).abs() > 1e-9 {
        return Err(ElasticError::InvalidRotation(format!(
            "not a proper rotation (|RᵀR − I| = {err:.3e}, det R = {det})"
        )));
    }
    Ok(())
}

/// Eigenvalues of a symmetric N × N matrix by cyclic Jacobi rotations (converged to round-off),
/// in the order of the diagonal they converge to (not sorted).
pub fn symmetric_eigenvalues<const N: usize>(mut a: [[f64; N]; N]) -> [f64; N] {
    for _sweep in 0..100 {
        let off: f64 = (0..N)
            .flat_map(|p| ((p + 1)..N).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        let diag: f64 = (0..N).map(|p| a[p][p] * a[p][p]).sum();
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    std::array::from_fn(|p| a[p][p])
}

/// Inverse of a 6 × 6 matrix by Gauss–Jordan elimination with partial pivoting. The matrix is
/// known to be positive definite here (validated on construction).
fn invert6(m: [[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut a = m;
    let mut inv = [[0.0; 6]; 6];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..6 {
        let piv = (col..6)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        inv.swap(col, piv);
        let d = a[col][col];
        for k in 0..6 {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for r in 0..6 {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for k in 0..6 {
                        a[r][k] -= f * a[col][k];
                        inv[r][k] -= f * inv[col][k];
                    }
                }
            }
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compliance_inverts_stiffness_in_tensor_form() {
        // 𝕊_ijkl ℂ_klmn = ½(δ_im δ_jn + δ_in δ_jm), the identity on symmetric tensors.
        let c = Stiffness::isotropic(200e9, 0.3).unwrap();
        let ct = c.tensor();
        let st = c.compliance_tensor();
        for i in 0..3 {
            for j in 0..3 {
                for m in 0..3 {
                    for n in 0..3 {
                        let mut s = 0.0;
                        for k in 0..3 {
                            for l in 0..3 {
                                s += st[i][j][k][l] * ct[k][l][m][n];
                            }
                        }
                        let id = 0.5
                            * (((i == m) && (j == n)) as i32 as f64
                                + ((i == n) && (j == m)) as i32 as f64);
                        assert!((s - id).abs() < 1e-12, "{i}{j}{m}{n}: {s} vs {id}");
                    }
                }
            }
        }
    }

    #[test]
    fn isotropic_compliance_matches_closed_form() {
        // s11 = 1/E, s12 = −ν/E, s44 = 2(1 + ν)/E (engineering shear).
        let (e, nu) = (70e9, 0.25);
        let s = Stiffness::isotropic(e, nu).unwrap().compliance_voigt();
        assert!((s[0][0] * e - 1.0).abs() < 1e-12);
        assert!((s[0][1] * e + nu).abs() < 1e-12);
        assert!((s[3][3] * e - 2.0 * (1.0 + nu)).abs() < 1e-12);
    }

    #[test]
    fn jacobi_eigenvalues_of_isotropic_matrix() {
        // Isotropic C has eigenvalues 3λ + 2μ (once), 2μ (twice, deviatoric normal), μ (three
        // times, in engineering shear).
        let (e, nu) = (100e9, 0.2);
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = e / (2.0 * (1.0 + nu));
        let mut ev = symmetric_eigenvalues(*Stiffness::isotropic(e, nu).unwrap().voigt());
        ev.sort_by(f64::total_cmp);
        let expect = [mu, mu, mu, 2.0 * mu, 2.0 * mu, 3.0 * lambda + 2.0 * mu];
        for (a, b) in ev.iter().zip(expect) {
            assert!((a - b).abs() < 1e-6 * b, "{a} vs {b}");
        }
    }
}
