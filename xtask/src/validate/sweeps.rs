//! Eq 50 against the gap eccentricity and the anisotropy ratio (Figs 6–9): the mean relative
//! error of the truncated and ad hoc laws against the exact law over the hemisphere of contact
//! normals, and the force statistics, for a rigid flat at δ = 100 nm (M = 1 µm⁻¹,
//! N = M/(1 − e_g²); [`maps::gap`]).
//!
//! - [`eg_sweep`]: iron, quartz and zirconia for e_g = 0 … 0.95 (`--quick`: 5 values): Fig 6
//!   (force statistics, `fig6_<material>.svg`), Fig 7 (`fig7.svg`), `eg_sweep.csv`;
//! - [`ar_sweep`]: a cubic material with iron's C11 and C12 and AR = 2C44/(C11 − C12) from 0.3
//!   to 4 (eq 51; `--quick`: 5 values), e_g = 0 and 0.7: Figs 8, 9, `ar_sweep.csv`.

use aniso_elastic::{Material, Stiffness};
use anyhow::Result;
use contact_exact::study::{hemisphere_study, HemisphereStudy, LawStats};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use svg_plot::{Mark, Plot, Series};

use super::{bar, maps, Output, LAW_COLOUR, MATS, MAT_COLOUR};

/// The e_g key of `mean_relative_error`: "0", "0.5", …
fn eg_key(eg: f64) -> String {
    if eg == 0.0 {
        "0".to_string()
    } else {
        format!("{eg}")
    }
}

/// The cubic material of eq 51: iron's C11 and C12, C44 = AR (C11 − C12)/2.
pub fn cubic_of_ratio(iron: &Stiffness, ar: f64) -> Stiffness {
    let (c11, c12) = (iron.c(1, 1), iron.c(1, 2));
    Stiffness::cubic(c11, c12, 0.5 * ar * (c11 - c12)).expect("stable for AR > 0")
}

