//! The tangential law of [`crate::world::friction`] inside the force passes: pass 1 adds each
//! touching pair's tangential force to the particles' force sums beside its normal force, and
//! its torques to the particles' torque sums (a second [`Sink`] of the segment's layout); pass 2
//! adds each wall contact's, then completes the torques as it completes the forces. A pair's
//! new history goes to its slot of the new histories, which every pair of a chunk writes
//! (zero when it does not touch), so that a history lives exactly while its contact touches.
//! With friction off none of this runs.

use glam::{DMat3, DVec3};

use super::lanes::{dot, lanes, mat_vec, Lanes, Lanes3, RotationLanes};
use super::segments::Sink;
use crate::particles::Particles;
use crate::reuse::{lookup_point, CrystalModulusCache, StickCache};
use crate::world::friction::{
    contact_stiffness, rolling_torque, tangential_force, Friction, Tangential,
};

/// What the tangential law reads: the spins, the laws, μ, γ_t, Δt and the committed histories.
pub(super) struct TangentInput<'a> {
    pub(super) angular_velocity: &'a [DVec3],
    pub(super) material: &'a [u16],
    /// Per material.
    pub(super) laws: &'a [Tangential],
    pub(super) mu: f64,
    pub(super) gamma_t: f64,
    /// Rolling resistance μ_r (0 without).
    pub(super) mu_r: f64,
    pub(super) dt: f64,
    /// By pair index of the list (m).
    pub(super) pair: &'a [DVec3],
    /// By particle and wall (m).
    pub(super) wall: &'a [DVec3],
}

/// Where a segment's pairs put their tangential results: the new histories of the segment's
/// pairs (`next[k − k0]` for pair k) and the torque sums; with the modulus reuse keyed by
/// crystal-frame normals and a crystal's tangential tensor, the pairs' reused compliances
/// (`stick[k − k0]`, refreshed with their modulus entries).
pub(super) struct TangentOut<'a> {
    pub(super) next: &'a mut [DVec3],
    pub(super) k0: usize,
    pub(super) torque: Sink<'a>,
    pub(super) stick: Option<&'a mut [StickCache]>,
}

/// One touching pair's geometry and normal force, as pass 1 found them.
#[derive(Clone, Copy)]
pub(super) struct PairContact {
    /// List index, owner i and partner j.
    pub(super) k: usize,
    pub(super) i: usize,
    pub(super) j: usize,
    /// Unit normal from i to j, overlap (m), composite radius (m), normal force (N).
    pub(super) n: DVec3,
    pub(super) delta: f64,
    pub(super) r_eff: f64,
    pub(super) f_n: f64,
}

impl<'a> TangentInput<'a> {
    /// The law of `friction` on the particles `p` with step `dt`, reading the committed
    /// histories (`pair`, `wall`).
    pub(super) fn new(
        friction: &'a Friction,
        p: &'a Particles,
        dt: f64,
        (pair, wall): (&'a [DVec3], &'a [DVec3]),
    ) -> Self {
        Self {
            angular_velocity: &p.angular_velocity,
            material: &p.material,
            laws: &friction.tangential,
            mu: friction.mu,
            gamma_t: friction.gamma_t,
            mu_r: friction.rolling.unwrap_or(0.0),
            dt,
            pair,
            wall,
        }
    }

    /// The crystals' compliances pair `c`'s tensor stiffness uses with the modulus reuse keyed by
    /// crystal-frame normals: when its modulus entry was `refreshed` by this computation, both
    /// bodies' looked up at the entry's lookup points (`reuse::lookup_point` of R₁n and R₂n, as
    /// the batched pass) and stored in `stick`; the stored ones in any case.
    pub(super) fn reused_compliance(
        &self,
        c: &PairContact,
        rot: &[DMat3],
        refreshed: bool,
        stick: &mut StickCache,
    ) -> [[f64; 6]; 2] {
        if refreshed {
            let keys = CrystalModulusCache::keys(c.n, &rot[c.i], &rot[c.j]);
            let voigt = [(c.i, keys[0]), (c.j, keys[1])].map(|(b, m)| {
                match &self.laws[self.material[b] as usize] {
                    Tangential::Anisotropic(table) => table.lookup_voigt(lookup_point(m).1),
                    Tangential::Mindlin { .. } => [0.0; 6],
                }
            });
            *stick = StickCache::new(voigt);
        }
        [stick.voigt(0), stick.voigt(1)]
    }

