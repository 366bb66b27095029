//! The first-order modulus reuse (docs/dem.md, "Modulus reuse to first order"): per touching
//! pair, the composite modulus Ẽ* of eq 40 and its gradient on the sphere, kept at the normal of
//! their lookups and used to first order, Ẽ*(n) ≈ Ẽ*(n₀) + ∇Ẽ*(n₀)·(n − n₀), while the normal
//! has turned less than the refresh angle θ.
//!
//! An entry is 16 bytes, so that four share a cache line: in large scenes the entries are read
//! for every contact at every step and do not fit the caches. The encoding depends on no material:
//!
//! - the normal n₀: three components in steps of 1/32767. The lookups are made at this point
//!   normalised, so the rounding adds no error to the modulus; it only starts the entry up to
//!   ε = √3/2 · 1/32767 = 2.6e-5 away from the pair's normal.
//! - the modulus: a float of 27 mantissa bits over [2⁹, 2⁴¹) Pa (512 Pa to 2.2 TPa), relative
//!   rounding ≤ 2⁻²⁸ = 3.7e-9.
//! - the gradient: ∇ ln Ẽ* in steps of 4/32767 rad⁻¹ per component (|component| ≤ 4 rad⁻¹),
//!   so the first-order term's rounding is at most ½ · 4/32767 · √3 θ = 1.06e-4 θ relative.
//!
//! Bodies that turn (friction, `Params::rotations`) use the 32-byte [`CrystalModulusCache`]
//! instead: the same codes for each body's crystal-frame normal and gradient, one modulus code,
//! so that an entry follows the bodies' rotations as well as the normal's (each body's modulus
//! depends on the normal only through its crystal-frame normal, eq 37).
//!
//! A modulus or gradient outside these ranges is not stored: the pair keeps an unset entry and is
//! looked up anew at every step (exact, only slower). An unset entry is all zeros; its normal
//! (the zero vector) is a whole radian from any unit normal, so it is always stale.

use glam::{DMat3, DVec3};

#[cfg(doc)]
use crate::Params;

/// The step of the stored normal's components.
const NORMAL_STEP: f64 = 1.0 / 32767.0;
/// The step of the stored ∇ ln Ẽ* components (rad⁻¹).
const LOG_GRADIENT_STEP: f64 = 4.0 / 32767.0;
/// Bits of 2⁹ (Pa), the smallest modulus stored; each code adds 2²⁵ to the f64 bits.
const MODULUS_BASE_BITS: u64 = (1023 + 9) << 52;
const MODULUS_SHIFT: u32 = 25;

/// A pair's cached composite modulus, its logarithmic gradient on the sphere and the normal
/// they were found at, in the fixed-point codes of the module documentation, keyed by `K`
/// normals: [`ModulusCache`] by the global normal, [`CrystalModulusCache`] by both bodies'
/// crystal-frame normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(16))]
pub(crate) struct Entry<const K: usize> {
    /// The key normals, in units of [`NORMAL_STEP`] (zero: unset).
    n: [[i16; 3]; K],
    /// ∇ ln Ẽ* with respect to each key (tangent at it), in units of [`LOG_GRADIENT_STEP`].
    g: [[i16; 3]; K],
    /// Ẽ*, a code of [`encode_modulus`].
    e: u32,
}

/// The entry keyed by the global normal, for bodies that do not turn.
pub(crate) type ModulusCache = Entry<1>;

/// The entry keyed by both bodies' crystal-frame normals m₁ = R₁ n and m₂ = R₂ n, for bodies
/// that turn: a body's modulus depends on the normal only through its crystal-frame normal, so
/// the entry follows the bodies' rotations as well as the normal's, and Ẽ*(m₁, m₂) ≈ Ẽ*₀ +
/// ∇₁Ẽ*·(m₁ − m₁⁰) + ∇₂Ẽ*·(m₂ − m₂⁰) while both have turned less than the refresh angle.
pub(crate) type CrystalModulusCache = Entry<2>;

const _: () = assert!(std::mem::size_of::<ModulusCache>() == 16);
const _: () = assert!(std::mem::size_of::<CrystalModulusCache>() == 32);

