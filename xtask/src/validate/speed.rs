//! Speed against accuracy of one contact evaluation (`speed_accuracy`): for spheres (e_g = 0) on
//! zirconia, the cost of one evaluation (ns, timed here over the same directions, single thread,
//! median of 5 passes) and the mean and largest relative error of the force against the exact law
//! (and of each table against the direct law it tabulates), for the exact law, the truncated and
//! ad hoc laws direct and from tables, and isotropic Hertz with the Voigt–Reuss–Hill modulus:
//! `speed_accuracy.svg` and a table in the report.

use std::time::Instant;

use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, Stiffness};
use anyhow::Result;
use contact_exact::study::gauss_legendre01;
use contact_exact::{exact_law, ContactBody, ExactSettings, Gap};
use contact_table::{Grid, Interp, Law, ModulusTable};
use glam::DVec3;
use rayon::prelude::*;
use serde_json::{json, Value};
use svg_plot::{Mark, Plot, Series};

use super::Output;
use crate::stats::median;

/// Times and scores every method on an `na` × `nm` hemisphere grid; writes the figure, the
/// report's table and `speed_accuracy` of the summary.
pub fn run(o: &mut Output, (na, nm): (usize, usize)) -> Result<()> {
    let sa = speed_accuracy(na, nm, &mut o.report)?;
    o.write("speed_accuracy.svg", &speed_plot(&sa))?;
    o.summary.insert("speed_accuracy".into(), json!(sa));
    Ok(())
}

/// Isotropic E* = E/(1 − ν²) from the Voigt–Reuss–Hill averages of the bulk and shear moduli
/// (Hill 1952; `aniso_elastic::tangential::hill_moduli`).
pub fn vrh_plane_strain_modulus(c: &Stiffness) -> f64 {
    let (k, g) = aniso_elastic::tangential::hill_moduli(c);
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = aniso_elastic::tangential::poisson_from_bulk_shear(k, g);
    e / (1.0 - nu * nu)
}

