//! The cost of a Verlet-list build at 10⁴ particles (a timing, not a check; ignored by default):
//! `RAYON_NUM_THREADS=1 cargo test -p dem-core --test neighbour_build -- --ignored --nocapture`.

use std::time::Instant;

use contact_table::random::XorShift64;
use dem_core::neighbours::NeighbourList;
use dem_core::SimBox;
use glam::DVec3;

/// 10 648 spheres (d = 10 mm ± 10 %) on a jittered 22³ simple cubic lattice of spacing 10.1 mm,
/// in a box periodic in x and y (or open), open in z.
fn pack(periodic: bool) -> (SimBox, Vec<DVec3>, Vec<f64>) {
    let mut rng = XorShift64::new(0x2545_f491_4f6c_dd1d);
    let mut u = move || rng.symmetric();
    let (k, a) = (22, 0.0101);
    let (mut x, mut r) = (vec![], vec![]);
    for iz in 0..k {
        for iy in 0..k {
            for ix in 0..k {
                let c = DVec3::new(ix as f64, iy as f64, iz as f64) + 0.5;
                x.push(c * a + DVec3::new(u(), u(), u()) * 2e-4);
                r.push(0.005 * (1.0 + 0.1 * u()));
            }
        }
    }
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(k as f64 * a, k as f64 * a, 1.0),
        periodic: [periodic, periodic, false],
    };
    (bx, x, r)
}

#[test]
#[ignore = "a timing; run with --ignored --nocapture"]
fn list_build_time_at_ten_thousand_particles() {
    for periodic in [true, false] {
        let (bx, x, r) = pack(periodic);
        let mut times = vec![];
        let mut pairs = 0;
        for _ in 0..150 {
            let t = Instant::now();
            let list = NeighbourList::build(&bx, &x, &r, 1e-3);
            times.push(t.elapsed().as_secs_f64());
            pairs = list.pairs();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "list build, {} particles, periodic xy {periodic}: {pairs} pairs, min {:.3} ms, median \
             {:.3} ms ({} threads)",
            x.len(),
            1e3 * times[0],
            1e3 * times[times.len() / 2],
            rayon::current_num_threads()
        );
    }
}

/// 200 spheres (d = 10 mm) in a 0.1 m cube and one at z = 1000 m, in a box 1000 m wide
/// periodic in x and y (issue #19's scene): the build time and the process's peak resident
/// memory after it.
#[test]
#[ignore = "a timing; run with --ignored --nocapture"]
fn list_build_time_with_a_far_outlier() {
    let mut rng = XorShift64::new(0x2545_f491_4f6c_dd1d);
    let mut x: Vec<DVec3> = (0..201)
        .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.1)
        .collect();
    x[137] = DVec3::new(0.05, 0.05, 1000.0);
    let r = vec![0.005; x.len()];
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::splat(1000.0),
        periodic: [true, true, false],
    };
    let t = Instant::now();
    let list = NeighbourList::build(&bx, &x, &r, 1e-3);
    let took = t.elapsed().as_secs_f64();
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let peak = status
        .lines()
        .find(|l| l.starts_with("VmHWM"))
        .unwrap_or("VmHWM: ?");
    println!(
        "list build, 201 particles, one at z = 1000 m: {} pairs, {:.3} ms, {peak}",
        list.pairs(),
        1e3 * took
    );
}
