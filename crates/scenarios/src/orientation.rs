//! Orientations from the modulus map (Fig 4): zirconia has a band of high contact stiffness
//! along a great circle. Its pole p (crystal frame) is found as the direction whose great circle
//! has the largest mean Ẽ*(n): a search over 4000 quasi-uniform directions (a Fibonacci lattice,
//! spacing about 3.6°), each circle sampled at 72 points, then refined by a local search down to
//! 0.01°. Orientation 1 puts the band horizontal (p → global z); orientation 2 puts it in the
//! vertical plane parallel to y = x (p → (1, −1, 0)/√2).

use aniso_elastic::modulus::fibonacci_sphere;
use contact_table::ModulusTable;
use glam::{DQuat, DVec3};

/// Mean of Ẽ* over the great circle perpendicular to `p` (Pa).
pub fn circle_mean(table: &ModulusTable, p: DVec3) -> f64 {
    let p = p.normalize();
    let u = p.any_orthonormal_vector();
    let v = p.cross(u);
    let k = 72;
    (0..k)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / k as f64;
            table.lookup(u * t.cos() + v * t.sin())
        })
        .sum::<f64>()
        / k as f64
}

/// The pole of the stiff band (unit vector in the crystal frame, up to sign).
pub fn band_pole(table: &ModulusTable) -> DVec3 {
    let mut best = fibonacci_sphere(4000, 0.1)
        .into_iter()
        .filter(|d| d.z >= 0.0)
        .map(|d| (circle_mean(table, d), d))
        .fold(
            (f64::NEG_INFINITY, DVec3::Z),
            |a, b| if b.0 > a.0 { b } else { a },
        );
    // Local refinement: compass search on the sphere.
    let mut step = 0.05_f64;
    while step > 1.7e-4 {
        let (u, v) = (
            best.1.any_orthonormal_vector(),
            best.1.cross(best.1.any_orthonormal_vector()),
        );
        let mut improved = false;
        for dir in [u, -u, v, -v] {
            let cand = (best.1 + dir * step).normalize();
            let m = circle_mean(table, cand);
            if m > best.0 {
                best = (m, cand);
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best.1
}

/// Orientation 1: the band horizontal (its pole along global z).
pub fn orientation_1(pole: DVec3) -> DQuat {
    DQuat::from_rotation_arc(pole, DVec3::Z)
}

/// Orientation 2: the band in the vertical plane parallel to y = x (its pole along (1, −1, 0)/√2).
pub fn orientation_2(pole: DVec3) -> DQuat {
    DQuat::from_rotation_arc(pole, DVec3::new(1.0, -1.0, 0.0).normalize())
}
