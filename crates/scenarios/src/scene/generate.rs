//! Generated packings: a simple cubic lattice, or random insertion without overlaps, of the
//! atom types and counts of `[[particles.type]]`, with each type's diameters (one value or
//! uniform between two), from a seed. Both place every sphere wholly inside the region (so none
//! crosses a periodic seam) and never let two spheres overlap.

use std::collections::HashMap;

use anyhow::{bail, Result};
use contact_table::random::XorShift64;
use glam::DVec3;

use super::format::{Diameter, Generator};

/// One generated atom type: its type number, count, diameters and density (kg/m³).
pub struct TypeDraw {
    pub atom_type: u32,
    pub count: usize,
    pub diameter: Diameter,
    pub density: f64,
}

/// Generated particles, in id order (ids 1, 2, …).
#[derive(Debug, Default)]
pub struct Generated {
    pub atom_type: Vec<u32>,
    pub diameter: Vec<f64>,
    pub density: Vec<f64>,
    pub position: Vec<DVec3>,
}

/// A generator stream from a user's seed: small seeds (1, 2, …) are spread over the state space
/// first (splitmix64's finaliser), since xorshift's first outputs from a small state are small.
pub fn rng(seed: u64) -> XorShift64 {
    let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    XorShift64::new(z ^ (z >> 31))
}

