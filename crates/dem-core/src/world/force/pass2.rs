//! Pass 2, particle by particle: pass 1's spills (in segment order) and own sums, then the wall
//! contacts (eq 58 with R* = R, the composite modulus of eq 40 with the wall as body 2, damping by
//! eq 59 on the velocity relative to the wall, their sum by eq 57; the walls where their motion
//! puts them at the world's time) and gravity; each wall's reaction per particle.

use contact_table::law::sphere_force;
use glam::{DMat3, DVec3};

use super::segments::Segments;
use super::tangent::TangentInput;
use super::Sum4;
use crate::particles::Particles;
use crate::team::{fast_or_portable, Shared};
use crate::world::material::MaterialModel;
use crate::world::wall::{wall_modulus, Wall};

/// What pass 2 reads: the state, pass 1's sums and spills, the walls.
pub(super) struct Pass2Input<'a> {
    pub(super) p: &'a Particles,
    /// Rᵀ of each particle's orientation (global → crystal).
    pub(super) crystal_from_global: &'a [DMat3],
    pub(super) segments: &'a Segments,
    /// Pass 1's sums and spills, which pass 2 reads once each and leaves zeroed for the next
    /// step (every entry belongs to one particle, so blocks of particles take disjoint entries).
    pub(super) own: &'a Shared<'a, Sum4>,
    pub(super) spill: &'a Shared<'a, Sum4>,
    pub(super) walls: &'a [Wall],
    /// Each wall's point and velocity now (m, m/s).
    pub(super) wall_point: &'a [DVec3],
    pub(super) wall_velocity: &'a [DVec3],
    pub(super) wall_rt: &'a [DMat3],
    pub(super) near: &'a [u32],
    pub(super) mats: &'a [MaterialModel],
    /// The composite modulus of each near particle and wall ([`wall_modulus`]), by near particle
    /// then wall (Pa), or NaN until a contact needs it (each entry belongs to one particle).
    pub(super) near_e: &'a Shared<'a, f64>,
    pub(super) g: DVec3,
    pub(super) gamma: f64,
    pub(super) frac: f64,
    pub(super) stride: usize,
    pub(super) excess: &'a std::sync::atomic::AtomicBool,
    /// With friction: the tangential law, and pass 1's torque sums and spills (the layout of
    /// `own` and `spill`, read and left zeroed the same way).
    pub(super) tangent: Option<Pass2Tangent<'a>>,
}

/// Pass 2's friction inputs ([`Pass2Input::tangent`]).
#[derive(Clone, Copy)]
pub(super) struct Pass2Tangent<'a> {
    pub(super) input: &'a TangentInput<'a>,
    pub(super) own: &'a Shared<'a, Sum4>,
    pub(super) spill: &'a Shared<'a, Sum4>,
}

/// Pass 2's friction outputs for a block of particles: their torques (N m) and their wall
/// contacts' new tangential histories (`stride` per particle; zero where not touching).
pub(super) struct Pass2TangentOut<'a> {
    pub(super) torque: &'a mut [DVec3],
    pub(super) wall_next: &'a mut [DVec3],
}

fast_or_portable! {
    /// Pass 2 for the particles `r`: their forces, force sums and wall reactions; with friction
    /// their torques and wall histories (a separate compilation of [`pass2_run`], so that the
    /// frictionless pass carries none of it).
    pub(super) fn pass2_block(
        c: &Pass2Input,
        r: std::ops::Range<usize>,
        force: &mut [DVec3],
        csum: &mut [f64],
        on_walls: &mut [DVec3],
        tangent_out: Option<Pass2TangentOut>,
    ) {
        if c.tangent.is_some() {
            pass2_run::<true>(c, r, force, csum, on_walls, tangent_out)
        } else {
            pass2_run::<false>(c, r, force, csum, on_walls, None)
        }
    }
}