/// Eq 50's study for each (stiffness, e_g) case, in parallel.
pub fn studies(
    cases: &[(Stiffness, f64)],
    grid: (usize, usize),
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<HemisphereStudy>> {
    Ok(cases
        .par_iter()
        .map(|(st, eg)| {
            let r = hemisphere_study(st, maps::gap(*eg), maps::DELTA, grid.0, grid.1);
            tick();
            r
        })
        .collect::<Result<_, _>>()?)
}

/// Eq 50 and the force statistics against e_g (Figs 6–7), on an `na` × `nm` hemisphere grid.
pub fn eg_sweep(o: &mut Output, quick: bool, (na, nm): (usize, usize)) -> Result<()> {
    let egs: Vec<f64> = if quick {
        vec![0.0, 0.25, 0.5, 0.7, 0.9]
    } else {
        (0..20).map(|k| k as f64 / 20.0).collect()
    };
    let cases: Vec<(Stiffness, f64)> = MATS
        .iter()
        .flat_map(|m| {
            let st = Material::builtin(m).expect("built-in").stiffness;
            egs.iter().map(move |e| (st.clone(), *e))
        })
        .collect();
    let b = bar(cases.len() as u64, "eq 50 against e_g (Figs 6-7)");
    let eg_studies = studies(&cases, (na, nm), &|| b.inc(1))?;
    b.finish_and_clear();
    let mut mre = Map::new();
    o.report.push_str("## Mean relative error of eq 50 against the exact law\n\n| material | e_g | truncated | ad hoc | exact force mean / min / max (mN) |\n|---|---|---|---|---|\n");
    let mut csv = String::from(
        "material,e_g,law,mean_rel_error,max_rel_error,mean_force_n,min_force_n,max_force_n\n",
    );
    let mut sweep_json = vec![];
    for (k, s) in eg_studies.iter().enumerate() {
        let (m, eg) = (MATS[k / egs.len()], egs[k % egs.len()]);
        for (law, st) in [
            ("exact", s.exact),
            ("truncated", s.truncated),
            ("adhoc", s.adhoc),
        ] {
            csv.push_str(&format!(
                "{m},{eg},{law},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                st.mean_rel_error, st.max_rel_error, st.mean_force, st.min_force, st.max_force
            ));
        }
        sweep_json.push(json!({"material": m, "e_g": eg, "study": s}));
        if [0.0, 0.5, 0.7, 0.9].contains(&eg) {
            let entry = mre
                .entry(m.to_string())
                .or_insert_with(|| json!({"truncated": {}, "adhoc": {}}));
            entry["truncated"][eg_key(eg)] = json!(s.truncated.mean_rel_error);
            entry["adhoc"][eg_key(eg)] = json!(s.adhoc.mean_rel_error);
            o.report.push_str(&format!(
                "| {m} | {eg} | {:.3}% | {:.2}% | {:.3} / {:.3} / {:.3} |\n",
                100.0 * s.truncated.mean_rel_error,
                100.0 * s.adhoc.mean_rel_error,
                1e3 * s.exact.mean_force,
                1e3 * s.exact.min_force,
                1e3 * s.exact.max_force
            ));
        }
    }
    o.write("eg_sweep.csv", &csv)?;
    o.summary
        .insert("mean_relative_error".into(), Value::Object(mre));
    o.summary.insert("eg_sweep".into(), json!(sweep_json));
    let per_mat = |mi: usize| &eg_studies[mi * egs.len()..(mi + 1) * egs.len()];
    for (mi, m) in MATS.iter().enumerate() {
        let st = per_mat(mi);
        o.write(
            &format!("fig6_{m}.svg"),
            &stats_plot(
                &format!("Fig 6 ({m}): force over all contact normals against e_g, δ = 100 nm"),
                "gap eccentricity e_g",
                &egs,
                st,
            ),
        )?;
    }
    let err_series: Vec<(String, Vec<f64>, Mark, usize)> = MATS
        .iter()
        .enumerate()
        .flat_map(|(mi, m)| {
            let st = per_mat(mi);
            [
                (
                    format!("{m}, truncated"),
                    st.iter()
                        .map(|s| 100.0 * s.truncated.mean_rel_error)
                        .collect(),
                    Mark::LinePoints,
                    mi,
                ),
                (
                    format!("{m}, ad hoc"),
                    st.iter().map(|s| 100.0 * s.adhoc.mean_rel_error).collect(),
                    Mark::Dashed,
                    mi,
                ),
            ]
        })
        .collect();
    o.write(
        "fig7.svg",
        &Plot {
            title: "Fig 7: mean relative error of eq 50 against e_g (log scale)".into(),
            x_label: "gap eccentricity e_g".into(),
            y_label: "mean relative error (%)".into(),
            series: err_series
                .iter()
                .map(|(l, y, mk, c)| Series::new(l.clone(), &egs, y, *mk).colour(MAT_COLOUR[*c]))
                .collect(),
            hlines: vec![
                (0.1, "0.1% (paper, spheres)".into()),
                (1.0, "1% (paper, ellipsoids)".into()),
                (10.0, "10% (paper, ad hoc)".into()),
            ],
            log_y: true,
            ..Default::default()
        }
        .render(),
    )?;

    Ok(())
}

/// Eq 50 and the force statistics against the anisotropy ratio of a cubic material (eq 51, Figs
/// 8–9), on an `na` × `nm` hemisphere grid.
pub fn ar_sweep(o: &mut Output, quick: bool, (na, nm): (usize, usize)) -> Result<()> {
    let iron = Material::builtin("iron").expect("built-in").stiffness;
    let ars: Vec<f64> = if quick {
        vec![0.5, 1.0, 1.5, 2.41, 3.0]
    } else {
        vec![
            0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 2.41, 2.75, 3.0,
            3.5, 4.0,
        ]
    };
    let ar_egs = [0.0, 0.7];
    let ar_cases: Vec<(Stiffness, f64)> = ar_egs
        .iter()
        .flat_map(|eg| {
            let iron = &iron;
            ars.iter().map(move |ar| (cubic_of_ratio(iron, *ar), *eg))
        })
        .collect();
    let b = bar(ar_cases.len() as u64, "eq 50 against AR (Figs 8-9)");
    let ar_studies = studies(&ar_cases, (na, nm), &|| b.inc(1))?;
    b.finish_and_clear();
    let mut csv = String::from(
        "ar,e_g,law,mean_rel_error,max_rel_error,mean_force_n,min_force_n,max_force_n\n",
    );
    let mut ar_json = vec![];
    for (k, s) in ar_studies.iter().enumerate() {
        let (eg, ar) = (ar_egs[k / ars.len()], ars[k % ars.len()]);
        for (law, st) in [
            ("exact", s.exact),
            ("truncated", s.truncated),
            ("adhoc", s.adhoc),
        ] {
            csv.push_str(&format!(
                "{ar},{eg},{law},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                st.mean_rel_error, st.max_rel_error, st.mean_force, st.min_force, st.max_force
            ));
        }
        ar_json.push(json!({"ar": ar, "e_g": eg, "study": s}));
    }
    o.write("ar_sweep.csv", &csv)?;
    o.summary.insert("ar_sweep".into(), json!(ar_json));
    let ar_at = |ei: usize| &ar_studies[ei * ars.len()..(ei + 1) * ars.len()];
    o.write(
        "fig8.svg",
        &stats_plot(
            "Fig 8: force over all contact normals against AR (cubic, iron's C11, C12), e_g = 0",
            "anisotropy ratio AR = 2 C44 / (C11 − C12)",
            &ars,
            ar_at(0),
        ),
    )?;
    let ar_err: Vec<(String, Vec<f64>, Mark, &str)> = ar_egs
        .iter()
        .enumerate()
        .flat_map(|(ei, eg)| {
            let st = ar_at(ei);
            let mk = if ei == 0 {
                Mark::LinePoints
            } else {
                Mark::Dashed
            };
            [
                (
                    format!("truncated, e_g = {eg}"),
                    st.iter()
                        .map(|s| 100.0 * s.truncated.mean_rel_error)
                        .collect(),
                    mk,
                    LAW_COLOUR[1],
                ),
                (
                    format!("ad hoc, e_g = {eg}"),
                    st.iter().map(|s| 100.0 * s.adhoc.mean_rel_error).collect(),
                    mk,
                    LAW_COLOUR[2],
                ),
            ]
        })
        .collect();
    let iso = ars
        .iter()
        .position(|&r| r == 1.0)
        .expect("AR = 1 is in the sweep");
    let iso_err = ar_egs
        .iter()
        .enumerate()
        .map(|(ei, _)| {
            let s = ar_at(ei)[iso];
            s.truncated.mean_rel_error.max(s.adhoc.mean_rel_error)
        })
        .fold(0.0, f64::max);
    o.write(
        "fig9.svg",
        &Plot {
            title: "Fig 9: mean relative error of eq 50 against AR (log scale)".into(),
            x_label: "anisotropy ratio AR = 2 C44 / (C11 − C12)".into(),
            y_label: "mean relative error (%)".into(),
            series: ar_err
                .iter()
                .map(|(l, y, mk, c)| Series::new(l.clone(), &ars, y, *mk).colour(*c))
                .collect(),
            hlines: vec![(1.0, "1%".into()), (10.0, "10%".into())],
            log_y: true,
            y_min: Some(1e-4),
            notes: vec![format!(
                "AR = 1 (isotropic): largest error {iso_err:.1e} (%: {:.1e}), below the axis; iron is AR = 2.41",
                100.0 * iso_err
            )],
            ..Default::default()
        }
        .render(),
    )?;
    o.summary
        .insert("ar_isotropic_max_rel_error".into(), json!(iso_err));

    Ok(())
}

/// Mean (solid), min and max (dashed) force in mN of the three laws against `x` (Figs 6, 8).
fn stats_plot(title: &str, x_label: &str, x: &[f64], st: &[HemisphereStudy]) -> String {
    type Pick = fn(&HemisphereStudy) -> LawStats;
    let laws: [(&str, Pick); 3] = [
        ("exact", |s| s.exact),
        ("truncated", |s| s.truncated),
        ("ad hoc", |s| s.adhoc),
    ];
    let mut ys: Vec<(String, Vec<f64>, Mark, &str)> = vec![];
    for (k, (name, f)) in laws.iter().enumerate() {
        ys.push((
            format!("{name}: mean"),
            st.iter().map(|s| 1e3 * f(s).mean_force).collect(),
            Mark::LinePoints,
            LAW_COLOUR[k],
        ));
        ys.push((
            format!("{name}: min, max"),
            st.iter().map(|s| 1e3 * f(s).min_force).collect(),
            Mark::Dashed,
            LAW_COLOUR[k],
        ));
        ys.push((
            String::new(),
            st.iter().map(|s| 1e3 * f(s).max_force).collect(),
            Mark::Dashed,
            LAW_COLOUR[k],
        ));
    }
    Plot {
        title: title.into(),
        x_label: x_label.into(),
        y_label: "normal force F (mN)".into(),
        series: ys
            .iter()
            .map(|(l, y, mk, c)| Series::new(l.clone(), x, y, *mk).colour(*c))
            .collect(),
        ..Default::default()
    }
    .render()
}

#[cfg(test)]
mod tests {
    use super::*;
    use maps::{DELTA, M};

    /// At AR = 1 the cubic material is isotropic: E = (C11 − C12)(C11 + 2C12)/(C11 + C12),
    /// ν = C12/(C11 + C12), and every law is Hertz's with E* = E/(1 − ν²) (closed forms), for a
    /// circular and an elliptic gap; so eq 50's error vanishes.
    #[test]
    fn isotropic_ratio_gives_zero_error_and_the_hertz_force() {
        let iron = Material::builtin("iron").unwrap().stiffness;
        let iso = cubic_of_ratio(&iron, 1.0);
        let (c11, c12) = (iron.c(1, 1), iron.c(1, 2));
        let e = (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12);
        let nu = c12 / (c11 + c12);
        let e_star = e / (1.0 - nu * nu);
        let r = studies(&[(iso.clone(), 0.0), (iso, 0.7)], (12, 6), &|| {}).unwrap();
        for s in &r {
            assert!(s.truncated.mean_rel_error < 1e-9, "{:?}", s.truncated);
            assert!(s.adhoc.mean_rel_error < 1e-9, "{:?}", s.adhoc);
            assert!(s.truncated.max_rel_error < 1e-9 && s.adhoc.max_rel_error < 1e-9);
            // No dependence on the direction.
            assert!((s.exact.max_force - s.exact.min_force) < 1e-9 * s.exact.mean_force);
        }
        // Sphere on a flat, R = 1/(2M): F = (4/3) E* R^½ δ^{3/2}.
        let hertz = 4.0 / 3.0 * e_star * (0.5 / M).sqrt() * DELTA.powf(1.5);
        assert!((r[0].exact.mean_force / hertz - 1.0).abs() < 1e-9);
        // Away from AR = 1 the laws differ: the error is not identically zero.
        let r = studies(&[(cubic_of_ratio(&iron, 1.5), 0.0)], (12, 6), &|| {}).unwrap();
        assert!(r[0].adhoc.mean_rel_error > 1e-3);
        assert!(r[0].truncated.mean_rel_error > 1e-6);
    }

    #[test]
    fn iron_has_the_papers_anisotropy_ratio() {
        let iron = Material::builtin("iron").unwrap().stiffness;
        let ar = 2.0 * iron.c(4, 4) / (iron.c(1, 1) - iron.c(1, 2));
        assert!((ar - 2.41).abs() < 0.01, "{ar}");
        let back = cubic_of_ratio(&iron, ar);
        assert!((back.c(4, 4) / iron.c(4, 4) - 1.0).abs() < 1e-12);
    }
}
