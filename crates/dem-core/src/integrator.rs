//! Time integration (Appendix H): semi-implicit (symplectic) Euler — velocities first from the
//! forces, then positions from the new velocities; orientations from the new angular velocities by
//! eq 52, q̇ = ½ A(q) ω with A of eq 53 (in quaternion form q̇ = ½ (0, ω) ⊗ q for ω in the global
//! frame), renormalised every step. Fixed particles do not move.

use glam::{DQuat, DVec3};

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::neighbours::{MinimumImage, SimBox};
use crate::particles::Particles;
use crate::team::{block_range, fast_or_portable, Exec, Shared};

/// What a translation step reports to the checks after it, gathered in the same pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Largest squared minimum-image displacement from the reference positions (m²).
    pub max_displacement2: f64,
    /// Some position or velocity is NaN or infinite (or so large that their sum overflows; the
    /// caller's exact per-particle check then finds nothing).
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

fast_or_portable! {
    /// One block of [`translate`]: returns the largest squared displacement from `reference`
    /// and 0 if the block's state is finite (NaN otherwise).
    fn translate_block(
        loads: Loads,
        reference: &[DVec3],
        state: (&mut [DVec3], &mut [DVec3]),
        dt: f64,
        boxes: (&SimBox, &MinimumImage),
    ) -> (f64, f64) {
        let (force, mass, fixed) = loads;
        let (velocity, position) = state;
        let (bx, image) = boxes;
        let n = force.len();
        assert!(mass.len() == n && fixed.len() == n && reference.len() == n);
        assert!(velocity.len() == n && position.len() == n);
        let (mut d2, mut poison) = (0.0_f64, 0.0_f64);
        for k in 0..n {
            let (v, x) = (&mut velocity[k], &mut position[k]);
            if !fixed[k] {
                *v += force[k] * (dt / mass[k]);
                *x = bx.wrap(*x + *v * dt);
            }
            // 0 · (sum of the components) is 0 when all are finite, NaN otherwise.
            poison += 0.0 * ((x.x + x.y + x.z) + (v.x + v.y + v.z));
            d2 = d2.max(image.delta(reference[k], *x).length_squared());
        }
        (d2, poison)
    }
}

/// One orientation step: q ← normalise(q + dt · ½ (0, ω) ⊗ q), eq 52 with the global-frame ω.
pub fn orientation_step(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    let w = DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0);
    let dq = w * q * 0.5;
    (q + dq * dt).normalize()
}

/// Orientation update of every free particle, refreshing the derived rotation matrices.
pub fn integrate_orientations(p: &mut Particles, dt: f64) {
    for i in 0..p.len() {
        if p.fixed[i] {
            continue;
        }
        p.orientation[i] = orientation_step(p.orientation[i], p.angular_velocity[i], dt);
    }
    p.refresh_orientations();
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
            periodic_xy: true,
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

    #[test]
    fn constant_spin_follows_the_exact_rotation() {
        // ω about z at 2 rad/s for 1 s: the exact orientation is a rotation by 2 rad; first-order
        // integration converges linearly in dt.
        let omega = DVec3::new(0.0, 0.0, 2.0);
        let exact = DQuat::from_rotation_z(2.0);
        let mut errs = vec![];
        for steps in [1000, 2000, 4000] {
            let mut q = DQuat::IDENTITY;
            for _ in 0..steps {
                q = orientation_step(q, omega, 1.0 / steps as f64);
            }
            assert!((q.length() - 1.0).abs() < 1e-14);
            errs.push(q.angle_between(exact));
        }
        assert!(
            errs[0] < 1e-2 && errs[0] / errs[1] > 1.8 && errs[1] / errs[2] > 1.8,
            "{errs:?}"
        );
    }

    #[test]
    fn matches_eq_53_matrix_form() {
        // q̇ = ½ A(q) ω with A of eq 53 (Euler parameters ε0 = w, ε1..3 = x, y, z).
        let q = DQuat::from_xyzw(0.1, -0.3, 0.5, 0.8).normalize();
        let w = DVec3::new(0.7, -1.1, 0.4);
        let (e0, e1, e2, e3) = (q.w, q.x, q.y, q.z);
        let a = [[-e1, -e2, -e3], [e0, e3, -e2], [-e3, e0, e1], [e2, -e1, e0]];
        let qdot: Vec<f64> = a
            .iter()
            .map(|r| 0.5 * (r[0] * w.x + r[1] * w.y + r[2] * w.z))
            .collect();
        let ours = DQuat::from_xyzw(w.x, w.y, w.z, 0.0) * q * 0.5;
        let ours = [ours.w, ours.x, ours.y, ours.z];
        for k in 0..4 {
            assert!((qdot[k] - ours[k]).abs() < 1e-15, "{qdot:?} vs {ours:?}");
        }
    }
}
