//! Axis ranges and tick labels of every figure. Two linear range policies
//! exist because the two families of figures were drawn with them and their
//! files are kept as they are: the flight figures centre the data with a 4 %
//! margin and a minimum span (a flat line stays readable), the campaign
//! scatter pads each end by 5 %.
use std::ops::Range;

/// Smallest value drawn on a log axis (zero chattering is drawn there).
pub(crate) const LOG_FLOOR: f64 = 1e-4;

/// Smallest and largest finite value, if any.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo.is_finite().then_some((lo, hi))
}

/// Flight figures: range of the finite values, at least `min_span` wide,
/// with a 4 % margin each side; `(-1, 1)` without data.
pub(crate) fn centred_range(values: impl Iterator<Item = f64>, min_span: f64) -> (f64, f64) {
    let Some((lo, hi)) = extent(values) else {
        return (-1.0, 1.0);
    };
    let span = (hi - lo)
        .max(min_span)
        .max(1e-9 * (1.0 + lo.abs().max(hi.abs())));
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * span * 1.08;
    (mid - half, mid + half)
}

/// Campaign scatter: range of the finite values padded by 5 % each side;
/// `-1..1` without data.
pub(crate) fn padded_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let Some((lo, hi)) = extent(values) else {
        return -1.0..1.0;
    };
    let pad = ((hi - lo) * 0.05).max(1e-3 * (1.0 + lo.abs().max(hi.abs())));
    (lo - pad)..(hi + pad)
}

/// Log range over finite values (floored at [`LOG_FLOOR`]), padded; never empty.
pub(crate) fn log_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let Some((lo, hi)) = extent(values) else {
        return 0.01..10.0;
    };
    let (lo, hi) = (lo.max(LOG_FLOOR), hi.max(LOG_FLOOR));
    (lo / 1.5)..(hi * 1.5).max(lo * 10.0)
}

/// Tick labels of the flight figures: as many decimals as the tick spacing
/// needs, no "-0".
pub fn tick_label(v: f64, span: f64) -> String {
    let step = nice_step(span / 6.0);
    // The decimals the spacing needs, or more when the tick itself needs
    // them (plotters may space ticks finer than the estimate).
    let tol = 1e-5 * span.abs().max(f64::MIN_POSITIVE);
    let own = (0..9)
        .find(|&d| {
            let p = 10f64.powi(d);
            ((v * p).round() / p - v).abs() < tol
        })
        .unwrap_or(9) as usize;
    let decimals = ((-step.log10().floor()).max(0.0) as usize).max(own);
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // -0, -0.00 → 0, 0.00
        return s.trim_start_matches('-').to_string();
    }
    s
}

/// Tick labels of the campaign figures: at most 3 decimals, no trailing
/// zeros (log axes give values like 0.30000000000000004).
pub(crate) fn short_tick(v: &f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.is_empty() || t == "-" {
        "0".into()
    } else {
        t.to_string()
    }
}

/// 1, 2 or 5 × 10^k at or above `x`.
fn nice_step(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_clean() {
        assert_eq!(tick_label(-0.000001, 1.0), "0.0");
        assert_eq!(tick_label(150.0, 400.0), "150");
        assert_eq!(tick_label(-0.2, 1.0), "-0.2");
        assert_eq!(tick_label(0.005, 0.04), "0.005");
        assert_eq!(short_tick(&0.30000000000000004), "0.3");
        assert_eq!(short_tick(&2.5), "2.5");
    }

    #[test]
    fn ranges_without_data_are_not_empty() {
        assert_eq!(centred_range(std::iter::empty(), 1.0), (-1.0, 1.0));
        assert_eq!(padded_range([f64::NAN].into_iter()), -1.0..1.0);
        assert_eq!(log_range(std::iter::empty()), 0.01..10.0);
        assert_eq!(
            log_range([0.0].into_iter()),
            LOG_FLOOR / 1.5..LOG_FLOOR * 10.0
        );
    }
}