/// [`pass2_block`]'s body, with friction if `FRICTION` (and then `c.tangent` and `tangent_out`).
#[inline(always)]
fn pass2_run<const FRICTION: bool>(
    c: &Pass2Input,
    r: std::ops::Range<usize>,
    force: &mut [DVec3],
    csum: &mut [f64],
    on_walls: &mut [DVec3],
    tangent_out: Option<Pass2TangentOut>,
) {
    {
        let Pass2Input {
            p,
            crystal_from_global,
            segments,
            own,
            spill,
            walls,
            wall_point,
            wall_velocity,
            wall_rt,
            near,
            mats,
            near_e,
            g,
            gamma,
            frac,
            stride,
            excess,
            tangent,
        } = *c;
        let mut tangent_out = tangent_out;
        if let (true, Some(t)) = (FRICTION, tangent_out.as_mut()) {
            assert!(t.torque.len() == r.len() && t.wall_next.len() == r.len() * stride);
            t.wall_next.fill(DVec3::ZERO);
        }
        let n = p.len();
        assert!(r.end <= n && segments.first.last() == Some(&n));
        assert!(force.len() == r.len() && csum.len() == r.len());
        assert!(on_walls.len() == r.len() * stride);
        assert!(wall_point.len() == walls.len() && wall_velocity.len() == walls.len());
        // The block's particles near a wall (see `near_walls`), in increasing order.
        let mut next = near.partition_point(|&q| (q as usize) < r.start);
        let seg = &segments;
        // Pass 1's sums a run of particles at a time (within one segment, in a scratch that stays
        // in the L1 cache): the spills that reach the run, in segment order, then the run's own
        // sums, each entry left zeroed; then walls and gravity, particle by particle.
        const SUMS: usize = 128;
        let mut sums = [[0.0f64; 4]; SUMS];
        let mut torques = [[0.0f64; 4]; SUMS];
        let mut s0 = r.start;
        while s0 < r.end {
            let t = seg.first.partition_point(|&f| f <= s0) - 1;
            let s1 = r.end.min(seg.first[t + 1]).min(s0 + SUMS);
            let run = &mut sums[..s1 - s0];
            gather(seg, run, (own, spill), t, s0..s1);
            if let (true, Some(tg)) = (FRICTION, tangent) {
                gather(seg, &mut torques[..s1 - s0], (tg.own, tg.spill), t, s0..s1);
            }
            for (q, i) in (s0..s1).enumerate() {
                let o = i - r.start;
                let [fx, fy, fz, mut sum] = run[q];
                let mut f = DVec3::new(fx, fy, fz);
                let [tx, ty, tz, _] = torques[q];
                let mut torque = DVec3::new(tx, ty, tz);
                if near.get(next) == Some(&(i as u32)) {
                    next += 1;
                    let on_walls = &mut on_walls[o * stride..(o + 1) * stride];
                    let mut worst = 0.0_f64;
                    let moving = wall_point.iter().zip(wall_velocity);
                    for (wi, (w, (&point, &v_wall))) in walls.iter().zip(moving).enumerate() {
                        let delta = p.radius[i] - (p.position[i] - point).dot(w.normal);
                        if delta <= 0.0 {
                            on_walls[wi] = DVec3::ZERO;
                            continue;
                        }
                        worst = worst.max(delta);
                        // Contact normal from the particle (body 1) to the wall (body 2).
                        let nrm = -w.normal;
                        let slot = (next - 1) * stride + wi;
                        // SAFETY: the entry is particle i's, and i is in this block only.
                        let known = unsafe { near_e.part(slot..slot + 1) };
                        if known[0].is_nan() {
                            known[0] = wall_modulus(
                                mats,
                                p.material[i],
                                &crystal_from_global[i],
                                w,
                                &wall_rt[wi],
                            );
                        }
                        let e = known[0];
                        let (fe, _) = sphere_force(e, p.radius[i], delta);
                        // Eq 59 on the velocity relative to the wall.
                        let delta_dot = (p.velocity[i] - v_wall).dot(nrm);
                        let fw = (fe + gamma * delta_dot).max(0.0);
                        let mut on_particle = w.normal * fw;
                        if let (true, Some(tg), Some(out)) =
                            (FRICTION, tangent, tangent_out.as_mut())
                        {
                            let law = tg.input.laws;
                            let wall = w.material.map(|(m, _)| (&law[m as usize], &wall_rt[wi]));
                            let (ft, x, tq) = tg.input.wall_force(
                                i,
                                i * stride + wi,
                                w.normal,
                                wall,
                                delta,
                                fw,
                                v_wall,
                                (p.radius[i], p.velocity[i], &crystal_from_global[i]),
                            );
                            on_particle += ft;
                            torque += tq;
                            out.wall_next[o * stride + wi] = x;
                        }
                        f += on_particle;
                        sum += fw;
                        on_walls[wi] = -on_particle;
                    }
                    if worst > frac * p.radius[i] {
                        excess.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                }
                force[o] = f + g * p.mass[i];
                csum[o] = sum;
                if let (true, Some(out)) = (FRICTION, tangent_out.as_mut()) {
                    out.torque[o] = torque;
                }
            }
            s0 = s1;
        }
    }
}

/// The sums of the particles `s` of segment `t` into `run`: the spills that reach them, in
/// segment order, then their own sums, each entry read once and left zeroed (every entry belongs
/// to one particle; the caller's block holds these particles only).
#[inline(always)]
fn gather(
    seg: &Segments,
    run: &mut [Sum4],
    (own, spill): (&Shared<Sum4>, &Shared<Sum4>),
    t: usize,
    s: std::ops::Range<usize>,
) {
    let add_and_clear = |run: &mut [Sum4], src: &mut [Sum4]| {
        for (d, v) in run.iter_mut().zip(src) {
            for (a, b) in d.iter_mut().zip(*v) {
                *a += b;
            }
            *v = [0.0; 4];
        }
    };
    let (s0, s1) = (s.start, s.end);
    run.fill([0.0; 4]);
    for &sg in &seg.reach[seg.reach0[t]..seg.reach0[t + 1]] {
        let (start, base) = (seg.first[sg + 1], seg.spill0[sg]);
        let len = seg.spill0[sg + 1] - base;
        let (a, b) = (s0.max(start), s1.min(start + len));
        if a < b {
            // SAFETY: these spill entries are those of the particles a..b, which are in the
            // caller's block only.
            let src = unsafe { spill.part(base + a - start..base + b - start) };
            add_and_clear(&mut run[a - s0..b - s0], src);
        }
    }
    // SAFETY: as above.
    add_and_clear(run, unsafe { own.part(s0..s1) });
}