/// Both bodies' stick compliances C(m) (crystal-frame Voigt components, 1/Pa, rounded to single
/// precision) at the lookup points of the pair's [`CrystalModulusCache`] entry, for the
/// crystal's tangential tensor: looked up when the entry is and reused with it, to zeroth order
/// (docs/dem.md; a body of Mindlin's law leaves its part unused). 48 bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct StickCache {
    voigt: [[f32; 6]; 2],
}

impl StickCache {
    /// The entry for body 1's and body 2's compliances (rounded to single precision).
    #[inline(always)]
    pub(crate) fn new(voigt: [[f64; 6]; 2]) -> Self {
        Self {
            voigt: voigt.map(|v| v.map(|x| x as f32)),
        }
    }

    /// Body `k`'s compliance (k = 0, 1), as stored.
    #[inline(always)]
    pub(crate) fn voigt(&self, k: usize) -> [f64; 6] {
        self.voigt[k].map(f64::from)
    }

    /// Both bodies' compliances as stored, for checkpoints.
    pub(crate) fn to_saved(self) -> [[f32; 6]; 2] {
        self.voigt
    }

    /// The entry [`StickCache::to_saved`] gave.
    pub(crate) fn from_saved(voigt: [[f32; 6]; 2]) -> Self {
        Self { voigt }
    }
}

/// A run of pairs' entries, of the kind the world keeps ([`Params::turning`] chooses).
pub(crate) enum Entries<'a> {
    Global(&'a mut [ModulusCache]),
    Crystal(&'a mut [CrystalModulusCache]),
}

impl Entries<'_> {
    /// The entries of the pairs `r` of this run.
    pub(crate) fn sub(&mut self, r: std::ops::Range<usize>) -> Entries<'_> {
        match self {
            Entries::Global(e) => Entries::Global(&mut e[r]),
            Entries::Crystal(e) => Entries::Crystal(&mut e[r]),
        }
    }

    /// The entry of pair `k` of this run.
    pub(crate) fn entry(&mut self, k: usize) -> EntryMut<'_> {
        match self {
            Entries::Global(e) => EntryMut::Global(&mut e[k]),
            Entries::Crystal(e) => EntryMut::Crystal(&mut e[k]),
        }
    }
}

