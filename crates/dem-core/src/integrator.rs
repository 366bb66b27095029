//! Time integration (Appendix H): semi-implicit (symplectic) Euler — velocities first from the
//! forces, then positions from the new velocities; orientations from the new angular velocities by
//! eq 52, q̇ = ½ A(q) ω with A of eq 53 (in quaternion form q̇ = ½ (0, ω) ⊗ q for ω in the global
//! frame), renormalised every step. Fixed particles do not move.

use glam::{DQuat, DVec3};

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::neighbours::{MinimumImage, SimBox};
use crate::particles::Particles;
use crate::team::{block_range, fast_cpu, fast_or_portable, Exec, Shared};

/// What a translation step reports to the checks after it, gathered in the same pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Largest squared minimum-image displacement from the reference positions (m²).
    pub max_displacement2: f64,
    /// Some component of a position or velocity is NaN or infinite.
    pub non_finite: bool,
}

/// v ← v + dt F/m, x ← x + dt v (then wrapped into the periodic box); reports the largest
/// displacement from `reference` (the Verlet list's build positions, one per particle) and whether
/// the state stayed finite, so that neither needs another pass over the particles.
pub fn semi_implicit_euler(
    p: &mut Particles,
    force: &[DVec3],
    dt: f64,
    bx: &SimBox,
    reference: &[DVec3],
) -> StepReport {
    translate(p, force, dt, bx, reference, Exec::Rayon)
}

/// [`semi_implicit_euler`] with its blocks run by `exec`.
pub(crate) fn translate(
    p: &mut Particles,
    force: &[DVec3],
    dt: f64,
    bx: &SimBox,
    reference: &[DVec3],
    exec: Exec,
) -> StepReport {
    let n = p.len();
    assert_eq!(reference.len(), n, "one reference position per particle");
    assert_eq!(force.len(), n, "one force per particle");
    let image = MinimumImage::of(bx);
    let (mass, fixed) = (&p.mass, &p.fixed);
    let (velocity, position) = (Shared::new(&mut p.velocity), Shared::new(&mut p.position));
    // The reductions are a maximum (of non-negative numbers, so their bit patterns order like
    // them) and an "or": neither depends on how the blocks are cut or who runs them.
    let max_d2 = AtomicU64::new(0);
    let non_finite = AtomicBool::new(false);
    let blocks = exec.blocks(n, 1024);
    exec.for_each_block(blocks, &|b| {
        let r = block_range(n, blocks, b, 1);
        // SAFETY: the blocks' ranges are disjoint.
        let (v, x) = unsafe { (velocity.part(r.clone()), position.part(r.clone())) };
        let (d2, poison) = translate_block(
            (&force[r.clone()], &mass[r.clone()], &fixed[r.clone()]),
            &reference[r.clone()],
            (v, x),
            dt,
            (bx, &image),
        );
        max_d2.fetch_max(d2.to_bits(), Ordering::Relaxed);
        if poison != 0.0 {
            non_finite.store(true, Ordering::Relaxed);
        }
    });
    StepReport {
        max_displacement2: f64::from_bits(max_d2.into_inner()),
        non_finite: non_finite.into_inner(),
    }
}

/// Inputs of one block of the translation step: force, mass and whether fixed, per particle.
type Loads<'a> = (&'a [DVec3], &'a [f64], &'a [bool]);