/// Speed against accuracy for zirconia spheres (e_g = 0) over the `na` × `nm` hemisphere: rows
/// `{method, ns_per_eval, mean_rel_error, max_rel_error}`; the report's table is appended.
fn speed_accuracy(na: usize, nm: usize, report: &mut String) -> Result<Vec<Value>> {
    let zr = Material::builtin("zirconia").expect("built-in");
    let hs = HalfSpace::new(&zr.stiffness);
    let body = Body::new(&zr.stiffness);
    let gap = Gap::new(1e6, 1e6)?;
    let delta = 1e-7;
    let nodes = gauss_legendre01(nm);
    let mut dirs = vec![];
    for i in 0..na {
        let alpha = std::f64::consts::TAU * (i as f64 + 0.5) / na as f64;
        for &(mu, w) in &nodes {
            let beta = mu.acos();
            dirs.push((
                DVec3::new(alpha.cos() * beta.sin(), alpha.sin() * beta.sin(), mu),
                polar_axes(alpha, beta).0,
                w / na as f64,
            ));
        }
    }
    let exact: Vec<f64> = dirs
        .par_iter()
        .map(|(n, x, _)| {
            exact_law(
                &[ContactBody {
                    half_space: &hs,
                    basis: ContactBasis::new(*n, *x).expect("valid"),
                }],
                gap,
                delta,
                ExactSettings::default(),
            )
            .map(|e| e.contact.force)
        })
        .collect::<Result<_, _>>()?;
    let r_eff = 0.5 / gap.m;
    // Eq 41 as the fast law and the DEM evaluate it (one square root, no `powf`).
    let hertz = |e: f64| contact_table::law::sphere_force(e, r_eff, delta).0;
    let table = |law, grid| ModulusTable::generate(&zr, law, grid, Quadrature::DEFAULT, &|_, _| {});
    let t_default = table(Law::Truncated, Law::Truncated.default_grid())?;
    let t_c32 = table(
        Law::Truncated,
        Grid::CubeMap {
            cells: 32,
            interp: Interp::Cubic,
        },
    )?;
    let t_b64 = table(
        Law::Truncated,
        Grid::CubeMap {
            cells: 64,
            interp: Interp::Bilinear,
        },
    )?;
    let t_ll = table(
        Law::Truncated,
        Grid::LatLong {
            n_alpha: 100,
            n_beta: 50,
        },
    )?;
    let t_adhoc = table(Law::AdHoc, Law::AdHoc.default_grid())?;
    let e_vrh = vrh_plane_strain_modulus(&zr.stiffness);
    // Each method fills the forces of every direction: one evaluation at a time (`each`), or a
    // table's batched lookups (four f64 or eight f32 directions per AVX2 register).
    type Forces<'a> = Box<dyn Fn(&mut [f64]) + Sync + 'a>;
    type Method<'a> = (&'a str, Forces<'a>);
    fn each<'a>(f: impl Fn(usize) -> f64 + Sync + 'a) -> Forces<'a> {
        Box::new(move |out: &mut [f64]| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = std::hint::black_box(f(std::hint::black_box(k)));
            }
        })
    }
    let normals: Vec<DVec3> = dirs.iter().map(|d| d.0).collect();
    let normals_f32: Vec<[f32; 4]> = normals
        .iter()
        .map(|n| [n.x as f32, n.y as f32, n.z as f32, 0.0])
        .collect();
    let methods: Vec<Method> = vec![
        (
            "exact law (direct; the reference)",
            each(|k| {
                let (n, x, _) = dirs[k];
                exact_law(
                    &[ContactBody {
                        half_space: &hs,
                        basis: ContactBasis::new(n, x).expect("valid"),
                    }],
                    gap,
                    delta,
                    ExactSettings::default(),
                )
                .map_or(f64::NAN, |e| e.contact.force)
            }),
        ),
        (
            "truncated, direct",
            each(|k| {
                hertz(
                    body.truncated_modulus(dirs[k].0, Quadrature::DEFAULT)
                        .unwrap_or(f64::NAN),
                )
            }),
        ),
        (
            "truncated, table cube cubic 48 (default)",
            each(|k| hertz(t_default.lookup(dirs[k].0))),
        ),
        (
            "truncated, table cube cubic 48, batched",
            Box::new(|out: &mut [f64]| {
                t_default.lookup_many(std::hint::black_box(&normals), out);
                // The force per direction as in `each` (the same opaque steps around it).
                for e in out.iter_mut() {
                    *e = std::hint::black_box(hertz(std::hint::black_box(*e)));
                }
            }),
        ),
        (
            "truncated, table cube cubic 48, batched f32",
            Box::new(|out: &mut [f64]| {
                let mut e = vec![0.0f32; out.len()];
                t_default.lookup_many_f32(std::hint::black_box(&normals_f32), &mut e);
                for (o, &e) in out.iter_mut().zip(&e) {
                    *o = std::hint::black_box(hertz(std::hint::black_box(e.into())));
                }
            }),
        ),
        (
            "truncated, table cube cubic 32",
            each(|k| hertz(t_c32.lookup(dirs[k].0))),
        ),
        (
            "truncated, table cube bilinear 64",
            each(|k| hertz(t_b64.lookup(dirs[k].0))),
        ),
        (
            "truncated, table lat-long bilinear 100x50 (paper)",
            each(|k| hertz(t_ll.lookup(dirs[k].0))),
        ),
        (
            "ad hoc, direct",
            each(|k| hertz(body.adhoc(dirs[k].0).map_or(f64::NAN, |a| a.e_star))),
        ),
        (
            "ad hoc, table cube cubic 64 (its default)",
            each(|k| hertz(t_adhoc.lookup(dirs[k].0))),
        ),
        (
            "isotropic Hertz, Voigt-Reuss-Hill modulus",
            each(|_| hertz(e_vrh)),
        ),
    ];
    // The direct truncated and ad hoc forces, the references of the tables' interpolation error.
    let direct_forces: Vec<Vec<f64>> = ["truncated, direct", "ad hoc, direct"]
        .iter()
        .map(|name| {
            let f = &methods.iter().find(|m| m.0 == *name).expect("listed").1;
            let mut forces = vec![0.0; dirs.len()];
            f(&mut forces);
            forces
        })
        .collect();
    let mut sa = vec![];
    report.push_str("\n## Speed against accuracy (zirconia spheres, one body on a rigid flat)\n\n| method | ns per evaluation | mean rel. error | max rel. error | table vs direct law, max rel. |\n|---|---|---|---|---|\n");
    for (name, f) in &methods {
        let reps =
            if name.starts_with("exact") || name.contains("direct") && name.starts_with("trunc") {
                1
            } else {
                200
            };
        let mut times = vec![];
        let mut forces = vec![0.0; dirs.len()];
        for _ in 0..5 {
            let t = Instant::now();
            for _ in 0..reps {
                f(&mut forces);
            }
            times.push(t.elapsed().as_secs_f64() * 1e9 / (reps * dirs.len()) as f64);
        }
        let ns = median(&times);
        let (mut mean, mut max) = (0.0, 0.0_f64);
        for (k, fk) in forces.iter().enumerate() {
            let err = ((fk - exact[k]) / exact[k]).abs();
            mean += dirs[k].2 * err;
            max = max.max(err);
        }
        // Interpolation error: a table against the direct law it tabulates.
        let direct = if !name.contains("table") {
            None
        } else if name.starts_with("truncated") {
            Some(&direct_forces[0])
        } else {
            Some(&direct_forces[1])
        };
        let vs_direct = direct.map(|d| {
            forces
                .iter()
                .zip(d.iter())
                .map(|(f, g)| ((f - g) / g).abs())
                .fold(0.0, f64::max)
        });
        let vs = vs_direct.map_or("".to_string(), |v| format!("{v:.1e}"));
        report.push_str(&format!(
            "| {name} | {ns:.1} | {mean:.2e} | {max:.2e} | {vs} |\n"
        ));
        sa.push(json!({"method": name, "ns_per_eval": ns, "mean_rel_error": mean, "max_rel_error": max, "max_rel_error_vs_direct_law": vs_direct}));
    }
    report.push_str("\nTimes are single-thread medians of 5 passes over the same directions, taken in this run (noisy on a shared machine; criterion medians are in docs/tables.md). The default table of the truncated law (cube map, cubic, 48 cells; 64 for the ad hoc law, which needs them to stay below 1e-5) keeps its interpolation error at 1.7e-6 (docs/tables.md); against the exact law every table is indistinguishable from the direct truncated law, whose own error (about 2e-3 for zirconia spheres) dominates, at 250 times less cost. The isotropic Voigt–Reuss–Hill baseline is as wrong as the ad hoc law.\n");
    Ok(sa)
}

