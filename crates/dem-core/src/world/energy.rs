//! What the state stores: kinetic energy (with the rotational part when orientations are
//! integrated), the elastic energy of the Hertz contacts, U = (8/15) Ẽ* R^½ δ^{5/2} per contact
//! (eq 58 integrated over the overlap, composite moduli by eq 40), gravitational energy,
//! momentum and the largest overlap.

use glam::DVec3;

use super::wall::wall_modulus;
use super::World;

impl World {
    /// Largest overlap over pairs and walls (m) and the particle having it.
    pub fn max_overlap(&self) -> (f64, usize) {
        let p = &self.particles;
        let mut best = (0.0_f64, 0usize);
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let d = p.radius[i] + p.radius[j]
                    - self.bx.delta(p.position[i], p.position[j]).length();
                if d > best.0 {
                    best = (d, i);
                }
            }
            for w in &self.walls {
                let d = p.radius[i] - (p.position[i] - w.point_at(self.time)).dot(w.normal);
                if d > best.0 {
                    best = (d, i);
                }
            }
        }
        best
    }

    /// Kinetic energy (J), translational (plus rotational when rotations are integrated).
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| {
                let mut e = 0.5 * p.mass[i] * p.velocity[i].length_squared();
                if self.params.turning() {
                    e += 0.5 * p.inertia(i) * p.angular_velocity[i].length_squared();
                }
                e
            })
            .sum()
    }

    /// Elastic energy stored in the contacts (J): U = (8/15) Ẽ* R^½ δ^{5/2} per contact.
    pub fn elastic_energy(&self) -> f64 {
        let (p, mats) = (&self.particles, &self.materials);
        let mut u = 0.0;
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let d = self.bx.delta(p.position[i], p.position[j]);
                let delta = p.radius[i] + p.radius[j] - d.length();
                if delta > 0.0 {
                    let nrm = d.normalize();
                    let rot = &self.crystal_from_global;
                    let e1 = mats[p.material[i] as usize].modulus(&rot[i], nrm);
                    let e2 = mats[p.material[j] as usize].modulus(&rot[j], nrm);
                    let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                    u += 8.0 / 15.0 * (e1 * e2 / (e1 + e2)) * r_eff.sqrt() * delta.powf(2.5);
                }
            }
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - (p.position[i] - w.point_at(self.time)).dot(w.normal);
                if delta > 0.0 {
                    let rotation = &self.crystal_from_global[i];
                    let e = wall_modulus(mats, p.material[i], rotation, w, &self.wall_rt[wi]);
                    u += 8.0 / 15.0 * e * p.radius[i].sqrt() * delta.powf(2.5);
                }
            }
        }
        u
    }

    /// Gravitational potential energy (J) relative to the origin.
    pub fn potential_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| -p.mass[i] * self.params.gravity.dot(p.position[i]))
            .sum()
    }

    /// Total linear momentum of the free particles (kg m/s).
    pub fn momentum(&self) -> DVec3 {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| !p.fixed[i])
            .map(|i| p.velocity[i] * p.mass[i])
            .sum()
    }
}