/// One block of [`translate`]: returns the largest squared displacement from `reference` and 0
/// if the block's state is finite (NaN otherwise). On CPUs with AVX2 and FMA (detected at run
/// time) four particles at a time ([`translate_avx2`]); both forms give the same bits.
fn translate_block(
    loads: Loads,
    reference: &[DVec3],
    state: (&mut [DVec3], &mut [DVec3]),
    dt: f64,
    boxes: (&SimBox, &MinimumImage),
) -> (f64, f64) {
    let (force, mass, fixed) = loads;
    let (velocity, position) = state;
    let n = force.len();
    assert!(mass.len() == n && fixed.len() == n && reference.len() == n);
    assert!(velocity.len() == n && position.len() == n);
    let (mut d2, mut finite, mut k0) = (0.0, true, 0);
    #[cfg(target_arch = "x86_64")]
    if fast_cpu() {
        // SAFETY: the features were detected; the lengths were checked above.
        (d2, finite) = unsafe {
            translate_avx2(
                (force, mass, fixed),
                reference,
                (velocity, position),
                dt,
                boxes,
            )
        };
        k0 = n - n % 4;
    }
    let (bx, image) = boxes;
    for k in k0..n {
        let (v, x) = (&mut velocity[k], &mut position[k]);
        if !fixed[k] {
            *v += force[k] * (dt / mass[k]);
            *x = bx.wrap(*x + *v * dt);
        }
        finite &= x.is_finite() & v.is_finite();
        let dk = image.delta(reference[k], *x).length_squared();
        // Compare and select (a NaN, caught by `finite`, leaves the maximum as it was).
        d2 = if dk > d2 { dk } else { d2 };
    }
    (d2, if finite { 0.0 } else { f64::NAN })
}

