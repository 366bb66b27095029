//! The DEM studies' write-ups: the tables, CSV files and figures of [`super::dem_speed`] (the
//! pyramid's speed against accuracy) and [`super::blowup`] (the time step at which energy
//! conservation fails). The runs themselves stay in those two modules, which change with
//! dem-core's API; what is drawn and reported from them is here.

use anyhow::Result;
use contact_table::Law;
use serde_json::json;
use svg_plot::{Mark, Plot, Series};

use super::{bar, blowup, dem_speed, Output};

/// DEM speed against accuracy: particle-steps per second of the settling zirconia pyramid against
/// the error of its floor reactions, per table grid and interpolation, against a cube-cubic-256
/// reference (`--quick`: a 91-sphere pyramid, four grids, reference cube cubic 128):
/// `dem_speed_accuracy.svg`/`.csv`.
pub fn write_dem_speed(o: &mut Output, quick: bool) -> Result<()> {
    let (grids, _) = dem_speed::grids(quick);
    let b = bar(2 * grids.len() as u64 + 2, "DEM speed-accuracy (pyramid)");
    let (runs, reference) = dem_speed::run(quick, &|msg| {
        b.set_message(msg.to_string());
        b.inc(1);
    })?;
    b.finish_and_clear();
    o.report.push_str(&format!(
        "\n## DEM speed against accuracy (zirconia pyramid (b), {} spheres)\n\nReference: {} ({} steps, its table within {:.1e} of the direct truncated law). Error: floor reaction under each base sphere against the reference run.\n\n| table | nodes | table max rel. error | steps | particle-steps/s | floor reactions mean rel. error | max rel. error |\n|---|---|---|---|---|---|---|\n",
        reference.particles, reference.table, reference.steps, reference.table_max_rel_error
    ));
    let mut csv = String::from("table,nodes,table_max_rel_error,table_mean_rel_error,steps,particles,seconds,particle_steps_per_s,mean_rel_error,max_rel_error\n");
    for r in runs.iter().chain(std::iter::once(&reference)) {
        csv.push_str(&format!(
            "{},{},{:.3e},{:.3e},{},{},{:.3},{:.4e},{:.3e},{:.3e}\n",
            r.table,
            r.nodes,
            r.table_max_rel_error,
            r.table_mean_rel_error,
            r.steps,
            r.particles,
            r.seconds,
            r.particle_steps_per_s,
            r.mean_rel_error,
            r.max_rel_error
        ));
        o.report.push_str(&format!(
            "| {}{} | {} | {:.1e} | {} | {:.3e} | {:.1e} | {:.1e} |\n",
            r.table,
            if std::ptr::eq(r, &reference) {
                " (reference)"
            } else {
                ""
            },
            r.nodes,
            r.table_max_rel_error,
            r.steps,
            r.particle_steps_per_s,
            r.mean_rel_error,
            r.max_rel_error
        ));
    }
    o.write("dem_speed_accuracy.csv", &csv)?;
    o.write("dem_speed_accuracy.svg", &dem_plot(&runs, &reference))?;
    o.summary.insert(
        "dem_speed_accuracy".into(),
        json!({"reference": reference, "runs": runs}),
    );
    Ok(())
}