    /// Pair `c`'s tangential force on j (N; −F_t on i), its new history, and the torques on i
    /// and j (module documentation of `friction`). `radius`, `velocity` and `rot` are the
    /// particles' (indices checked by the caller); `voigt` the crystals' compliances when the
    /// modulus reuse gives them ([`TangentInput::reused_compliance`]), else looked up.
    #[inline(always)]
    pub(super) fn pair_force(
        &self,
        c: PairContact,
        radius: &[f64],
        velocity: &[DVec3],
        rot: &[DMat3],
        voigt: Option<[[f64; 6]; 2]>,
    ) -> (DVec3, DVec3, DVec3, DVec3) {
        let PairContact {
            k,
            i,
            j,
            n,
            delta,
            r_eff,
            f_n,
        } = c;
        let (ri, rj) = (radius[i], radius[j]);
        let (wi, wj) = (self.angular_velocity[i], self.angular_velocity[j]);
        let (li, lj) = (
            &self.laws[self.material[i] as usize],
            &self.laws[self.material[j] as usize],
        );
        let k_t = contact_stiffness(li, &rot[i], Some((lj, &rot[j])), n, delta, r_eff, voigt);
        let v = velocity[j] - velocity[i] - (wi * ri + wj * rj).cross(n);
        let cap = self.mu * f_n;
        let (f, x) = tangential_force(n, v, k_t, self.gamma_t, cap, self.dt, self.pair[k]);
        let arm = -n.cross(f);
        let (ti, tj) = (arm * (ri - 0.5 * delta), arm * (rj - 0.5 * delta));
        let (ti, tj) = self.with_rolling(ti, tj, r_eff, f_n, n, || wi - wj);
        (f, x, ti, tj)
    }

    /// The torques `ti`, `tj` of a pair plus its rolling resistance ([`rolling_torque`]) when
    /// there is one (then the same operations in every pass, so the same bits); `w_rel` gives
    /// ω₁ − ω₂, read only then.
    #[inline(always)]
    pub(super) fn with_rolling(
        &self,
        ti: DVec3,
        tj: DVec3,
        r_eff: f64,
        f_n: f64,
        n: DVec3,
        w_rel: impl FnOnce() -> DVec3,
    ) -> (DVec3, DVec3) {
        if self.mu_r > 0.0 {
            let m = rolling_torque(self.mu_r, r_eff, f_n, n, w_rel());
            (ti + m, tj - m)
        } else {
            (ti, tj)
        }
    }

    /// Particle `i`'s tangential force from wall `wi` (law `wall`: its material's law and
    /// crystal-from-global rotation, None if rigid) at overlap `delta`, normal force `f_n`, the
    /// wall moving at `v_wall`: the force on the particle, its new history and its torque.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn wall_force(
        &self,
        i: usize,
        slot: usize,
        normal: DVec3,
        wall: Option<(&Tangential, &DMat3)>,
        delta: f64,
        f_n: f64,
        v_wall: DVec3,
        (radius, velocity, rot): (f64, DVec3, &DMat3),
    ) -> (DVec3, DVec3, DVec3) {
        // The wall is body 2, the contact normal from the particle to the wall.
        let n = -normal;
        let li = &self.laws[self.material[i] as usize];
        let k_t = contact_stiffness(li, rot, wall, n, delta, radius, None);
        let v = v_wall - velocity - (self.angular_velocity[i] * radius).cross(n);
        let cap = self.mu * f_n;
        let (f, x) = tangential_force(n, v, k_t, self.gamma_t, cap, self.dt, self.wall[slot]);
        let torque = -n.cross(f) * radius;
        let w = || self.angular_velocity[i];
        let (torque, _) = self.with_rolling(torque, DVec3::ZERO, radius, f_n, n, w);
        (-f, x, torque)
    }
}

/// Four contacts' stiffnesses: Mindlin's scalars, or tensors on tangent bases (the fields of
/// [`crate::world::friction::Stiffness`], lane by lane).
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)] // built and used in registers, never stored
pub(super) enum StiffnessLanes {
    Scalar(Lanes),
    Tensor {
        t: [Lanes3; 2],
        k: [[Lanes; 2]; 2],
        k_inv: [[Lanes; 2]; 2],
    },
}

/// A 2 × 2 matrix on the basis `t` applied to `x`, lane by lane (`friction::on_basis`).
#[inline(always)]
fn on_basis(t: &[Lanes3; 2], m: &[[Lanes; 2]; 2], x: &Lanes3) -> Lanes3 {
    let (x1, x2) = (dot(&t[0], x), dot(&t[1], x));
    let mut out = [[0.0; 4]; 3];
    for c in 0..3 {
        for l in 0..4 {
            out[c][l] = t[0][c][l] * (m[0][0][l] * x1[l] + m[0][1][l] * x2[l])
                + t[1][c][l] * (m[1][0][l] * x1[l] + m[1][1][l] * x2[l]);
        }
    }
    out
}