/// [`translate_block`] for the particles 0..n − n mod 4 (the caller does the rest), four at a
/// time in AVX2 registers: each group's positions, velocities and forces are three registers of
/// packed x, y, z (the `DVec3` layout), the per-particle factors dt/m and the fixed flags are
/// spread over the same lanes, and each lane does the scalar form's operations in its order
/// (no fused multiply-add), so the results are the same bits. A group where some particle left
/// the periodic box (rare) is wrapped by the scalar [`SimBox::wrap`] itself. Returns the largest
/// squared displacement and whether every component stayed finite.
///
/// # Safety
/// The CPU must support AVX2 and FMA; all slices have the length of `force`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn translate_avx2(
    loads: Loads,
    reference: &[DVec3],
    state: (&mut [DVec3], &mut [DVec3]),
    dt: f64,
    boxes: (&SimBox, &MinimumImage),
) -> (f64, bool) {
    use std::arch::x86_64::*;
    let (force, mass, fixed) = loads;
    let (velocity, position) = state;
    let (bx, image) = boxes;
    let groups = force.len() / 4;
    let (f, r) = (
        force.as_ptr() as *const f64,
        reference.as_ptr() as *const f64,
    );
    let (v, x) = (
        velocity.as_mut_ptr() as *mut f64,
        position.as_mut_ptr() as *mut f64,
    );
    // Per-lane constants for the three registers of a group: lane c of register q holds
    // component (4q + c) mod 3.
    let by_component = |c: [f64; 3]| {
        [
            _mm256_setr_pd(c[0], c[1], c[2], c[0]),
            _mm256_setr_pd(c[1], c[2], c[0], c[1]),
            _mm256_setr_pd(c[2], c[0], c[1], c[2]),
        ]
    };
    // Bounds outside which `SimBox::wrap` changes a position (none when not periodic).
    let (inf, ninf) = (f64::INFINITY, f64::NEG_INFINITY);
    let bounds = |b: DVec3, open: f64| [0, 1, 2].map(|a| if bx.periodic[a] { b[a] } else { open });
    let (lo, hi) = (
        by_component(bounds(bx.lo, ninf)),
        by_component(bounds(bx.hi, inf)),
    );
    // Minimum image: shift by ±len where |d| > half (len 0, half ∞ along an open axis).
    let (len, half) = image.lanes();
    let shift_len = by_component(len);
    let shift_half = by_component(half);
    let dtv = _mm256_set1_pd(dt);
    let sign = _mm256_set1_pd(-0.0);
    let infv = _mm256_set1_pd(inf);
    let (mut d2max, mut all_finite) = (_mm256_setzero_pd(), _mm256_set1_pd(f64::from_bits(!0)));
    for g in 0..groups {
        let o = 12 * g;
        // dt/m of the four particles, then spread to (0 0 0 1), (1 1 2 2), (2 3 3 3).
        let a = _mm256_div_pd(dtv, _mm256_loadu_pd(mass.as_ptr().add(4 * g)));
        let spread = |w: __m256d| {
            [
                _mm256_permute4x64_pd::<0b01_00_00_00>(w),
                _mm256_permute4x64_pd::<0b10_10_01_01>(w),
                _mm256_permute4x64_pd::<0b11_11_11_10>(w),
            ]
        };
        let fac = spread(a);
        // Fixed flags (bools are 0 or 1) as all-ones lanes, spread likewise.
        let flags = (fixed.as_ptr().add(4 * g) as *const u32).read_unaligned();
        let keep = _mm256_castsi256_pd(_mm256_cmpgt_epi64(
            _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(flags as i32)),
            _mm256_setzero_si256(),
        ));
        let keep = spread(keep);
        let mut out = 0;
        let mut xs = [_mm256_setzero_pd(); 3];
        for q in 0..3 {
            let (vq, xq) = (
                _mm256_loadu_pd(v.add(o + 4 * q)),
                _mm256_loadu_pd(x.add(o + 4 * q)),
            );
            let fq = _mm256_loadu_pd(f.add(o + 4 * q));
            let vn = _mm256_blendv_pd(_mm256_add_pd(vq, _mm256_mul_pd(fq, fac[q])), vq, keep[q]);
            let xn = _mm256_blendv_pd(_mm256_add_pd(xq, _mm256_mul_pd(vn, dtv)), xq, keep[q]);
            _mm256_storeu_pd(v.add(o + 4 * q), vn);
            _mm256_storeu_pd(x.add(o + 4 * q), xn);
            out |= _mm256_movemask_pd(_mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(xn, hi[q]),
                _mm256_cmp_pd::<_CMP_LT_OQ>(xn, lo[q]),
            ));
            // |component| < ∞ is false for ±∞ and NaN.
            let finite = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, xn), infv),
                _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, vn), infv),
            );
            all_finite = _mm256_and_pd(all_finite, finite);
            xs[q] = xn;
        }
        if out != 0 {
            // A particle crossed the periodic seam (or left the box): the scalar wrap, which
            // leaves a position inside the box as it is, for the group's free particles.
            for k in 4 * g..4 * g + 4 {
                if !fixed[k] {
                    position[k] = bx.wrap(position[k]);
                }
            }
            for (q, xq) in xs.iter_mut().enumerate() {
                *xq = _mm256_loadu_pd(x.add(o + 4 * q));
            }
        }
        // Displacements from the reference positions, minimum image as `MinimumImage::delta`:
        // d − len where d > half, d + len where d < −half (at most one of the two).
        let mut sq = [_mm256_setzero_pd(); 3];
        for q in 0..3 {
            let d = _mm256_sub_pd(xs[q], _mm256_loadu_pd(r.add(o + 4 * q)));
            let up = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(d, shift_half[q]), shift_len[q]);
            let nh = _mm256_xor_pd(shift_half[q], sign);
            let down = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d, nh), shift_len[q]);
            let d = _mm256_add_pd(_mm256_sub_pd(d, up), down);
            sq[q] = _mm256_mul_pd(d, d);
        }
        // Transpose the squares to x, y, z registers of the four particles, then
        // (x² + y²) + z² as `DVec3::length_squared`.
        let [a, b, c] = sq;
        let p = _mm256_permute2f128_pd::<0x30>(a, b); // x0 y0 x2 y2
        let q = _mm256_permute2f128_pd::<0x21>(a, c); // z0 x1 z2 x3
        let rr = _mm256_permute2f128_pd::<0x30>(b, c); // y1 z1 y3 z3
        let sx = _mm256_blend_pd::<0b1010>(p, q);
        let sy = _mm256_shuffle_pd::<0b0101>(p, rr);
        let sz = _mm256_blend_pd::<0b1010>(q, rr);
        let dk = _mm256_add_pd(_mm256_add_pd(sx, sy), sz);
        // max(dk, m) is m where dk is NaN, as the scalar compare and select.
        d2max = _mm256_max_pd(dk, d2max);
    }
    let mut lanes = [0.0; 4];
    _mm256_storeu_pd(lanes.as_mut_ptr(), d2max);
    let d2 = lanes
        .iter()
        .fold(0.0, |m: f64, &l| if l > m { l } else { m });
    (d2, _mm256_movemask_pd(all_finite) == 0b1111)
}

