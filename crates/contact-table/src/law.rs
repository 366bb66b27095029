//! The fast contact law a DEM calls: the composite modulus from tables (Algorithm 3 of
//! Appendix E, eq 40), the spherical force (eq 41) with its stiffness, and the elliptic force
//! (eq 39) with the eccentricity of eq 38 from a 1-D table ([`EccentricityTable`], feature
//! `generate`: it is computed at start-up from contact-exact's Newton solve).

#[cfg(feature = "generate")]
use contact_exact::elliptic::{eccentricity, Gap};
#[cfg(feature = "generate")]
use contact_exact::integrals::Integrals;
use glam::{DMat3, DQuat, DVec3};

use crate::table::ModulusTable;
use crate::TableError;

/// The crystal-from-global matrix Rᵀ that the lookups take (eq 60a: n^X = Rᵀ n) of a body whose
/// orientation is the unit quaternion `q`, with Euler parameters (ε₀, ε₁, ε₂, ε₃) = (w, x, y, z).
/// R maps crystal components to global ones and is built by eq 62 of Appendix G; q and −q give
/// the same R. A `q` whose length differs from 1 by more than 1e-9, or that is not finite, is an
/// error: it would scale and shear the normal instead of rotating it.
pub fn crystal_from_global(q: DQuat) -> Result<DMat3, TableError> {
    let length = q.length();
    if !length.is_finite() || (length - 1.0).abs() > 1e-9 {
        return Err(TableError::NotUnitQuaternion {
            q: [q.w, q.x, q.y, q.z],
            length,
        });
    }
    let (e0, e1, e2, e3) = (q.w, q.x, q.y, q.z);
    // Eq 62, row by row: R_ij = e_i^𝒳 · e_j^X.
    let r = [
        [
            e0 * e0 + e1 * e1 - 0.5,
            e1 * e2 - e0 * e3,
            e1 * e3 + e0 * e2,
        ],
        [
            e1 * e2 + e0 * e3,
            e0 * e0 + e2 * e2 - 0.5,
            e2 * e3 - e0 * e1,
        ],
        [
            e1 * e3 - e0 * e2,
            e2 * e3 + e0 * e1,
            e0 * e0 + e3 * e3 - 0.5,
        ],
    ];
    // Rᵀ's columns are R's rows.
    Ok(DMat3::from_cols_array_2d(&r) * 2.0)
}

/// [`composite_modulus`] from the bodies' orientations as unit quaternions (Appendix G,
/// [`crystal_from_global`]): Algorithm 3 as the paper states it. `None` for body 2 is a rigid
/// body. For many contacts, convert each body once and use [`composite_modulus`] or
/// [`crate::batch`].
pub fn composite_modulus_of_orientations(
    t1: &ModulusTable,
    q1: DQuat,
    body2: Option<(&ModulusTable, DQuat)>,
    n_global: DVec3,
) -> Result<f64, TableError> {
    let r1t = crystal_from_global(q1)?;
    Ok(match body2 {
        Some((t2, q2)) => {
            composite_modulus(t1, &r1t, Some((t2, &crystal_from_global(q2)?)), n_global)
        }
        None => composite_modulus(t1, &r1t, None, n_global),
    })
}

/// Ẽ*_B of one body along the global normal `n`, given the transpose of its orientation matrix
/// (R maps crystal to global components, eq 60a: n^X = Rᵀ n).
#[inline(always)]
pub fn body_modulus(table: &ModulusTable, r_transpose: &DMat3, n_global: DVec3) -> f64 {
    table.lookup(*r_transpose * n_global)
}

/// Composite modulus of eq 40 from one or two tables (Algorithm 3). `None` for body 2 is a rigid
/// body (zero compliance). The same n serves both bodies: Ẽ* is even in n.
#[inline]
pub fn composite_modulus(
    t1: &ModulusTable,
    r1t: &DMat3,
    body2: Option<(&ModulusTable, &DMat3)>,
    n_global: DVec3,
) -> f64 {
    let e1 = body_modulus(t1, r1t, n_global);
    match body2 {
        Some((t2, r2t)) => {
            let e2 = body_modulus(t2, r2t, n_global);
            e1 * e2 / (e1 + e2)
        }
        None => e1,
    }
}

