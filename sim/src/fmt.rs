//! Numbers in messages: readable, never hundreds of digits.

/// `v` to at most `sig` significant digits: plain decimal notation for
/// magnitudes in [1e-3, 1e6), scientific (`1.5e308`) otherwise; trailing
/// zeros dropped, no `-0`. Non-finite values print as `inf`, `-inf`, `NaN`.
pub fn num_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let sig = sig.max(1);
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{:.*e}", sig - 1, v);
        // 1.500e308 → 1.5e308
        return match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
            None => s,
        };
    }
    let digits_before = a.log10().floor() as i64 + 1;
    let decimals = (sig as i64 - digits_before).max(0) as usize;
    let s = trim_zeros(&format!("{v:.decimals$}"));
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// [`num_sig`] with 4 significant digits, the default for messages.
pub fn num(v: f64) -> String {
    num_sig(v, 4)
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readable() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-1.23456e12), "-1.235e12");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(16.8512), "16.85");
        assert_eq!(num(0.000_123_4), "1.234e-4");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-0.00001), "-1e-5");
        assert_eq!(num(270.0), "270");
        assert_eq!(num(999_999.0), "999999");
        assert_eq!(num(f64::NAN), "NaN");
        assert!(num(f64::MAX).len() < 12);
        assert_eq!(num_sig(1.23456, 2), "1.2");
    }
}