/// Four contacts' crystal compliances, lane by lane: Voigt component (11, 22, 33, 23, 13, 12, as
/// `contact_table::stick::from_voigt`), lane.
pub(super) type VoigtLanes = [Lanes; 6];

/// Four contacts' tensor stiffnesses with the operations of `friction::contact_stiffness` for two
/// crystals, lane by lane (so the same bits as one contact at a time): the tangent basis
/// `n.any_orthonormal_pair()` of each normal `n`, each body's tangential compliance block on it
/// (`friction::crystal_plane_block` of its crystal-from-global rotation `rot[body]` and
/// crystal-frame compliance `voigt[body]`), their sum, and `Stiffness::from_compliance` at
/// contact radius `a`.
#[inline(always)]
pub(super) fn tensor_four(
    n: &Lanes3,
    rot: &[RotationLanes; 2],
    voigt: &[VoigtLanes; 2],
    a: &Lanes,
) -> StiffnessLanes {
    // glam's `any_orthonormal_pair` (Duff et al. 2017), operation for operation.
    let [nx, ny, nz] = n;
    let mut t = [[[0.0; 4]; 3]; 2];
    for l in 0..4 {
        let sign = nz[l].signum();
        let inv = -1.0 / (sign + nz[l]);
        let b = nx[l] * ny[l] * inv;
        t[0][0][l] = 1.0 + sign * nx[l] * nx[l] * inv;
        t[0][1][l] = sign * b;
        t[0][2][l] = -sign * nx[l];
        t[1][0][l] = b;
        t[1][1][l] = sign + ny[l] * ny[l] * inv;
        t[1][2][l] = -ny[l];
    }
    let b1 = plane_block_four(&rot[0], &voigt[0], &t);
    let b2 = plane_block_four(&rot[1], &voigt[1], &t);
    // `Stiffness::from_compliance` of the sum.
    let mut k = [[[0.0; 4]; 2]; 2];
    let mut k_inv = [[[0.0; 4]; 2]; 2];
    for l in 0..4 {
        let (c11, c12, c22) = (
            b1[0][l] + b2[0][l],
            b1[1][l] + b2[1][l],
            b1[2][l] + b2[2][l],
        );
        let det = c11 * c22 - c12 * c12;
        let s = 2.0 * a[l] / det;
        let h = 1.0 / (2.0 * a[l]);
        (k[0][0][l], k[0][1][l]) = (c22 * s, -c12 * s);
        (k[1][0][l], k[1][1][l]) = (-c12 * s, c11 * s);
        (k_inv[0][0][l], k_inv[0][1][l]) = (c11 * h, c12 * h);
        (k_inv[1][0][l], k_inv[1][1][l]) = (c12 * h, c22 * h);
    }
    StiffnessLanes::Tensor { t, k, k_inv }
}

/// `friction::crystal_plane_block` for four contacts: [(R t_a)·C(R t_b)] for (a, b) = (1, 1),
/// (1, 2), (2, 2), lane by lane.
#[inline(always)]
fn plane_block_four(r: &RotationLanes, v: &VoigtLanes, t: &[Lanes3; 2]) -> [Lanes; 3] {
    let [c11, c22, c33, c23, c13, c12] = *v;
    let c = [[c11, c12, c13], [c12, c22, c23], [c13, c23, c33]];
    let (u1, u2) = (mat_vec(r, &t[0]), mat_vec(r, &t[1]));
    let (c1, c2) = (mat_vec(&c, &u1), mat_vec(&c, &u2));
    [dot(&u1, &c1), dot(&u1, &c2), dot(&u2, &c2)]
}

