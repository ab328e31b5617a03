//! Units and dimensions. A unit converts a written number to SI; a
//! quantity kind says which dimension a coefficient must have.
//!
//! Rule: a bare number is in the SI unit of its quantity (kg, m, s, N,
//! rad, …). A unit, when written, must have the quantity's dimension.
//! Angles are a dimension of their own here (so `thrust 0 .. 270 rad` is
//! an error), except for rates: `1/s`, `rad/s` and `deg/s` are all accepted
//! where a frequency or an angular rate is expected.
//!
//! Environment files add three units with dimensions of their own, so that
//! they cannot be mistaken for others: `Hz` (cycles per second: a sample
//! rate, never an angular rate — `omega 30 Hz` is an error, not 30 rad/s),
//! `sample`/`samples` (a count of controller periods) and `%` (dimensionless,
//! 1 % = 0.01).

/// Exponents of kg, m, s, rad, cycle (Hz = cycle/s), sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Dim(pub [i8; 6]);

const KG: Dim = Dim([1, 0, 0, 0, 0, 0]);
const M: Dim = Dim([0, 1, 0, 0, 0, 0]);
const S: Dim = Dim([0, 0, 1, 0, 0, 0]);
const RAD: Dim = Dim([0, 0, 0, 1, 0, 0]);
const NEWTON: Dim = Dim([1, 1, -2, 0, 0, 0]);
const HERTZ: Dim = Dim([0, 0, -1, 0, 1, 0]);
const SAMPLE: Dim = Dim([0, 0, 0, 0, 0, 1]);
const ONE: Dim = Dim([0; 6]);

impl Dim {
    fn pow(self, n: i8) -> Dim {
        Dim(self.0.map(|e| e * n))
    }
    fn mul(self, o: Dim) -> Dim {
        let mut d = self.0;
        for (e, f) in d.iter_mut().zip(o.0) {
            *e += f;
        }
        Dim(d)
    }
}

/// The unit atoms of the grammar: `(name, factor to SI, dimension)`.
const ATOMS: &[(&str, f64, Dim)] = &[
    ("kg", 1.0, KG),
    ("km", 1000.0, M),
    ("m", 1.0, M),
    ("s", 1.0, S),
    ("min", 60.0, S),
    ("h", 3600.0, S),
    ("N", 1.0, NEWTON),
    ("rad", 1.0, RAD),
    ("deg", std::f64::consts::PI / 180.0, RAD),
    ("Hz", 1.0, HERTZ),
    ("samples", 1.0, SAMPLE),
    ("sample", 1.0, SAMPLE),
    ("%", 0.01, ONE),
];

fn product(text: &str) -> Option<(f64, Dim)> {
    let mut factor = 1.0;
    let mut dim = Dim::default();
    for part in text.split(|c: char| c.is_whitespace() || c == '*' || c == '·') {
        if part.is_empty() {
            continue;
        }
        let (atom, power) = match part.char_indices().last() {
            Some((i, c)) if c.is_ascii_digit() => (&part[..i], c as i8 - b'0' as i8),
            _ => (part, 1),
        };
        let &(_, f, d) = ATOMS.iter().find(|(n, _, _)| *n == atom)?;
        factor *= f.powi(power as i32);
        dim = dim.mul(d.pow(power));
    }
    Some((factor, dim))
}

/// Factor to SI and dimension of a unit as written (`m/s2`, `kg m2`, `1/s`).
pub fn parse_unit(text: &str) -> Option<(f64, Dim)> {
    let (num, den) = match text.split_once('/') {
        Some((n, d)) => (n.trim(), Some(d.trim())),
        None => (text.trim(), None),
    };
    let (mut factor, mut dim) = if num == "1" {
        (1.0, Dim::default())
    } else {
        product(num)?
    };
    if let Some(d) = den {
        let (f, dd) = product(d)?;
        factor /= f;
        dim = dim.mul(dd.pow(-1));
    }
    Some((factor, dim))
}

/// What a number means physically, and so which units it accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Dimensionless,
    Mass,
    Acceleration,
    Inertia,
    Area,
    Length,
    Density,
    Speed,
    Angle,
    Force,
    /// 1/s, also written rad/s.
    Frequency,
    /// rad/s, also written 1/s or deg/s.
    AngularRate,
    /// A duration (s).
    Time,
    /// A relative size, 1 = 100 %: written `%` or bare.
    Fraction,
    /// A sampling rate (Hz), never written rad/s.
    SampleRate,
    /// A whole number of controller samples (`1 sample`).
    Samples,
    /// A thrust rate limit (N/s).
    ForceRate,
    /// 1/s², the integral gain of a surface.
    FrequencySquared,
    /// rad/s², also written 1/s²: the rate of an attitude surface.
    AngularAcceleration,
}