/// One pair's entry, of either kind.
pub(crate) enum EntryMut<'a> {
    Global(&'a mut ModulusCache),
    Crystal(&'a mut CrystalModulusCache),
}

impl<const K: usize> Default for Entry<K> {
    fn default() -> Self {
        Self {
            n: [[0; 3]; K],
            g: [[0; 3]; K],
            e: 0,
        }
    }
}

/// The code of a modulus in [2⁹, 2⁴¹) Pa, rounded to 27 mantissa bits; None outside (or NaN).
fn encode_modulus(e: f64) -> Option<u32> {
    if !(512.0..(1u64 << 41) as f64).contains(&e) {
        return None;
    }
    let q = (e.to_bits() - MODULUS_BASE_BITS + (1 << (MODULUS_SHIFT - 1))) >> MODULUS_SHIFT;
    // Rounding up just below 2⁴¹ leaves the range.
    u32::try_from(q).ok()
}

#[inline(always)]
fn decode_modulus(q: u32) -> f64 {
    f64::from_bits(((q as u64) << MODULUS_SHIFT) + MODULUS_BASE_BITS)
}

/// `v / step` rounded, when every component fits an i16 (None otherwise, or for NaN).
fn encode_vector(v: DVec3, step: f64) -> Option<[i16; 3]> {
    let q = (v / step).round();
    let fits = |x: f64| (-32767.0..=32767.0).contains(&x);
    (fits(q.x) && fits(q.y) && fits(q.z)).then_some([q.x as i16, q.y as i16, q.z as i16])
}

#[inline(always)]
fn widen(v: [i16; 3]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// The stored form of unit normal `n` and the unit vector the lookups are made along (zero
/// codes and NaN for a NaN normal).
#[inline(always)]
pub(crate) fn lookup_point(n: DVec3) -> ([i16; 3], DVec3) {
    // A unit normal's components round into range; a NaN normal stores nothing.
    let nq = encode_vector(n, NORMAL_STEP).unwrap_or([0; 3]);
    (nq, (widen(nq) * NORMAL_STEP).normalize())
}

impl ModulusCache {
    /// The entry for unit normal `n` and its first-order value at `n`: `lookups(at)` gives both
    /// bodies' moduli and global-frame gradients at `at`, the stored normal normalised
    /// ([`lookup_point`], then [`Entry::from_lookups`]).
    pub(crate) fn fresh(
        n: DVec3,
        lookups: impl FnOnce(DVec3) -> ((f64, DVec3), (f64, DVec3)),
    ) -> (Self, f64) {
        let (nq, at) = lookup_point(n);
        Self::from_lookups([n], [nq], [at], lookups(at))
    }
}

impl CrystalModulusCache {
    /// The entry for the bodies' crystal-frame unit normals `m` and its first-order value there:
    /// `lookups(at)` gives both bodies' moduli and crystal-frame gradients at `at`, the stored
    /// normals normalised ([`lookup_point`], then [`Entry::from_lookups`]).
    pub(crate) fn fresh(
        m: [DVec3; 2],
        lookups: impl FnOnce([DVec3; 2]) -> ((f64, DVec3), (f64, DVec3)),
    ) -> (Self, f64) {
        let ((q1, a1), (q2, a2)) = (lookup_point(m[0]), lookup_point(m[1]));
        Self::from_lookups(m, [q1, q2], [a1, a2], lookups([a1, a2]))
    }
}

impl<const K: usize> Entry<K> {
    /// The entry for the keys `m` (stored as `nq`, looked up along `at`, both from
    /// [`lookup_point`]) from both bodies' moduli and gradients at `at` (for one key both in the
    /// global frame; for two each body's with respect to its own key), and its first-order value
    /// at `m`. Eq 40 for two bodies and its gradient: Ẽ* = e₁e₂/(e₁ + e₂), with respect to the
    /// one key ∇Ẽ* = (e₂² ∇e₁ + e₁² ∇e₂)/(e₁ + e₂)², with respect to the two keys
    /// e₂² ∇e₁/(e₁ + e₂)² and e₁² ∇e₂/(e₁ + e₂)². When the modulus or a gradient cannot be stored,
    /// the entry is unset and the value is the expansion in full precision.
    #[inline(always)]
    pub(crate) fn from_lookups(
        m: [DVec3; K],
        nq: [[i16; 3]; K],
        at: [DVec3; K],
        ((e1, g1), (e2, g2)): ((f64, DVec3), (f64, DVec3)),
    ) -> (Self, f64) {
        let s = e1 + e2;
        let g: [DVec3; K] = if K == 1 {
            [(g1 * (e2 * e2) + g2 * (e1 * e1)) / (s * s); K]
        } else {
            std::array::from_fn(|k| [g1 * (e2 * e2), g2 * (e1 * e1)][k] / (s * s))
        };
        let e = e1 * e2 / s;
        let stored = encode_modulus(e).and_then(|eq| {
            let unit = decode_modulus(eq) * LOG_GRADIENT_STEP;
            let mut gq = [[0; 3]; K];
            for (q, g) in gq.iter_mut().zip(&g) {
                *q = encode_vector(*g / unit, 1.0)?;
            }
            nq.iter().all(|q| *q != [0; 3]).then_some(Self {
                n: nq,
                g: gq,
                e: eq,
            })
        });
        match stored {
            Some(c) => (c, c.value(m)),
            None => {
                let mut slope = g[0].dot(m[0] - at[0]);
                for k in 1..K {
                    slope += g[k].dot(m[k] - at[k]);
                }
                (Self::default(), e + slope)
            }
        }
    }

    /// A contact's keys at unit normal `n` (global frame) between bodies of crystal-from-global
    /// rotations `r1`, `r2`: `n` itself for one key, R₁ n and R₂ n for two.
    #[inline(always)]
    pub(crate) fn keys(n: DVec3, r1: &DMat3, r2: &DMat3) -> [DVec3; K] {
        std::array::from_fn(|k| match (K, k) {
            (1, _) => n,
            (_, 0) => *r1 * n,
            _ => *r2 * n,
        })
    }

    /// The first-order value at the keys `m` and whether each is still within the refresh angle
    /// (`refresh2` its square) of the entry's (false for NaN and for an unset entry).
    #[inline(always)]
    pub(crate) fn first_order(&self, m: [DVec3; K], refresh2: f64) -> (f64, bool) {
        let d: [DVec3; K] = std::array::from_fn(|k| m[k] - widen(self.n[k]) * NORMAL_STEP);
        let e = decode_modulus(self.e);
        let mut dot = widen(self.g[0]).dot(d[0]);
        let mut fresh = d[0].length_squared() < refresh2;
        for k in 1..K {
            dot += widen(self.g[k]).dot(d[k]);
            fresh &= d[k].length_squared() < refresh2;
        }
        let slope = dot * LOG_GRADIENT_STEP;
        (e + e * slope, fresh)
    }

    /// [`Entry::first_order`]'s value when the keys are within the refresh angle, else None.
    #[inline(always)]
    pub(crate) fn reuse(&self, m: [DVec3; K], refresh2: f64) -> Option<f64> {
        let (value, fresh_enough) = self.first_order(m, refresh2);
        fresh_enough.then_some(value)
    }

    /// The first-order value at the keys `m`.
    #[inline(always)]
    pub(crate) fn value(&self, m: [DVec3; K]) -> f64 {
        self.first_order(m, 0.0).0
    }

    /// Whether the entry holds a lookup.
    pub(crate) fn is_set(&self) -> bool {
        self.n[0] != [0; 3]
    }

    /// The entry in physical units: the keys it expands about (not normalised; the lookups were
    /// made along them), Ẽ* (Pa) and its gradient with respect to each key (Pa/rad).
    pub(crate) fn to_physical(self) -> ([DVec3; K], f64, [DVec3; K]) {
        let e = decode_modulus(self.e);
        let n = self.n.map(|n| widen(n) * NORMAL_STEP);
        (n, e, self.g.map(|g| widen(g) * (e * LOG_GRADIENT_STEP)))
    }

    /// The entry [`Entry::to_physical`] describes, exactly when it came from there; None when
    /// the values cannot be stored (another encoding, a corrupted file).
    pub(crate) fn from_physical(
        normal: [DVec3; K],
        modulus: f64,
        gradient: [DVec3; K],
    ) -> Option<Self> {
        let e = encode_modulus(modulus)?;
        // Only moduli on the code grid (decoding is exact, so re-encoding a decoded value is too).
        if decode_modulus(e) != modulus {
            return None;
        }
        let (mut n, mut g) = ([[0; 3]; K], [[0; 3]; K]);
        for k in 0..K {
            n[k] = encode_vector(normal[k], NORMAL_STEP)?;
            g[k] = encode_vector(gradient[k] / (modulus * LOG_GRADIENT_STEP), 1.0)?;
            if n[k] == [0; 3] {
                return None;
            }
        }
        Some(Self { n, g, e })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modulus_codes_round_to_27_bits_over_their_range() {
        let mut u = crate::test_support::uniform(0x9e37_79b9_7f4a_7c15);
        for _ in 0..10_000 {
            // Log-uniform over the whole range.
            let e = 2f64.powf(9.0 + 32.0 * u());
            let back = decode_modulus(encode_modulus(e).unwrap());
            assert!(((back - e) / e).abs() <= 2f64.powi(-28), "{e} → {back}");
        }
        // The ends: 2⁹ is code 0, the largest code is just below 2⁴¹.
        assert_eq!(encode_modulus(512.0), Some(0));
        assert_eq!(
            decode_modulus(u32::MAX),
            2f64.powi(41) * (1.0 - 2f64.powi(-28))
        );
        for e in [511.9, 2f64.powi(41), f64::NAN, f64::INFINITY, 0.0, -1e9] {
            assert_eq!(encode_modulus(e), None, "{e}");
        }
        // Just below 2⁴¹, rounding would leave the range.
        assert_eq!(encode_modulus(2f64.powi(41) * (1.0 - 2f64.powi(-30))), None);
    }

    /// A lookup that returns the exact first-order field Ẽ*(n) = e₀(1 + a·n) of two equal bodies
    /// (each 2e₀(1 + a·n), gradient tangent at `at`), to compare the entry against.
    fn linear(a: DVec3, e0: f64) -> impl Fn(DVec3) -> ((f64, DVec3), (f64, DVec3)) {
        move |at: DVec3| {
            let e = 2.0 * e0 * (1.0 + a.dot(at));
            let g = 2.0 * e0 * (a - at * a.dot(at));
            ((e, g), (e, g))
        }
    }

    #[test]
    fn entries_reproduce_the_expansion_to_their_stated_rounding() {
        let mut u = crate::test_support::uniform(0x2545_f491_4f6c_dd1d);
        let theta: f64 = 1e-3;
        for _ in 0..2000 {
            let n = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize();
            let a = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.5;
            let e0 = 1e11 * (0.5 + u());
            let field = linear(a, e0);
            let (c, v0) = ModulusCache::fresh(n, &field);
            assert!(c.is_set());
            // The stored normal is within ε of n, and the lookups were along it.
            let ([p], e, _) = c.to_physical();
            assert!((p - n).length() <= 0.5 * 3f64.sqrt() * NORMAL_STEP);
            let at = p.normalize();
            let ((e1, g1), _) = field(at);
            assert!(((e - 0.5 * e1) / e).abs() <= 2f64.powi(-28));
            // Along a step of θ from the lookup point, the entry's value against the exact
            // expansion Ẽ*(at) + ∇Ẽ*(at)·(m − at): within the modulus and gradient roundings.
            let (t1, _) = at.any_orthonormal_pair();
            let m = (at + t1 * (0.9 * theta)).normalize();
            let exact = 0.5 * (e1 + g1.dot(m - at));
            let bound = 2f64.powi(-28) + 0.5 * LOG_GRADIENT_STEP * 3f64.sqrt() * theta * 1.001;
            let (value, fresh) = c.first_order([m], (theta + NORMAL_STEP).powi(2));
            assert!(fresh);
            assert!(
                ((value - exact) / exact).abs() <= bound,
                "{value} vs {exact}"
            );
            // At the normal itself, `fresh` returns the entry's own value.
            assert_eq!(v0, c.value([n]));
        }
    }

    /// Keyed by two crystal-frame normals: against two bodies of linear fields
    /// e_k(m) = e₀ₖ(1 + a_k·m), each key turned by up to θ on its own, the entry's value is the
    /// exact two-variable expansion about its lookup points to the stated roundings (the
    /// gradient's rounding counted once per key); it is stale as soon as either key leaves the
    /// refresh angle; and its physical form round-trips exactly.
    #[test]
    fn crystal_keyed_entries_expand_in_both_normals() {
        let mut u = crate::test_support::uniform(0x51_7cc1_b727_220a);
        let mut unit = move || DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize();
        let theta: f64 = 1e-3;
        for k in 0..2000 {
            let m = [unit(), unit()];
            let a = [unit() * 0.3, unit() * 0.2];
            let e0 = [1.2e11, 0.7e11 + 1e8 * k as f64];
            let field = |k: usize, at: DVec3| {
                let e = e0[k] * (1.0 + a[k].dot(at));
                (e, e0[k] * (a[k] - at * a[k].dot(at)))
            };
            let (c, v0) = CrystalModulusCache::fresh(m, |at| (field(0, at[0]), field(1, at[1])));
            assert!(c.is_set());
            assert_eq!(v0, c.value(m));
            let (keys, e, _) = c.to_physical();
            let at = keys.map(DVec3::normalize);
            let ((e1, g1), (e2, g2)) = (field(0, at[0]), field(1, at[1]));
            let s = e1 + e2;
            assert!(((e - e1 * e2 / s) / e).abs() <= 2f64.powi(-28));
            // Both keys moved: the first-order value of Ẽ*(m₁, m₂) about the lookup points.
            let turn =
                |x: DVec3, f: f64| (x + x.any_orthonormal_vector() * (f * theta)).normalize();
            let moved = [turn(at[0], 0.9), turn(at[1], 0.5)];
            let exact = e1 * e2 / s
                + (g1 * (e2 * e2)).dot(moved[0] - at[0]) / (s * s)
                + (g2 * (e1 * e1)).dot(moved[1] - at[1]) / (s * s);
            let bound =
                2f64.powi(-28) + 2.0 * 0.5 * LOG_GRADIENT_STEP * 3f64.sqrt() * theta * 1.001;
            let (value, fresh) = c.first_order(moved, (theta + NORMAL_STEP).powi(2));
            assert!(fresh);
            assert!(
                ((value - exact) / exact).abs() <= bound,
                "{value} vs {exact}"
            );
            // Either key past the angle makes it stale.
            let far = [turn(at[0], 1.5), moved[1]];
            assert!(!c.first_order(far, theta.powi(2)).1);
            assert!(!c.first_order([moved[0], turn(at[1], 1.5)], theta.powi(2)).1);
            // The physical form, through single precision as a checkpoint stores it.
            let (n, e, g) = c.to_physical();
            let f = |v: DVec3| v.as_vec3().as_dvec3();
            assert_eq!(
                CrystalModulusCache::from_physical(n.map(f), e, g.map(f)),
                Some(c)
            );
        }
    }

    #[test]
    fn unstorable_entries_stay_unset_and_return_the_full_expansion() {
        let n = DVec3::new(0.3, -0.4, 0.5).normalize();
        // |∇ ln Ẽ*| of 10 rad⁻¹ exceeds the 4 rad⁻¹ range; a modulus of 100 Pa is below 2⁹ Pa.
        for (slope, e0) in [(10.0, 1e11), (0.0, 100.0)] {
            let field = move |at: DVec3| {
                let g = at.any_orthonormal_vector() * (2.0 * e0 * slope);
                ((2.0 * e0, g), (2.0 * e0, g))
            };
            let (c, v) = ModulusCache::fresh(n, field);
            assert_eq!(c, ModulusCache::default());
            assert!(!c.is_set());
            // Always stale, for any refresh angle the world accepts (≤ 0.1 rad).
            assert!(!c.first_order([n], 0.01).1);
            let at = (widen(encode_vector(n, NORMAL_STEP).unwrap()) * NORMAL_STEP).normalize();
            let ((e1, g1), _) = field(at);
            let expected = 0.5 * e1 + 0.5 * g1.dot(n - at);
            assert!(
                ((v - expected) / expected).abs() < 1e-15,
                "{v} vs {expected}"
            );
        }
        // A NaN normal stores nothing either.
        let (c, v) = ModulusCache::fresh(DVec3::NAN, linear(DVec3::X, 1e11));
        assert!(!c.is_set() && v.is_nan());
    }

    #[test]
    fn physical_form_round_trips_exactly_and_refuses_foreign_values() {
        let mut u = crate::test_support::uniform(7);
        for _ in 0..1000 {
            let n = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize();
            let a = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.5;
            let (c, _) = ModulusCache::fresh(n, linear(a, 1e11 * (0.5 + u())));
            assert!(c.is_set());
            let ([p], e, [g]) = c.to_physical();
            // Through single precision, as a checkpoint stores them.
            let f = |v: DVec3| v.as_vec3().as_dvec3();
            assert_eq!(ModulusCache::from_physical([f(p)], e, [f(g)]), Some(c));
            // A modulus off the code grid (an older file's) is refused, not re-rounded.
            assert_eq!(
                ModulusCache::from_physical([p], e * (1.0 + 1e-12), [g]),
                None
            );
        }
        assert_eq!(
            ModulusCache::from_physical([DVec3::ZERO], 1e11, [DVec3::ZERO]),
            None
        );
    }
}
