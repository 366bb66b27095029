//! The Verlet list against a brute-force search over random packings (proptest).

use super::support::*;
use proptest::prelude::*;

fn brute_force(p: &Particles, bx: &SimBox, skin: f64) -> Vec<(u32, u32)> {
    let mut v = vec![];
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let cut = p.radius[i] + p.radius[j] + skin;
            if bx.delta(p.position[i], p.position[j]).length_squared() < cut * cut {
                v.push((i as u32, j as u32));
            }
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The cell grid finds exactly the pairs of a brute-force O(N²) search.
    #[test]
    fn grid_equals_brute_force(n in 2usize..300, seed in any::<u64>(), poly in any::<bool>(), periodic in any::<[bool; 3]>(), skin in 1e-5..3e-3f64) {
        let (p, bx) = random_packing(n, seed, poly, periodic);
        let list = NeighbourList::build(&bx, &p.position, &p.radius, skin);
        let mut got = vec![];
        for i in 0..p.len() {
            for k in list.offsets[i]..list.offsets[i + 1] {
                got.push((i as u32, list.partner[k as usize]));
            }
        }
        prop_assert_eq!(got, brute_force(&p, &bx, skin));
    }
}