/// The energy error of a damping-free chain against time for time steps in multiples of the
/// engine's estimate, and the largest error against the multiple: `blowup_energy.svg`,
/// `blowup_scaling.svg`, `blowup.csv`.
pub fn write_blowup(o: &mut Output, quick: bool) -> Result<()> {
    let table = blowup::zirconia_table()?;
    let shown = [0.5, 0.9, 1.0, 1.2, 2.0, 3.0, 4.0, 5.0, 8.0];
    let scan: Vec<f64> = if quick {
        vec![0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
    } else {
        vec![
            0.125, 0.25, 0.5, 0.75, 0.9, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 8.0,
        ]
    };
    let mut multiples: Vec<f64> = scan.iter().chain(&shown).cloned().collect();
    multiples.sort_by(f64::total_cmp);
    multiples.dedup();
    let duration = if quick { 0.005 } else { 0.02 };
    let b = bar(multiples.len() as u64, "time-step blow-up");
    let blow: Vec<blowup::BlowUpRun> = multiples
        .iter()
        .map(|&m| {
            let r = blowup::run(table.clone(), m, duration, 200);
            b.inc(1);
            r
        })
        .collect::<Result<_>>()?;
    b.finish_and_clear();
    let dt_est = blow[0].dt / blow[0].multiple;
    let first_stop = blow
        .iter()
        .find(|r| r.stopped.is_some())
        .map(|r| r.multiple);
    let last_conserved = |tol: f64| {
        blow.iter()
            .take_while(|r| r.max_abs_energy_error < tol)
            .last()
            .map(|r| r.multiple)
    };
    let mut csv = String::from("multiple,dt_s,time_s,energy_rel_error\n");
    for r in &blow {
        for (t, e) in &r.series {
            csv.push_str(&format!("{},{:.6e},{t:.6e},{e:.6e}\n", r.multiple, r.dt));
        }
    }
    o.write("blowup.csv", &csv)?;
    let shown_runs: Vec<&blowup::BlowUpRun> = blow
        .iter()
        .filter(|r| shown.contains(&r.multiple))
        .collect();
    o.write("blowup_energy.svg", &blowup_plot(&shown_runs, dt_est))?;
    o.write("blowup_scaling.svg", &blowup_scaling_plot(&blow, dt_est))?;
    o.report.push_str(&format!(
        "\n## Time-step blow-up (chain of {} zirconia spheres between rigid walls, γ_n = 0, no gravity, {duration} s)\n\nThe engine's estimate dt_est = {dt_est:.3e} s (`World::stable_time_step`, 1/5 of 2/ω at its reference overlap). Energy error E(t)/E(0) − 1, velocities synchronised to the positions.\n\n| dt / dt_est | dt (s) | steps | max abs. energy error | final energy error | stopped |\n|---|---|---|---|---|---|\n",
        blowup::N_SPHERES
    ));
    for r in &blow {
        o.report.push_str(&format!(
            "| {} | {:.3e} | {} | {:.2e} | {:.2e} | {} |\n",
            r.multiple,
            r.dt,
            r.steps,
            r.max_abs_energy_error,
            r.final_energy_error,
            r.stopped.as_deref().unwrap_or("")
        ));
    }
    let fmt = |v: Option<f64>| v.map_or("none".to_string(), |m| format!("{m}"));
    o.report.push_str(&format!(
        "\nLargest multiple conserving energy to 1e-3: {}; to 1e-2: {}; first multiple at which the run diverges and the engine stops it: {}.\n",
        fmt(last_conserved(1e-3)),
        fmt(last_conserved(1e-2)),
        fmt(first_stop)
    ));
    o.summary.insert(
        "blowup".into(),
        json!({"dt_est_s": dt_est, "duration_s": duration, "runs": blow,
               "largest_multiple_within_1e-3": last_conserved(1e-3),
               "largest_multiple_within_1e-2": last_conserved(1e-2),
               "first_diverging_multiple": first_stop}),
    );
    Ok(())
}

/// Particle-steps per second against the floor-reaction error of the pyramid.
fn dem_plot(runs: &[dem_speed::DemRun], reference: &dem_speed::DemRun) -> String {
    let x: Vec<f64> = runs.iter().map(|r| r.mean_rel_error).collect();
    let xm: Vec<f64> = runs.iter().map(|r| r.max_rel_error).collect();
    let xt: Vec<f64> = runs.iter().map(|r| r.table_max_rel_error).collect();
    let y: Vec<f64> = runs.iter().map(|r| r.particle_steps_per_s).collect();
    let mut s =
        Series::new("floor reactions: mean rel. error", &x, &y, Mark::Points).colour("#1f77b4");
    s.point_labels = runs
        .iter()
        .map(|r| {
            if r.table == dem_speed::grid_name(Law::Truncated.default_grid()) {
                format!("{} (default)", r.table)
            } else {
                r.table.clone()
            }
        })
        .collect();
    Plot {
        title: format!(
            "DEM speed against accuracy: zirconia pyramid (b), {} spheres",
            reference.particles
        ),
        x_label: "relative error against the reference run".into(),
        y_label: "particle-steps per second".into(),
        series: vec![
            s,
            Series::new("floor reactions: max rel. error", &xm, &y, Mark::Points).colour("#ff7f0e"),
            Series::new("table vs direct truncated law: max", &xt, &y, Mark::Points)
                .colour("#aaaaaa"),
        ],
        log_x: true,
        notes: vec![format!(
            "Reference: {} ({:.3e} particle-steps/s). Wall clock on a shared 2-core machine.",
            reference.table, reference.particle_steps_per_s
        )],
        ..Default::default()
    }
    .render()
}

fn blowup_plot(runs: &[&blowup::BlowUpRun], dt_est: f64) -> String {
    let data: Vec<(String, Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            (
                format!(
                    "dt = {} dt_est{}",
                    r.multiple,
                    if r.stopped.is_some() {
                        " (stopped)"
                    } else {
                        ""
                    }
                ),
                r.series.iter().map(|p| 1e3 * p.0).collect(),
                r.series
                    .iter()
                    .scan(0.0_f64, |m, p| {
                        *m = m.max(p.1.abs());
                        Some(*m)
                    })
                    .collect(),
            )
        })
        .collect();
    Plot {
        title: "Energy error against time, damping-free chain, dt in multiples of the engine's estimate".into(),
        x_label: "time (ms)".into(),
        y_label: "largest |E/E(0) − 1| up to t".into(),
        series: data
            .iter()
            .map(|(l, x, y)| Series::new(l.clone(), x, y, Mark::Line))
            .collect(),
        hlines: vec![(1e-3, "1e-3".into()), (1e-2, "1e-2".into())],
        log_y: true,
        y_min: Some(1e-8),
        notes: vec![format!(
            "dt_est = {dt_est:.3e} s = 1/5 of 2/ω at the engine's reference overlap; a stopped run diverged (overlap > 20% of the radius)."
        )],
        ..Default::default()
    }
    .render()
}