/// `friction::tangential_force` for four contacts at once, with the same operations lane by
/// lane (so the same bits as one contact at a time): normals `n`, relative velocities `v`,
/// committed histories `xi`, stiffnesses `k_t`, caps μ F_n. Returns the forces on body 2 and
/// the new histories. Lanes of zero normal, velocity and history give zero.
#[inline(always)]
pub(super) fn tangential_four(
    n: &Lanes3,
    v: &Lanes3,
    xi: &Lanes3,
    k_t: &StiffnessLanes,
    gamma_t: f64,
    cap: Lanes,
    dt: f64,
) -> (Lanes3, Lanes3) {
    let vn = dot(v, n);
    let vt: Lanes3 = std::array::from_fn(|c| lanes(|l| v[c][l] - n[c][l] * vn[l]));
    let xn = dot(xi, n);
    let mut x: Lanes3 = std::array::from_fn(|c| lanes(|l| xi[c][l] - n[c][l] * xn[l]));
    let (before2, after2) = (dot(xi, xi), dot(&x, &x));
    let scale = lanes(|l| (before2[l] / after2[l]).sqrt());
    for c in &mut x {
        for l in 0..4 {
            c[l] = if after2[l] > 0.0 {
                c[l] * scale[l]
            } else {
                c[l]
            };
        }
    }
    for (c, w) in x.iter_mut().zip(&vt) {
        *c = lanes(|l| c[l] + w[l] * dt);
    }
    let spring = match k_t {
        StiffnessLanes::Scalar(k) => x.map(|c| lanes(|l| c[l] * k[l])),
        StiffnessLanes::Tensor { t, k, .. } => on_basis(t, k, &x),
    };
    let mut f: Lanes3 = std::array::from_fn(|c| lanes(|l| -spring[c][l] - vt[c][l] * gamma_t));
    let magnitude2 = dot(&f, &f);
    // Coulomb's cap, computed for every lane and selected (no branch: which contacts slide is
    // unpredictable).
    let capped: [bool; 4] = std::array::from_fn(|l| magnitude2[l] > cap[l] * cap[l]);
    let ratio = lanes(|l| cap[l] / magnitude2[l].sqrt());
    for c in &mut f {
        for l in 0..4 {
            c[l] = if capped[l] { c[l] * ratio[l] } else { c[l] };
        }
    }
    let loaded: Lanes3 = std::array::from_fn(|c| lanes(|l| f[c][l] + vt[c][l] * gamma_t));
    let back = match k_t {
        StiffnessLanes::Scalar(k) => {
            let inverse = lanes(|l| 1.0 / k[l]);
            loaded.map(|c| lanes(|l| c[l] * inverse[l]))
        }
        StiffnessLanes::Tensor { t, k_inv, .. } => on_basis(t, k_inv, &loaded),
    };
    for (c, b) in x.iter_mut().zip(&back) {
        for l in 0..4 {
            c[l] = if capped[l] { -b[l] } else { c[l] };
        }
    }
    (f, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::friction::{crystal_plane_block, tangential_force, Stiffness};

    /// Four contacts' tensor stiffnesses at once are each contact's `contact_stiffness` to the
    /// bit: normals in both hemispheres (the basis's sign), random rotations and symmetric
    /// compliances, contact radii over two decades.
    #[test]
    fn four_tensor_stiffnesses_equal_four_single_contacts() {
        let mut rng = crate::test_support::uniform(0x9e37_79b9_7f4a_7c15);
        let mut u = move || rng() - 0.5;
        let normals = [
            DVec3::new(u(), u(), 0.3).normalize(),
            DVec3::new(u(), u(), -0.7).normalize(),
            DVec3::NEG_Z,
            DVec3::new(u(), u(), u()).normalize(),
        ];
        let rotation = |u: &mut dyn FnMut() -> f64| {
            DMat3::from_quat(glam::DQuat::from_xyzw(u(), u(), u(), u()).normalize())
        };
        let rot: [[DMat3; 4]; 2] =
            std::array::from_fn(|_| std::array::from_fn(|_| rotation(&mut u)));
        // Diagonally dominant, so positive definite (1/Pa).
        let voigt: [[[f64; 6]; 4]; 2] = std::array::from_fn(|_| {
            std::array::from_fn(|_| {
                let d = |u: &mut dyn FnMut() -> f64| (3.0 + u()) * 1e-12;
                let o = |u: &mut dyn FnMut() -> f64| u() * 0.5e-12;
                [
                    d(&mut u),
                    d(&mut u),
                    d(&mut u),
                    o(&mut u),
                    o(&mut u),
                    o(&mut u),
                ]
            })
        });
        let a: Lanes = [1e-6, 3e-5, 1e-4, 2e-5];
        let to3 = |v: [DVec3; 4]| -> Lanes3 {
            std::array::from_fn(|c| std::array::from_fn(|l| v[l].to_array()[c]))
        };
        let rot_lanes = rot.map(|r| {
            std::array::from_fn(|col| {
                std::array::from_fn(|c| std::array::from_fn(|l| r[l].col(col)[c]))
            })
        });
        let voigt_lanes = voigt.map(|v| std::array::from_fn(|e| std::array::from_fn(|l| v[l][e])));
        let StiffnessLanes::Tensor { t, k, k_inv } =
            tensor_four(&to3(normals), &rot_lanes, &voigt_lanes, &a)
        else {
            panic!("a tensor")
        };
        for l in 0..4 {
            let (t1, t2) = normals[l].any_orthonormal_pair();
            let c1 = crystal_plane_block(voigt[0][l], &rot[0][l], [t1, t2]);
            let c2 = crystal_plane_block(voigt[1][l], &rot[1][l], [t1, t2]);
            let sum = std::array::from_fn(|e| c1[e] + c2[e]);
            let Stiffness::Tensor {
                t: ts,
                k: ks,
                k_inv: kis,
            } = Stiffness::from_compliance(sum, [t1, t2], a[l])
            else {
                panic!("a tensor")
            };
            for x in 0..2 {
                for c in 0..3 {
                    assert_eq!(t[x][c][l].to_bits(), ts[x].to_array()[c].to_bits(), "basis");
                }
                for y in 0..2 {
                    assert_eq!(k[x][y][l].to_bits(), ks[x][y].to_bits(), "stiffness");
                    assert_eq!(k_inv[x][y][l].to_bits(), kis[x][y].to_bits(), "inverse");
                }
            }
        }
    }

    /// Four contacts at once give each contact's scalar law to the bit: sticking, sliding
    /// (capped), a history out of the plane, a zero lane; scalar and tensor stiffnesses.
    #[test]
    fn four_lanes_equal_four_single_contacts() {
        let mut rng = crate::test_support::uniform(0x2545_f491_4f6c_dd1d);
        let mut u = move || rng() - 0.5;
        let normals = [
            DVec3::new(u(), u(), u()).normalize(),
            DVec3::new(u(), u(), u()).normalize(),
            DVec3::Z,
            DVec3::ZERO,
        ];
        let v = [0, 1, 2, 3].map(|l| {
            if l == 3 {
                DVec3::ZERO
            } else {
                DVec3::new(u(), u(), u())
            }
        });
        let xi = [0, 1, 2, 3].map(|l| {
            if l == 3 {
                DVec3::ZERO
            } else {
                DVec3::new(u(), u(), u()) * 1e-6
            }
        });
        let cap = [1e9, 0.3, 2.0, 0.0];
        let (gamma, dt) = (3.0, 1e-6);
        let single: [Stiffness; 4] = std::array::from_fn(|l| {
            if l % 2 == 0 {
                Stiffness::Scalar(2e6 * (1.0 + l as f64))
            } else {
                let (t1, t2) = normals[l].any_orthonormal_pair();
                Stiffness::from_compliance([3e-12, 0.4e-12, 2e-12], [t1, t2], 1e-5)
            }
        });
        let to3 = |a: [DVec3; 4]| -> Lanes3 {
            std::array::from_fn(|c| std::array::from_fn(|l| a[l].to_array()[c]))
        };
        // The scalar lanes as tensors would not be the same law; check each kind on its own.
        for kind in 0..2 {
            let stiff: [Stiffness; 4] = std::array::from_fn(|l| single[(l / 2) * 2 + kind]);
            let lanes_k = match kind {
                0 => StiffnessLanes::Scalar(std::array::from_fn(|l| match stiff[l] {
                    Stiffness::Scalar(k) => k,
                    _ => unreachable!(),
                })),
                _ => {
                    let parts = stiff.map(|s| match s {
                        Stiffness::Tensor { t, k, k_inv } => (t, k, k_inv),
                        _ => unreachable!(),
                    });
                    StiffnessLanes::Tensor {
                        t: std::array::from_fn(|a| to3(parts.map(|p| p.0[a]))),
                        k: std::array::from_fn(|a| {
                            std::array::from_fn(|b| parts.map(|p| p.1[a][b]))
                        }),
                        k_inv: std::array::from_fn(|a| {
                            std::array::from_fn(|b| parts.map(|p| p.2[a][b]))
                        }),
                    }
                }
            };
            let (f4, x4) =
                tangential_four(&to3(normals), &to3(v), &to3(xi), &lanes_k, gamma, cap, dt);
            let mut capped = 0;
            for l in 0..4 {
                let (f, x) = tangential_force(normals[l], v[l], stiff[l], gamma, cap[l], dt, xi[l]);
                capped += (f.length() >= cap[l] * (1.0 - 1e-12) && l < 3) as usize;
                for c in 0..3 {
                    assert_eq!(
                        f4[c][l].to_bits(),
                        f.to_array()[c].to_bits(),
                        "kind {kind} f"
                    );
                    assert_eq!(
                        x4[c][l].to_bits(),
                        x.to_array()[c].to_bits(),
                        "kind {kind} x"
                    );
                }
            }
            assert!(capped >= 1, "some lane slides");
        }
    }
}