/// Short names for the speed chart.
fn short(method: &str) -> String {
    method
        .replace("truncated, table cube cubic 48, batched", "T 48 batch")
        .replace("truncated, table ", "T ")
        .replace("ad hoc, table ", "A ")
        .replace("truncated, direct", "T direct")
        .replace("ad hoc, direct", "A direct")
        .replace("isotropic Hertz, Voigt-Reuss-Hill modulus", "VRH Hertz")
        .replace(" (default)", "")
        .replace(" (paper)", "")
        .replace("lat-long bilinear ", "lat-long ")
}

/// ns per evaluation against the mean and max relative error, log–log.
fn speed_plot(sa: &[Value]) -> String {
    let rows: Vec<(String, f64, f64, f64)> = sa
        .iter()
        .map(|r| {
            (
                r["method"].as_str().unwrap_or("").to_string(),
                r["ns_per_eval"].as_f64().unwrap_or(f64::NAN),
                r["mean_rel_error"].as_f64().unwrap_or(f64::NAN),
                r["max_rel_error"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .filter(|r| r.2 > 0.0)
        .collect();
    let (def, rest): (Vec<_>, Vec<_>) = rows.iter().partition(|r| r.0.contains("(default)"));
    let col = |v: &[&(String, f64, f64, f64)], k: usize| -> Vec<f64> {
        v.iter()
            .map(|r| match k {
                1 => r.1,
                2 => r.2,
                _ => r.3,
            })
            .collect()
    };
    let (rx, rmean, rmax) = (col(&rest, 1), col(&rest, 2), col(&rest, 3));
    let interp: Vec<(f64, f64, String)> = sa
        .iter()
        .filter_map(|r| {
            Some((
                r["ns_per_eval"].as_f64()?,
                r["max_rel_error_vs_direct_law"].as_f64()?,
                short(r["method"].as_str()?),
            ))
        })
        .collect();
    let ix: Vec<f64> = interp.iter().map(|r| r.0).collect();
    let iy: Vec<f64> = interp.iter().map(|r| r.1).collect();
    let mut interp_s = Series::new(
        "tables: max error vs their direct law",
        &ix,
        &iy,
        Mark::Points,
    )
    .colour("#9467bd");
    interp_s.point_labels = interp.iter().map(|r| r.2.clone()).collect();
    let (dx, dmean, dmax) = (col(&def, 1), col(&def, 2), col(&def, 3));
    let mut mean_s =
        Series::new("mean relative error", &rx, &rmean, Mark::Points).colour("#1f77b4");
    mean_s.point_labels = rest.iter().map(|r| short(&r.0)).collect();
    let mut def_s = Series::new(
        "default: cube cubic 48, truncated (mean)",
        &dx,
        &dmean,
        Mark::Points,
    )
    .colour("#2ca02c");
    def_s.point_labels = vec!["default".into()];
    let exact_ns = sa
        .iter()
        .find(|r| r["method"].as_str().is_some_and(|m| m.starts_with("exact")))
        .and_then(|r| r["ns_per_eval"].as_f64())
        .unwrap_or(f64::NAN);
    Plot {
        title: "Speed against accuracy: one contact evaluation, zirconia spheres on a flat".into(),
        x_label: "cost per evaluation (ns, single thread, this run)".into(),
        y_label: "relative error of F (against the exact law unless noted)".into(),
        series: vec![
            mean_s,
            Series::new("max relative error", &rx, &rmax, Mark::Points).colour("#ff7f0e"),
            def_s,
            Series::new("default (max)", &dx, &dmax, Mark::Points).colour("#98df8a"),
            interp_s,
        ],
        log_x: true,
        log_y: true,
        // Below the tables' smallest interpolation error (1.4e-6), so that its labels are drawn.
        y_include: Some(3e-7),
        notes: vec![
            format!("Not drawn: the exact law (the reference, error 0) at {exact_ns:.0} ns. T = truncated, A = ad hoc."),
            "Default = cube cubic 48 for the truncated law (error 1.7e-6; 64 for the ad hoc law), docs/tables.md:".into(),
            "its error against the exact law is the truncated law's own, at ~1/250 of the direct truncated cost.".into(),
        ],
        ..Default::default()
    }
    .render()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vrh_of_an_isotropic_solid_is_its_plane_strain_modulus() {
        let (e, nu) = (120e9, 0.27);
        let got = vrh_plane_strain_modulus(&Stiffness::isotropic(e, nu).unwrap());
        assert!((got / (e / (1.0 - nu * nu)) - 1.0).abs() < 1e-12);
        // For a cubic crystal the Voigt and Reuss bounds differ and Hill lies between the
        // extreme directional moduli.
        let iron = Material::builtin("iron").unwrap().stiffness;
        let b = Body::new(&iron);
        let hill = vrh_plane_strain_modulus(&iron);
        let lo = b.truncated_modulus(DVec3::X, Quadrature::DEFAULT).unwrap();
        let hi = b
            .truncated_modulus(DVec3::ONE, Quadrature::DEFAULT)
            .unwrap();
        assert!(lo < hill && hill < hi, "{lo} < {hill} < {hi}");
    }
}