impl Kind {
    pub fn dim(self) -> Dim {
        match self {
            Kind::Dimensionless => Dim::default(),
            Kind::Mass => KG,
            Kind::Acceleration => Dim([0, 1, -2, 0, 0, 0]),
            Kind::Inertia => Dim([1, 2, 0, 0, 0, 0]),
            Kind::Area => Dim([0, 2, 0, 0, 0, 0]),
            Kind::Length => M,
            Kind::Density => Dim([1, -3, 0, 0, 0, 0]),
            Kind::Speed => Dim([0, 1, -1, 0, 0, 0]),
            Kind::Angle => RAD,
            Kind::Force => NEWTON,
            Kind::Frequency => Dim([0, 0, -1, 0, 0, 0]),
            Kind::AngularRate => Dim([0, 0, -1, 1, 0, 0]),
            Kind::Time => S,
            Kind::Fraction => ONE,
            Kind::SampleRate => HERTZ,
            Kind::Samples => SAMPLE,
            Kind::ForceRate => Dim([1, 1, -3, 0, 0, 0]),
            Kind::FrequencySquared => Dim([0, 0, -2, 0, 0, 0]),
            Kind::AngularAcceleration => Dim([0, 0, -2, 1, 0, 0]),
        }
    }

    /// "a mass (kg)" — for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Kind::Dimensionless => "dimensionless (write a bare number)",
            Kind::Mass => "a mass (kg)",
            Kind::Acceleration => "an acceleration (m/s2)",
            Kind::Inertia => "a moment of inertia (kg m2)",
            Kind::Area => "an area (m2)",
            Kind::Length => "a length (m)",
            Kind::Density => "a density (kg/m3)",
            Kind::Speed => "a speed (m/s)",
            Kind::Angle => "an angle (rad or deg)",
            Kind::Force => "a force (N)",
            Kind::Frequency => "a frequency (1/s or rad/s)",
            Kind::AngularRate => "an angular rate (rad/s)",
            Kind::Time => "a time (s)",
            Kind::Fraction => "a fraction (% or a bare number, 1 = 100 %)",
            Kind::SampleRate => "a sampling rate (Hz)",
            Kind::Samples => "a number of samples (sample)",
            Kind::ForceRate => "a force rate (N/s)",
            Kind::FrequencySquared => "a squared frequency (1/s2)",
            Kind::AngularAcceleration => "an angular acceleration (rad/s2)",
        }
    }

    /// Does a unit of dimension `d` fit this kind?
    pub fn accepts(self, d: Dim) -> bool {
        let want = self.dim();
        match self {
            Kind::Frequency | Kind::AngularRate | Kind::AngularAcceleration => {
                d.0[..3] == want.0[..3] && (d.0[3] == 0 || d.0[3] == 1) && d.0[4..] == [0, 0]
            }
            _ => d == want,
        }
    }
}

/// Name of a dimension for "found …" in messages.
pub fn describe_dim(d: Dim) -> String {
    for k in [
        Kind::Dimensionless,
        Kind::Mass,
        Kind::Acceleration,
        Kind::Inertia,
        Kind::Area,
        Kind::Length,
        Kind::Density,
        Kind::Speed,
        Kind::Angle,
        Kind::Force,
        Kind::Frequency,
        Kind::AngularRate,
        Kind::Time,
        Kind::SampleRate,
        Kind::Samples,
        Kind::ForceRate,
        Kind::FrequencySquared,
        Kind::AngularAcceleration,
    ] {
        if k.dim() == d {
            return match k {
                Kind::Dimensionless => "dimensionless".to_string(),
                _ => k.describe().to_string(),
            };
        }
    }
    let names = ["kg", "m", "s", "rad", "cycle", "sample"];
    let parts: Vec<String> =
        d.0.iter()
            .zip(names)
            .filter(|(e, _)| **e != 0)
            .map(|(e, n)| {
                if *e == 1 {
                    n.to_string()
                } else {
                    format!("{n}^{e}")
                }
            })
            .collect();
    parts.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert_eq!(parse_unit("kg m2"), Some((1.0, Kind::Inertia.dim())));
        assert_eq!(parse_unit("m/s2"), Some((1.0, Kind::Acceleration.dim())));
        assert_eq!(parse_unit("kg/m3"), Some((1.0, Kind::Density.dim())));
        let (f, d) = parse_unit("km/h").unwrap();
        assert!((f - 1.0 / 3.6).abs() < 1e-15);
        assert_eq!(d, Kind::Speed.dim());
        let (f, d) = parse_unit("deg").unwrap();
        assert_eq!(f, std::f64::consts::PI / 180.0);
        assert_eq!(d, Kind::Angle.dim());
        assert!(Kind::Frequency.accepts(parse_unit("rad/s").unwrap().1));
        assert!(Kind::Frequency.accepts(parse_unit("1/s").unwrap().1));
        assert!(!Kind::Force.accepts(parse_unit("rad").unwrap().1));
        assert_eq!(parse_unit("furlong"), None);
        assert_eq!(parse_unit("%"), Some((0.01, Kind::Fraction.dim())));
        assert!(Kind::SampleRate.accepts(parse_unit("Hz").unwrap().1));
        assert!(!Kind::Frequency.accepts(parse_unit("Hz").unwrap().1));
        assert!(!Kind::SampleRate.accepts(parse_unit("1/s").unwrap().1));
        assert!(Kind::Samples.accepts(parse_unit("sample").unwrap().1));
        assert!(Kind::ForceRate.accepts(parse_unit("N/s").unwrap().1));
        assert!(Kind::Time.accepts(parse_unit("min").unwrap().1));
    }
}