/// Spherical Hertz force and stiffness (eq 41): F = 4/3 Ẽ* R^½ δ^{3/2}, dF/dδ = 2 Ẽ* (Rδ)^½,
/// with composite radius R (m) and overlap δ ≥ 0 (m).
#[inline(always)]
pub fn sphere_force(e_star: f64, r_eff: f64, delta: f64) -> (f64, f64) {
    let root = (r_eff * delta).sqrt();
    let stiffness = 2.0 * e_star * root;
    (stiffness * delta * (2.0 / 3.0), stiffness)
}

#[cfg(feature = "generate")]
/// e(e_g) and the force factor κ(e_g) = (4π/3) I₁^{1/2} / I₀^{3/2} (so that eq 39 reads
/// F = κ Ẽ* M^{−1/2} δ^{3/2}) tabulated uniformly in s = atanh(e_g) ∈ [0, atanh(E_G_MAX)] (which
/// is smooth at e_g = 0 and stretches the steep end e_g → 1) with cubic Lagrange interpolation;
/// beyond E_G_MAX the Newton solve of [`contact_exact::elliptic`] is used. Accuracy 1e-10
/// (test `eccentricity_table_matches_newton`), about 20 ns against 2–4 µs for Newton.
#[derive(Clone, Debug)]
pub struct EccentricityTable {
    e: Vec<f64>,
    kappa: Vec<f64>,
    step: f64,
}

#[cfg(feature = "generate")]
/// Upper end of the tabulated gap eccentricity.
pub const E_G_MAX: f64 = 0.98;
#[cfg(feature = "generate")]
const NODES: usize = 512;

#[cfg(feature = "generate")]
/// The elliptic contact from the fast law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FastElliptic {
    pub e: f64,
    pub force: f64,
    pub stiffness: f64,
}

#[cfg(feature = "generate")]
fn exact_nodes(eg: f64) -> (f64, f64) {
    let e = if eg == 0.0 {
        0.0
    } else {
        eccentricity(Gap::new(1.0 - eg * eg, 1.0).expect("valid gap")).expect("converges")
    };
    let i = Integrals::new(e, 0).expect("e < 1");
    (
        e,
        4.0 * std::f64::consts::PI / 3.0 * i.i1[0].sqrt() / i.i0[0].powf(1.5),
    )
}

#[cfg(feature = "generate")]
impl EccentricityTable {
    pub fn new() -> Self {
        // Two ghost nodes beyond each end keep the 4-point stencil inside the table.
        let step = E_G_MAX.atanh() / (NODES - 1) as f64;
        let (e, kappa) = (0..NODES + 2)
            .map(|k| {
                let eg = (step * (k as f64 - 1.0)).tanh();
                let (e, kp) = exact_nodes(eg.abs());
                // e(e_g) is odd and κ(e_g) even in e_g: the ghost node below 0 mirrors.
                (if eg < 0.0 { -e } else { e }, kp)
            })
            .unzip();
        Self { e, kappa, step }
    }

    /// e and κ at gap eccentricity e_g ∈ [0, 1).
    pub fn at(&self, eg: f64) -> (f64, f64) {
        if eg > E_G_MAX {
            return exact_nodes(eg);
        }
        let x = eg.atanh() / self.step + 1.0;
        let i = (x.floor() as usize).clamp(1, NODES - 1);
        let t = x - i as f64;
        let (tm1, tm2, tp1) = (t - 1.0, t - 2.0, t + 1.0);
        let w = [
            -t * tm1 * tm2 / 6.0,
            tp1 * tm1 * tm2 * 0.5,
            -tp1 * t * tm2 * 0.5,
            tp1 * t * tm1 / 6.0,
        ];
        let f = |v: &[f64]| w[0] * v[i - 1] + w[1] * v[i] + w[2] * v[i + 1] + w[3] * v[i + 2];
        (f(&self.e), f(&self.kappa))
    }

    /// Eq 39: F = κ Ẽ* M^{−1/2} δ^{3/2} for gap coefficients M ≤ N (1/m).
    pub fn force(&self, e_star: f64, m: f64, n: f64, delta: f64) -> FastElliptic {
        let eg = (1.0 - m / n).max(0.0).sqrt();
        let (e, kappa) = self.at(eg);
        let force = kappa * e_star / m.sqrt() * delta.powf(1.5);
        FastElliptic {
            e,
            force,
            stiffness: if delta > 0.0 {
                1.5 * force / delta
            } else {
                0.0
            },
        }
    }
}

#[cfg(feature = "generate")]
impl Default for EccentricityTable {
    fn default() -> Self {
        Self::new()
    }
}