/// One orientation step: q ← normalise(q + dt · ½ (0, ω) ⊗ q), eq 52 with the global-frame ω.
pub fn orientation_step(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    let w = DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0);
    let dq = w * q * 0.5;
    (q + dq * dt).normalize()
}

/// Orientation update of every free particle ([`orientation_step`]). (The world derives its
/// rotation matrices from the new orientations.)
pub fn integrate_orientations(p: &mut Particles, dt: f64) {
    for i in 0..p.len() {
        if p.fixed[i] {
            continue;
        }
        p.orientation[i] = orientation_step(p.orientation[i], p.angular_velocity[i], dt);
    }
}

/// The rotation step of every free sphere, its blocks run by `exec`: with `torque`, the spin
/// first (ω ← ω + Δt T / I, I = 2/5 m r², eq 55b); with `crystal_from_global`, then the
/// orientation by eq 53 ([`orientation_step`]) and each sphere's crystal-from-global rotation Rᵀ
/// renewed in it (fixed spheres' too, unchanged). The operations of [`integrate_orientations`]
/// per sphere, so the same bits.
pub(crate) fn rotate(
    p: &mut Particles,
    torque: Option<&[DVec3]>,
    crystal_from_global: Option<&mut [glam::DMat3]>,
    dt: f64,
    exec: Exec,
) {
    let n = p.len();
    assert!(crystal_from_global.as_ref().is_none_or(|r| r.len() == n));
    assert!(torque.is_none_or(|t| t.len() == n));
    let orient = crystal_from_global.is_some();
    let mut unused = [];
    let crystal_from_global = crystal_from_global.unwrap_or(&mut unused);
    let (mass, radius, fixed) = (&p.mass, &p.radius, &p.fixed);
    let (omega, orientation, rot) = (
        Shared::new(&mut p.angular_velocity),
        Shared::new(&mut p.orientation),
        Shared::new(crystal_from_global),
    );
    let blocks = exec.blocks(n, 1024);
    exec.for_each_block(blocks, &|b| {
        let r = block_range(n, blocks, b, 1);
        // SAFETY: the blocks' ranges are disjoint.
        let (w, q, rt) = unsafe {
            (
                omega.part(r.clone()),
                orientation.part(r.clone()),
                orient.then(|| rot.part(r.clone())),
            )
        };
        let torque = torque.map(|t| &t[r.clone()]);
        let loads = (&mass[r.clone()], &radius[r.clone()], &fixed[r.clone()]);
        rotate_block(loads, torque, (w, q, rt), dt);
    });
}

/// Inputs of one block of [`rotate`]: mass, radius and whether fixed, per sphere.
type RotateLoads<'a> = (&'a [f64], &'a [f64], &'a [bool]);
/// Outputs of one block of [`rotate`]: angular velocity, orientation and Rᵀ (if orientations
/// are integrated), per sphere.
type RotateState<'a> = (
    &'a mut [DVec3],
    &'a mut [DQuat],
    Option<&'a mut [glam::DMat3]>,
);

fast_or_portable! {
    /// One block of [`rotate`] (compiled for AVX2 + FMA where the CPU has them; the same IEEE
    /// operations either way, so the same bits).
    fn rotate_block(
        loads: RotateLoads,
        torque: Option<&[DVec3]>,
        state: RotateState,
        dt: f64,
    ) {
        let (mass, radius, fixed) = loads;
        let (w, q, rt) = state;
        let n = mass.len();
        assert!(radius.len() == n && fixed.len() == n && torque.is_none_or(|t| t.len() == n));
        assert!(w.len() == n && q.len() == n && rt.as_ref().is_none_or(|r| r.len() == n));
        if let Some(t) = torque {
            for i in 0..n {
                if !fixed[i] {
                    let inertia = 0.4 * mass[i] * radius[i] * radius[i];
                    w[i] += t[i] * (dt / inertia);
                }
            }
        }
        if let Some(rt) = rt {
            // Four spheres at a time (their independent arithmetic interleaved), the rest one
            // at a time: the same operations either way.
            let n4 = n / 4 * 4;
            for i in (0..n4).step_by(4) {
                let r = i..i + 4;
                rotate_four(&mut q[r.clone()], &w[r.clone()], &fixed[r.clone()], &mut rt[r], dt);
            }
            for i in n4..n {
                if !fixed[i] {
                    q[i] = orientation_step(q[i], w[i], dt);
                }
                rt[i] = glam::DMat3::from_quat(q[i]).transpose();
            }
        }
    }
}

