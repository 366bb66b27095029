//! Deterministic pseudo-random streams for tests, benchmarks and generated scenes.
//!
//! [`XorShift64`] is Marsaglia's xorshift64 (shifts 13, 7, 17), whose uniforms are its top 53
//! bits: small, fast, reproducible on every platform, and not for cryptography. Orientations
//! come either from normalised draws in the cube [−1, 1]⁴ ([`XorShift64::cube_quaternion`], not
//! uniform on the rotations, as many tests and benches have always used) or uniformly on SO(3)
//! ([`XorShift64::uniform_quaternion`], Shoemake's method).

use glam::DQuat;

/// Marsaglia's xorshift64 generator.
#[derive(Clone, Debug)]
pub struct XorShift64 {
    state: u64,
}

impl XorShift64 {
    /// The stream started at `seed`. xorshift has no stream from 0, so a zero seed starts from
    /// the golden-ratio constant 0x9e37_79b9_7f4a_7c15 instead (documented, not an error).
    pub const fn new(seed: u64) -> Self {
        Self {
            state: if seed == 0 {
                0x9e37_79b9_7f4a_7c15
            } else {
                seed
            },
        }
    }

    /// The next 64 bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let mut s = self.state;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.state = s;
        s
    }

    /// Uniform on [0, 1), a multiple of 2⁻⁵³.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on [−1, 1): `2 u − 1` for the next [`XorShift64::uniform`] `u`.
    #[inline]
    pub fn symmetric(&mut self) -> f64 {
        self.uniform() * 2.0 - 1.0
    }

    /// A unit quaternion from four [`XorShift64::symmetric`] draws (x, y, z, w), normalised: not
    /// uniform on the rotations.
    pub fn cube_quaternion(&mut self) -> DQuat {
        let (x, y, z, w) = (
            self.symmetric(),
            self.symmetric(),
            self.symmetric(),
            self.symmetric(),
        );
        DQuat::from_xyzw(x, y, z, w).normalize()
    }

    /// A unit quaternion uniform on SO(3) (Shoemake 1992, from three uniforms).
    pub fn uniform_quaternion(&mut self) -> DQuat {
        let (u1, u2, u3) = (self.uniform(), self.uniform(), self.uniform());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
        DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of xorshift64 from seed 1, computed by hand from the recurrence
    /// (x ^= x << 13; x ^= x >> 7; x ^= x << 17).
    #[test]
    fn matches_the_recurrence() {
        let mut x: u64 = 1;
        let mut g = XorShift64::new(1);
        for _ in 0..5 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            assert_eq!(g.next_u64(), x);
        }
        // Marsaglia (2003): the first output from 1 is 1082269761.
        assert_eq!(XorShift64::new(1).next_u64(), 1_082_269_761);
    }

    /// Uniform quaternions have unit length and a uniform rotation's matrix has E[R] = 0: the
    /// mean of each entry over 20 000 draws is within 4 standard errors (σ = 1/√3 per entry).
    #[test]
    fn uniform_quaternions_are_unit_and_unbiased() {
        let mut g = XorShift64::new(7);
        let n = 20_000;
        let mut sum = glam::DMat3::ZERO;
        for _ in 0..n {
            let q = g.uniform_quaternion();
            assert!((q.length() - 1.0).abs() < 1e-15);
            sum += glam::DMat3::from_quat(q);
        }
        let bound = 4.0 / (3.0 * n as f64).sqrt();
        for c in 0..3 {
            for r in 0..3 {
                assert!((sum.col(c)[r] / n as f64).abs() < bound);
            }
        }
    }
}
