//! Axis ranges and tick marks.

/// A number written compactly for a tick label.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.2e}");
        // 1.00e-5 → 1e-5, 2.50e3 → 2.5e3
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    }
}

/// Ticks at 1, 2 or 5 × 10^k covering [lo, hi] (about `target` of them).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Axis range and ticks (in plotted, i.e. possibly log10, coordinates).
pub(crate) fn axis(
    values: impl Iterator<Item = f64>,
    log: bool,
    from_zero: bool,
    floor: Option<f64>,
) -> (f64, f64, Vec<(f64, String)>) {
    let vs: Vec<f64> = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .map(|v| if log { v.log10() } else { v })
        .collect();
    let (mut lo, mut hi) = vs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if from_zero && !log {
        lo = lo.min(0.0);
    }
    if let Some(f) = floor.filter(|f| !log || *f > 0.0) {
        let f = if log { f.log10() } else { f };
        lo = lo.max(f);
        hi = hi.max(lo);
    }
    if log {
        lo = lo.max(hi - 14.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1e-300) || hi == lo {
        let d = if log { 0.5 } else { 0.5 * hi.abs().max(1e-300) };
        lo -= d;
        hi += d;
    }
    if log {
        if hi - lo >= 1.5 {
            (lo, hi) = (lo.floor(), hi.ceil());
            let step = ((hi - lo) / 8.0).ceil().max(1.0) as usize;
            let ticks = (lo as i64..=hi as i64)
                .step_by(step)
                .map(|t| (t as f64, format!("1e{t}")))
                .collect();
            return (lo, hi, ticks);
        }
        let ticks = nice_ticks(10f64.powf(lo), 10f64.powf(hi), 5)
            .into_iter()
            .filter(|t| *t > 0.0)
            .map(|t| (t.log10(), tick_label(t)))
            .collect();
        return (lo, hi, ticks);
    }
    let pad = 0.04 * (hi - lo);
    if !(from_zero && lo == 0.0) {
        lo -= pad;
    }
    hi += pad;
    let ticks = nice_ticks(lo, hi, 6)
        .into_iter()
        .map(|t| (t, tick_label(t)))
        .collect();
    (lo, hi, ticks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = nice_ticks(3.7, 9.2, 6);
        assert_eq!(t, vec![4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(2.5e-5), "2.5e-5");
        assert_eq!(tick_label(120.0), "120");
    }
}