/// Generates the particles of `types` in the region [lo, hi] (m). `spacing` is the lattice
/// spacing over the largest diameter.
pub fn generate(
    kind: Generator,
    types: &[TypeDraw],
    lo: DVec3,
    hi: DVec3,
    spacing: f64,
    seed: u64,
) -> Result<Generated> {
    let mut rng = rng(seed);
    // The type of each particle, shuffled (Fisher–Yates) so that types mix in space.
    let mut which: Vec<usize> = types
        .iter()
        .enumerate()
        .flat_map(|(k, t)| std::iter::repeat_n(k, t.count))
        .collect();
    for i in (1..which.len()).rev() {
        let j = (rng.uniform() * (i + 1) as f64) as usize;
        which.swap(i, j.min(i));
    }
    let diameters: Vec<f64> = which
        .iter()
        .map(|&k| match types[k].diameter {
            Diameter::Fixed(d) => d,
            Diameter::Uniform { min, max } => min + (max - min) * rng.uniform(),
        })
        .collect();
    let n = which.len();
    let d_max = diameters.iter().cloned().fold(0.0, f64::max);
    let mut g = Generated::default();
    let mut push = |k: usize, d: f64, x: DVec3| {
        g.atom_type.push(types[k].atom_type);
        g.diameter.push(d);
        g.density.push(types[k].density);
        g.position.push(x);
    };
    match kind {
        Generator::Lattice => {
            let a = spacing * d_max;
            let ext = hi - lo;
            let per = |l: f64| (l / a).floor().max(0.0) as usize;
            let (nx, ny, nz) = (per(ext.x), per(ext.y), per(ext.z));
            let sites = nx.saturating_mul(ny).saturating_mul(nz);
            if sites < n {
                bail!(
                    "[particles] generate = \"lattice\": the region {:?}..{:?} m holds {nx} × \
                     {ny} × {nz} = {sites} sites of spacing {a:e} m ({spacing} × the largest \
                     diameter {d_max:e} m), fewer than the {n} particles asked for: enlarge \
                     [particles] region (or [box]) or lower the counts",
                    lo.to_array(),
                    hi.to_array()
                );
            }
            for (s, (&k, &d)) in which.iter().zip(&diameters).enumerate() {
                let (i, j, l) = (s % nx, (s / nx) % ny, s / (nx * ny));
                let x = lo + a * (DVec3::new(i as f64, j as f64, l as f64) + 0.5);
                push(k, d, x);
            }
        }
        Generator::Random => {
            // Largest first: they are the hardest to place.
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| diameters[b].total_cmp(&diameters[a]));
            let cell = d_max;
            let key = |x: DVec3| {
                let c = ((x - lo) / cell).floor();
                (c.x as i64, c.y as i64, c.z as i64)
            };
            let mut grid: HashMap<(i64, i64, i64), Vec<(DVec3, f64)>> = HashMap::new();
            const ATTEMPTS: usize = 10_000;
            for (placed, &p) in order.iter().enumerate() {
                let r = 0.5 * diameters[p];
                let span = hi - lo - DVec3::splat(2.0 * r);
                if span.min_element() < 0.0 {
                    bail!(
                        "[particles] region {:?}..{:?} m is thinner than a diameter {:e} m",
                        lo.to_array(),
                        hi.to_array(),
                        2.0 * r
                    );
                }
                let mut found = None;
                'try_: for _ in 0..ATTEMPTS {
                    let x = lo
                        + DVec3::splat(r)
                        + span * DVec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                    let (cx, cy, cz) = key(x);
                    for dz in -1..=1 {
                        for dy in -1..=1 {
                            for dx in -1..=1 {
                                if let Some(v) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                                    if v.iter().any(|&(y, ry)| (x - y).length() < r + ry) {
                                        continue 'try_;
                                    }
                                }
                            }
                        }
                    }
                    found = Some(x);
                    break;
                }
                let Some(x) = found else {
                    bail!(
                        "[particles] generate = \"random\": no free place for particle {} of \
                         {n} (diameter {:e} m) after {ATTEMPTS} attempts: the region {:?}..{:?} \
                         m is too full for random insertion; enlarge [particles] region, lower \
                         the counts, or use generate = \"lattice\"",
                        placed + 1,
                        2.0 * r,
                        lo.to_array(),
                        hi.to_array()
                    );
                };
                grid.entry(key(x)).or_default().push((x, r));
                push(which[p], diameters[p], x);
            }
        }
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws() -> Vec<TypeDraw> {
        vec![
            TypeDraw {
                atom_type: 1,
                count: 150,
                diameter: Diameter::Fixed(0.01),
                density: 1000.0,
            },
            TypeDraw {
                atom_type: 2,
                count: 100,
                diameter: Diameter::Uniform {
                    min: 0.004,
                    max: 0.008,
                },
                density: 2000.0,
            },
        ]
    }

    /// Every pair's distance against the sum of radii, by brute force over all pairs.
    fn no_overlap_and_inside(g: &Generated, lo: DVec3, hi: DVec3) {
        let n = g.position.len();
        for i in 0..n {
            let r = 0.5 * g.diameter[i];
            let x = g.position[i];
            assert!(x.cmpge(lo + r).all() && x.cmple(hi - r).all(), "{i} at {x}");
            for j in 0..i {
                let d = (x - g.position[j]).length();
                assert!(d >= r + 0.5 * g.diameter[j], "{i} and {j} overlap");
            }
        }
    }

    #[test]
    fn both_generators_place_every_type_without_overlaps() {
        let (lo, hi) = (DVec3::ZERO, DVec3::new(0.1, 0.1, 0.2));
        for kind in [Generator::Lattice, Generator::Random] {
            let g = generate(kind, &draws(), lo, hi, 1.05, 7).unwrap();
            assert_eq!(g.position.len(), 250);
            assert_eq!(g.atom_type.iter().filter(|&&t| t == 1).count(), 150);
            assert!(g
                .diameter
                .iter()
                .zip(&g.atom_type)
                .all(|(&d, &t)| if t == 1 {
                    d == 0.01
                } else {
                    (0.004..=0.008).contains(&d)
                }));
            no_overlap_and_inside(&g, lo, hi);
            // Same seed, same packing; another seed, another.
            let again = generate(kind, &draws(), lo, hi, 1.05, 7).unwrap();
            assert_eq!(again.position, g.position);
            let other = generate(kind, &draws(), lo, hi, 1.05, 8).unwrap();
            assert!(other.atom_type != g.atom_type || other.position != g.position);
        }
    }

    #[test]
    fn a_region_too_small_is_an_error_naming_the_key() {
        let (lo, hi) = (DVec3::ZERO, DVec3::splat(0.03));
        for kind in [Generator::Lattice, Generator::Random] {
            let e = generate(kind, &draws(), lo, hi, 1.05, 1).unwrap_err();
            assert!(e.to_string().contains("[particles]"), "{e}");
        }
    }
}