fn blowup_scaling_plot(runs: &[blowup::BlowUpRun], dt_est: f64) -> String {
    let (ok, bad): (Vec<_>, Vec<_>) = runs.iter().partition(|r| r.stopped.is_none());
    let x: Vec<f64> = ok.iter().map(|r| r.multiple).collect();
    let y: Vec<f64> = ok.iter().map(|r| r.max_abs_energy_error).collect();
    let xb: Vec<f64> = bad.iter().map(|r| r.multiple).collect();
    let yb: Vec<f64> = bad.iter().map(|_| 10.0).collect();
    // Second order: the error of the synchronised read-out goes as dt².
    let x2: Vec<f64> = vec![x.first().copied().unwrap_or(0.1), 2.0];
    let y2: Vec<f64> = x2.iter().map(|m| y[0] * (m / x2[0]).powi(2)).collect();
    Plot {
        title: "Largest energy error over the run against dt / dt_est".into(),
        x_label: format!("dt / dt_est (dt_est = {dt_est:.3e} s)"),
        y_label: "max |E(t)/E(0) − 1|".into(),
        series: vec![
            Series::new("completed runs", &x, &y, Mark::LinePoints),
            Series::new(
                "diverged, stopped by the engine (drawn at 10)",
                &xb,
                &yb,
                Mark::Points,
            )
            .colour("#d62728"),
            Series::new("∝ dt² (from the smallest step)", &x2, &y2, Mark::Dashed).colour("#999999"),
        ],
        hlines: vec![(1e-3, "1e-3".into()), (1e-2, "1e-2".into())],
        log_x: true,
        log_y: true,
        ..Default::default()
    }
    .render()
}
