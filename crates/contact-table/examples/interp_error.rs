//! Interpolation error of each grid scheme and resolution against the direct Ẽ*(n), for iron,
//! quartz and zirconia (truncated law), over 4000 quasi-random directions plus the poles and the
//! α = 0 seam. Prints a markdown table (docs/tables.md).
//! Run: `cargo run --release -p contact-table --example interp_error`
use aniso_elastic::{Body, Material, Quadrature};
use contact_table::{Grid, Interp, Law, ModulusTable};
use glam::DVec3;

fn directions() -> Vec<DVec3> {
    let mut v = aniso_elastic::modulus::fibonacci_sphere(4000, 0.1);
    // Poles, near-poles, the seam α = 0 and cube edges/corners.
    for d in [
        DVec3::Z,
        -DVec3::Z,
        DVec3::new(1e-9, 0.0, 1.0),
        DVec3::new(0.3, -1e-12, 0.9),
        DVec3::ONE,
        DVec3::new(1.0, 1.0, 0.2),
        DVec3::new(1.0, -1.0, 1.0),
    ] {
        v.push(d.normalize());
    }
    v
}

fn main() {
    let dirs = directions();
    let grids = [
        (
            "lat-long bilinear 60×30 (paper's published)",
            Grid::LatLong {
                n_alpha: 59,
                n_beta: 29,
            },
        ),
        (
            "lat-long bilinear 100×50 (paper)",
            Grid::LatLong {
                n_alpha: 100,
                n_beta: 50,
            },
        ),
        (
            "lat-long bilinear 360×180",
            Grid::LatLong {
                n_alpha: 360,
                n_beta: 180,
            },
        ),
        (
            "cube bilinear 64",
            Grid::CubeMap {
                cells: 64,
                interp: Interp::Bilinear,
            },
        ),
        (
            "cube bilinear 256",
            Grid::CubeMap {
                cells: 256,
                interp: Interp::Bilinear,
            },
        ),
        (
            "cube cubic 16",
            Grid::CubeMap {
                cells: 16,
                interp: Interp::Cubic,
            },
        ),
        (
            "cube cubic 32",
            Grid::CubeMap {
                cells: 32,
                interp: Interp::Cubic,
            },
        ),
        (
            "cube cubic 48",
            Grid::CubeMap {
                cells: 48,
                interp: Interp::Cubic,
            },
        ),
        (
            "cube cubic 64",
            Grid::CubeMap {
                cells: 64,
                interp: Interp::Cubic,
            },
        ),
        (
            "cube cubic 96",
            Grid::CubeMap {
                cells: 96,
                interp: Interp::Cubic,
            },
        ),
    ];
    println!("| scheme | values | KiB | iron max | iron mean | quartz max | quartz mean | zirconia max | zirconia mean |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mats: Vec<_> = ["iron", "quartz", "zirconia"]
        .iter()
        .map(|n| Material::builtin(n).unwrap())
        .collect();
    let direct: Vec<Vec<f64>> = mats
        .iter()
        .map(|m| {
            let b = Body::new(&m.stiffness);
            dirs.iter()
                .map(|&n| b.truncated_modulus(n, Quadrature::DEFAULT).unwrap())
                .collect()
        })
        .collect();
    let direct_adhoc: Vec<Vec<f64>> = mats
        .iter()
        .map(|m| {
            let b = Body::new(&m.stiffness);
            dirs.iter().map(|&n| b.adhoc(n).unwrap().e_star).collect()
        })
        .collect();
    let rows = grids
        .iter()
        .map(|&(l, g)| (l.to_string(), g, Law::Truncated, &direct))
        .chain(
            [
                (
                    "cube cubic 48 — ad hoc law",
                    Grid::CubeMap {
                        cells: 48,
                        interp: Interp::Cubic,
                    },
                ),
                (
                    "cube cubic 64 — ad hoc law (default)",
                    Grid::CubeMap {
                        cells: 64,
                        interp: Interp::Cubic,
                    },
                ),
            ]
            .into_iter()
            .map(|(l, g)| (l.to_string(), g, Law::AdHoc, &direct_adhoc)),
        );
    for (label, grid, law, direct) in rows {
        let mut cells = vec![];
        for (m, d) in mats.iter().zip(direct.iter()) {
            let t = ModulusTable::generate(m, law, grid, Quadrature::DEFAULT, &|_, _| {}).unwrap();
            let errs: Vec<f64> = dirs
                .iter()
                .zip(d)
                .map(|(&n, &r)| ((t.lookup(n) - r) / r).abs())
                .collect();
            let max = errs.iter().cloned().fold(0.0, f64::max);
            let mean = errs.iter().sum::<f64>() / errs.len() as f64;
            cells.push(format!("{max:.1e} | {mean:.1e}"));
        }
        println!(
            "| {label} | {} | {:.0} | {} |",
            grid.len(),
            grid.len() as f64 * 8.0 / 1024.0,
            cells.join(" | ")
        );
    }
}