/// [`orientation_step`] (where not `fixed`) and the crystal-from-global rotation
/// `DMat3::from_quat(q).transpose()` of four spheres, lane by lane with glam's operations in
/// glam's order (so the same bits as one sphere at a time).
#[inline(always)]
fn rotate_four(q: &mut [DQuat], w: &[DVec3], fixed: &[bool], rt: &mut [glam::DMat3], dt: f64) {
    type L = [f64; 4];
    let (q, w, fixed, rt): (
        &mut [DQuat; 4],
        &[DVec3; 4],
        &[bool; 4],
        &mut [glam::DMat3; 4],
    ) = (
        q.try_into().expect("four"),
        w.try_into().expect("four"),
        fixed.try_into().expect("four"),
        rt.try_into().expect("four"),
    );
    let (x1, y1, z1, w1): (L, L, L, L) = (
        std::array::from_fn(|l| q[l].x),
        std::array::from_fn(|l| q[l].y),
        std::array::from_fn(|l| q[l].z),
        std::array::from_fn(|l| q[l].w),
    );
    let (x0, y0, z0): (L, L, L) = (
        std::array::from_fn(|l| w[l].x),
        std::array::from_fn(|l| w[l].y),
        std::array::from_fn(|l| w[l].z),
    );
    let w0 = 0.0;
    // (0, ω) ⊗ q (`DQuat::mul_quat`), times ½, times dt, added to q.
    let mut stepped = [[0.0; 4]; 4];
    for l in 0..4 {
        let product = [
            w0 * x1[l] + x0[l] * w1[l] + y0[l] * z1[l] - z0[l] * y1[l],
            w0 * y1[l] - x0[l] * z1[l] + y0[l] * w1[l] + z0[l] * x1[l],
            w0 * z1[l] + x0[l] * y1[l] - y0[l] * x1[l] + z0[l] * w1[l],
            w0 * w1[l] - x0[l] * x1[l] - y0[l] * y1[l] - z0[l] * z1[l],
        ];
        let qv = [x1[l], y1[l], z1[l], w1[l]];
        for c in 0..4 {
            stepped[c][l] = qv[c] + (product[c] * 0.5) * dt;
        }
    }
    // `DVec4::normalize`: times the reciprocal of the root of the dot product.
    let [sx, sy, sz, sw] = stepped;
    let dot: L =
        std::array::from_fn(|l| sx[l] * sx[l] + sy[l] * sy[l] + sz[l] * sz[l] + sw[l] * sw[l]);
    let length: L = dot.map(f64::sqrt);
    let recip: L = length.map(|x| 1.0 / x);
    let mut out = [[0.0; 4]; 4];
    for l in 0..4 {
        let stepped = [
            sx[l] * recip[l],
            sy[l] * recip[l],
            sz[l] * recip[l],
            sw[l] * recip[l],
        ];
        let kept = [x1[l], y1[l], z1[l], w1[l]];
        let v = if fixed[l] { kept } else { stepped };
        for c in 0..4 {
            out[c][l] = v[c];
        }
    }
    let [x, y, z, qw] = out;
    // `DMat3::from_quat`, transposed.
    for l in 0..4 {
        q[l] = DQuat::from_xyzw(x[l], y[l], z[l], qw[l]);
        let (x2, y2, z2) = (x[l] + x[l], y[l] + y[l], z[l] + z[l]);
        let (xx, xy, xz) = (x[l] * x2, x[l] * y2, x[l] * z2);
        let (yy, yz, zz) = (y[l] * y2, y[l] * z2, z[l] * z2);
        let (wx, wy, wz) = (qw[l] * x2, qw[l] * y2, qw[l] * z2);
        rt[l] = glam::DMat3::from_cols(
            DVec3::new(1.0 - (yy + zz), xy - wz, xz + wy),
            DVec3::new(xy + wz, 1.0 - (xx + zz), yz - wx),
            DVec3::new(xz - wy, yz + wx, 1.0 - (xx + yy)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The report of a step: the largest displacement from the reference positions across the
    /// periodic seam (minimum image), fixed particles unmoved, and a non-finite state flagged.
    #[test]
    fn translation_step_reports_displacement_and_non_finite_state() {
        use crate::particles::Sphere;
        let bx = SimBox {
            lo: DVec3::ZERO,
            hi: DVec3::splat(1.0),
            periodic: [true, true, false],
        };
        let mut p = Particles::default();
        for (x, v, fixed) in [
            (DVec3::new(0.99, 0.5, 0.5), DVec3::new(3.0, 0.0, 0.0), false),
            (DVec3::new(0.5, 0.5, 0.5), DVec3::new(0.0, -1.0, 0.0), false),
            (DVec3::new(0.2, 0.2, 0.2), DVec3::new(9.0, 9.0, 9.0), true),
        ] {
            let mut s = Sphere::new(x, 0.01, 1000.0);
            s.velocity = v;
            s.fixed = fixed;
            p.push(s);
        }
        let reference = p.position.clone();
        let force = vec![DVec3::ZERO; 3];
        let dt = 0.01;
        let r = semi_implicit_euler(&mut p, &force, dt, &bx, &reference);
        // Particle 0 crossed x = 1 and was wrapped to 0.02; it moved 0.03, not 0.97.
        assert!((p.position[0].x - 0.02).abs() < 1e-12, "{}", p.position[0]);
        assert!(
            (r.max_displacement2 - 0.03f64.powi(2)).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(p.position[2], reference[2]);
        assert!(!r.non_finite);
        p.velocity[1].z = f64::NAN;
        assert!(semi_implicit_euler(&mut p, &force, dt, &bx, &reference).non_finite);
        p.velocity[1].z = 0.0;
        p.position[1].y = f64::INFINITY;
        assert!(semi_implicit_euler(&mut p, &force, dt, &bx, &reference).non_finite);
    }

    /// The AVX2 translation (four particles at a time) and the portable one give the same bits:
    /// positions, velocities, the largest displacement and the finiteness flag, with particles
    /// crossing the periodic seams both ways in x, y and z (and wrapped) for periodic and open
    /// axes in several combinations, fixed particles (some
    /// outside the box, which the step must leave there), displacements across the seam, a
    /// count that leaves every remainder, and a non-finite velocity.
    #[test]
    fn fast_and_portable_translations_agree_to_the_bit() {
        use crate::particles::Sphere;
        let mut u = crate::test_support::uniform(0x1234_5678_9abc_def1u64);
        let dt = 1e-3;
        let combos = [
            [true, true, false],
            [true, true, true],
            [false, true, true],
            [false; 3],
        ];
        for (periodic, n) in combos
            .into_iter()
            .flat_map(|c| [37usize, 38, 39, 40].map(|n| (c, n)))
        {
            let bx = SimBox {
                lo: DVec3::new(-0.3, 0.1, 0.0),
                hi: DVec3::new(0.7, 0.6, 2.0),
                periodic,
            };
            let mut p = Particles::default();
            let mut force = vec![];
            let mut reference = vec![];
            for k in 0..n {
                // Near a face of the box, moving across it in one step, every third particle.
                let mut x = DVec3::new(-0.3 + u(), 0.1 + 0.5 * u(), 2.0 * u());
                if k.is_multiple_of(3) {
                    x.x = if k.is_multiple_of(2) { 0.6999 } else { -0.2999 };
                    x.y = if k.is_multiple_of(4) { 0.1001 } else { 0.5999 };
                    x.z = if k.is_multiple_of(9) { 1.9999 } else { 0.0001 };
                }
                let mut s = Sphere::new(x, 0.01, 1000.0);
                s.velocity = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5);
                if k.is_multiple_of(3) {
                    s.velocity = DVec3::new(
                        if k.is_multiple_of(2) { 0.5 } else { -0.5 },
                        if k.is_multiple_of(4) { -0.5 } else { 0.5 },
                        if k.is_multiple_of(9) { 0.5 } else { -0.5 },
                    );
                }
                s.fixed = k % 5 == 1;
                if k == 6 {
                    // Fixed and outside the box.
                    s.fixed = true;
                    s.position.x = 0.9;
                }
                p.push(s);
                force.push(DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 1e-2);
                // Reference positions on either side of the seam.
                let dr = DVec3::new(0.49 * (u() - 0.5), 0.2 * (u() - 0.5), 0.9 * (u() - 0.5));
                reference.push(bx.wrap(x + dr));
            }
            let step = |portable: bool, p: &mut Particles| {
                crate::team::tests_use_portable(portable);
                let r = translate(p, &force, dt, &bx, &reference, Exec::Rayon);
                crate::team::tests_use_portable(false);
                r
            };
            let (mut a, mut b) = (p.clone(), p.clone());
            for _ in 0..3 {
                let (ra, rb) = (step(false, &mut a), step(true, &mut b));
                assert_eq!(
                    ra.max_displacement2.to_bits(),
                    rb.max_displacement2.to_bits()
                );
                assert_eq!(ra.non_finite, rb.non_finite);
                assert!(!ra.non_finite);
                for k in 0..n {
                    for (va, vb) in [
                        (a.position[k], b.position[k]),
                        (a.velocity[k], b.velocity[k]),
                    ] {
                        let bits = |v: DVec3| v.to_array().map(f64::to_bits);
                        assert_eq!(bits(va), bits(vb), "particle {k} of {n}");
                    }
                }
            }
            // Some crossed the seams and were wrapped; the fixed one outside stayed there.
            if periodic[0] {
                assert!(a.position.iter().all(|x| x.x < 0.7 || x.x == 0.9));
            }
            if periodic[2] {
                assert!(a.position.iter().all(|x| (0.0..2.0).contains(&x.z)));
            } else {
                assert!(a.position.iter().any(|x| !(0.0..2.0).contains(&x.z)));
            }
            assert_eq!(a.position[6].x, 0.9);
            a.velocity[n - 5].y = f64::NAN;
            b.velocity[n - 5].y = f64::NAN;
            let (ra, rb) = (step(false, &mut a), step(true, &mut b));
            assert!(ra.non_finite && rb.non_finite);
        }
    }

    /// The rotation step four spheres at a time (`rotate_four`, compiled for AVX2 + FMA and
    /// portably) gives the bits of `orientation_step` and `DMat3::from_quat(q).transpose()` one
    /// sphere at a time: random orientations and spins over six decades (some zero, some of
    /// negative zero components), fixed spheres, and counts that leave every remainder of four.
    #[test]
    fn four_spheres_rotate_as_one_sphere_at_a_time_to_the_bit() {
        use crate::particles::Sphere;
        use glam::DMat3;
        let mut u = crate::test_support::uniform(0x2545_f491_4f6c_dd1du64);
        let dt = 1e-4;
        for n in [1usize, 7, 8, 9, 10, 43] {
            let mut p = Particles::default();
            for k in 0..n {
                let mut s = Sphere::new(DVec3::ZERO, 0.01, 1000.0);
                s.orientation =
                    DQuat::from_xyzw(u() - 0.5, u() - 0.5, u() - 0.5, u() - 0.5).normalize();
                s.fixed = k % 5 == 3;
                p.push(s);
                let scale = 10f64.powi((k % 7) as i32 - 3);
                p.angular_velocity[k] = match k % 6 {
                    2 => DVec3::new(0.0, -0.0, 0.0),
                    _ => DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * scale,
                };
            }
            let want: Vec<(DQuat, DMat3)> = (0..n)
                .map(|i| {
                    let q = match p.fixed[i] {
                        true => p.orientation[i],
                        false => orientation_step(p.orientation[i], p.angular_velocity[i], dt),
                    };
                    (q, DMat3::from_quat(q).transpose())
                })
                .collect();
            let bits = |q: DQuat, m: DMat3| -> Vec<u64> {
                q.to_array()
                    .into_iter()
                    .chain(m.to_cols_array())
                    .map(f64::to_bits)
                    .collect()
            };
            for portable in [false, true] {
                let mut p = p.clone();
                let mut rt = vec![DMat3::ZERO; n];
                crate::team::tests_use_portable(portable);
                rotate(&mut p, None, Some(&mut rt), dt, Exec::Rayon);
                crate::team::tests_use_portable(false);
                for i in 0..n {
                    assert_eq!(
                        bits(p.orientation[i], rt[i]),
                        bits(want[i].0, want[i].1),
                        "sphere {i} of {n}, portable {portable}"
                    );
                }
            }
        }
    }

    /// A start orientation that is not the identity and an angular velocity along neither its
    /// axis nor a coordinate axis: (0, ω) ⊗ q and q ⊗ (0, ω) differ here (the cross product of ω
    /// and q's vector part is far from zero), so a body-frame/space-frame mix-up fails.
    fn non_commuting_case() -> (DQuat, DVec3) {
        let q0 = DQuat::from_euler(glam::EulerRot::ZYX, 0.4, 1.0, 0.3);
        let omega = DVec3::new(0.7, -1.1, 0.4);
        let (axis, _) = q0.to_axis_angle();
        assert!(axis.cross(omega).length() > 0.5 * omega.length());
        (q0, omega)
    }

    /// ω constant in the global frame for 1 s turns the body by exp(ω t) applied on the left
    /// (space frame): q(t) = exp(½ (0, ω) t) ⊗ q₀, the closed form of eq 52 with ω global.
    /// `orientation_step` converges to it linearly in dt, while the body-frame answer
    /// q₀ ⊗ exp(½ (0, ω) t) is far from it.
    #[test]
    fn constant_spin_follows_the_exact_rotation() {
        let (q0, omega) = non_commuting_case();
        let t = 1.0;
        let exact = DQuat::from_scaled_axis(omega * t) * q0;
        let body_frame = q0 * DQuat::from_scaled_axis(omega * t);
        assert!(
            exact.angle_between(body_frame) > 0.5,
            "a case that tells them apart"
        );
        let mut errs = vec![];
        for steps in [1000, 2000, 4000] {
            let mut q = q0;
            for _ in 0..steps {
                q = orientation_step(q, omega, t / steps as f64);
            }
            assert!((q.length() - 1.0).abs() < 1e-14);
            errs.push(q.angle_between(exact));
        }
        assert!(
            errs[0] < 1e-2 && errs[0] / errs[1] > 1.8 && errs[1] / errs[2] > 1.8,
            "{errs:?}"
        );
    }

    /// One `orientation_step` is q + dt q̇ normalised with q̇ = ½ A(q) ω, A of eq 53 (Euler
    /// parameters ε0 = w, ε1..3 = x, y, z) written out here component by component.
    #[test]
    fn orientation_step_matches_eq_53_matrix_form() {
        let (q, w) = non_commuting_case();
        let dt = 0.05;
        let (e0, e1, e2, e3) = (q.w, q.x, q.y, q.z);
        let a = [[-e1, -e2, -e3], [e0, e3, -e2], [-e3, e0, e1], [e2, -e1, e0]];
        let qdot: Vec<f64> = a
            .iter()
            .map(|r| 0.5 * (r[0] * w.x + r[1] * w.y + r[2] * w.z))
            .collect();
        let stepped: Vec<f64> = [e0, e1, e2, e3]
            .iter()
            .zip(&qdot)
            .map(|(e, d)| e + dt * d)
            .collect();
        let norm = stepped.iter().map(|x| x * x).sum::<f64>().sqrt();
        let ours = orientation_step(q, w, dt);
        let ours = [ours.w, ours.x, ours.y, ours.z];
        for k in 0..4 {
            let want = stepped[k] / norm;
            assert!(
                (ours[k] - want).abs() < 1e-15,
                "{ours:?} vs {stepped:?} / {norm}"
            );
        }
    }
}
