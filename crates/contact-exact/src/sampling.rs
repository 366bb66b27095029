//! Sampling geometry of the polar maps (§5.2.1, Figs 4–5 and 15–16): the stereographic
//! projection of the hemisphere of contact normals onto the unit disk, and the square raster over
//! the disk whose cells each sample one direction.
//!
//! A direction is (α, β): azimuth α about e_z and polar angle β from e_z, the normal being
//! (cos α sin β, sin α sin β, cos β) as in [`crate::study`]. The hemisphere β ≤ π/2 maps onto the
//! closed unit disk.

/// The stereographic projection of §5.2.1 (from the pole −e_z onto the plane z = 0): the
/// direction (α, β) is drawn at tan(β/2) (cos α, sin α), so the hemisphere β ≤ π/2 fills the unit
/// disk, its rim β = π/2 being the unit circle.
pub fn stereographic(alpha: f64, beta: f64) -> (f64, f64) {
    let r = (0.5 * beta).tan();
    (r * alpha.cos(), r * alpha.sin())
}

/// The inverse of [`stereographic`]: (α, β) of the point (x, y), α ∈ (−π, π].
pub fn inverse_stereographic(x: f64, y: f64) -> (f64, f64) {
    (y.atan2(x), 2.0 * x.hypot(y).atan())
}

/// One square of a polar raster: column `ix` and row `iy` (upwards) of an n × n grid over
/// [−1, 1]² (the plane of [`stereographic`]), and the direction (α, β) sampled for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarCell {
    pub ix: usize,
    pub iy: usize,
    pub alpha: f64,
    pub beta: f64,
}

/// The polar raster of the maps: the squares of an n × n raster over [−1, 1]² (side 2/n, in the
/// plane of [`stereographic`]) that meet the unit disk, row by row from the bottom (iy = 0) and
/// left to right within a row. Each is sampled at the direction whose projection is its centre,
/// or, for a centre outside the disk, at a point of the square on the rim (β = π/2). The squares
/// cover the closed disk, so the raster samples the whole hemisphere.
pub fn polar_raster(n: usize) -> Vec<PolarCell> {
    let h = 2.0 / n as f64;
    let mut cells = vec![];
    for iy in 0..n {
        for ix in 0..n {
            let (cx, cy) = (-1.0 + (ix as f64 + 0.5) * h, -1.0 + (iy as f64 + 0.5) * h);
            // Nearest point of the square to the origin: inside the disk iff the square meets it.
            let nx = cx.abs() - 0.5 * h;
            let ny = cy.abs() - 0.5 * h;
            if nx.max(0.0).hypot(ny.max(0.0)) > 1.0 {
                continue;
            }
            let (x, y) = if cx.hypot(cy) > 1.0 {
                // Where the segment from the centre to the square's point nearest the origin
                // (inside the disk) crosses the rim: a point of the square with β = π/2.
                let (qx, qy) = (cx.signum() * nx.max(0.0), cy.signum() * ny.max(0.0));
                let (dx, dy) = (qx - cx, qy - cy);
                let (a, b, c) = (
                    dx * dx + dy * dy,
                    2.0 * (cx * dx + cy * dy),
                    cx * cx + cy * cy - 1.0,
                );
                let t = (-b - (b * b - 4.0 * a * c).max(0.0).sqrt()) / (2.0 * a);
                let (x, y) = (cx + t * dx, cy + t * dy);
                let r = x.hypot(y);
                (x / r, y / r)
            } else {
                (cx, cy)
            };
            let (alpha, beta) = inverse_stereographic(x, y);
            cells.push(PolarCell {
                ix,
                iy,
                alpha,
                beta: beta.min(std::f64::consts::FRAC_PI_2),
            });
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn stereographic_projection_maps_the_hemisphere_onto_the_unit_disk() {
        // Closed forms: β = 0 → centre, β = π/2 → radius tan(π/4) = 1, β = π/3 → tan(π/6) = 1/√3.
        assert_eq!(stereographic(1.0, 0.0), (0.0, 0.0));
        for k in 0..12 {
            let a = -PI + 0.3 + TAU_12 * k as f64;
            let (x, y) = stereographic(a, FRAC_PI_2);
            assert!((x.hypot(y) - 1.0).abs() < 1e-15);
            assert!((y.atan2(x) - a).abs() < 1e-12);
            let (x, y) = stereographic(a, PI / 3.0);
            assert!((x.hypot(y) - 1.0 / 3f64.sqrt()).abs() < 1e-15);
            let (a2, b2) = inverse_stereographic(x, y);
            assert!((a2 - a).abs() < 1e-12 && (b2 - PI / 3.0).abs() < 1e-12);
        }
    }
    const TAU_12: f64 = std::f64::consts::TAU / 12.0;

    #[test]
    fn the_raster_covers_the_disk_and_only_meets_it() {
        for n in [7, 21, 41] {
            let cells = polar_raster(n);
            let h = 2.0 / n as f64;
            let mut have = vec![false; n * n];
            for c in &cells {
                have[c.iy * n + c.ix] = true;
                assert!(c.beta >= 0.0 && c.beta <= FRAC_PI_2);
                // The sampled direction lies in (or on the rim nearest to) the square.
                let (x, y) = stereographic(c.alpha, c.beta);
                let (cx, cy) = (
                    -1.0 + (c.ix as f64 + 0.5) * h,
                    -1.0 + (c.iy as f64 + 0.5) * h,
                );
                assert!((x - cx).abs() <= 0.5 * h + 1e-12 && (y - cy).abs() <= 0.5 * h + 1e-12);
            }
            // Points of the closed disk, on a fine grid and on the rim, all fall in a raster square.
            let m = 400;
            for i in 0..=m {
                for j in 0..=m {
                    let (x, y) = (
                        -1.0 + 2.0 * i as f64 / m as f64,
                        -1.0 + 2.0 * j as f64 / m as f64,
                    );
                    if x.hypot(y) > 1.0 {
                        continue;
                    }
                    let ix = (((x + 1.0) / h) as usize).min(n - 1);
                    let iy = (((y + 1.0) / h) as usize).min(n - 1);
                    assert!(have[iy * n + ix], "n = {n}: ({x}, {y}) uncovered");
                }
            }
            // The disk's area is π; the squares' total is at least that and, for n = 41, close.
            let area = cells.len() as f64 * h * h;
            assert!(area >= PI, "{area}");
            if n == 41 {
                assert!(area < PI * 1.12, "{area}");
            }
        }
    }
}
