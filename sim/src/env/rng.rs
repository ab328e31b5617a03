//! Random streams of the environment: one SplitMix64 stream per component of
//! a flight, and Gaussian variates by the Box–Muller transform.
//!
//! A flight's streams are derived from `(seed, flight index, component)` by
//! hashing with the SplitMix64 output function, so each component (plant
//! perturbation, wind, turbulence, noise, bias, drift, gusts) draws from its own
//! sequence: switching one model on or off never shifts what another draws.
use crate::disturbance::SplitMix64;

/// The components that draw random numbers, each with its own stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    Perturbation,
    Wind,
    Turbulence,
    Noise,
    Bias,
    Drift,
}

impl Stream {
    fn tag(self) -> u64 {
        match self {
            Stream::Perturbation => 0x7065_7274_7572_6221,
            Stream::Wind => 0x7769_6e64_2121_2121,
            Stream::Turbulence => 0x7475_7262_756c_656e,
            Stream::Noise => 0x6e6f_6973_6521_2121,
            Stream::Bias => 0x6269_6173_2121_2121,
            Stream::Drift => 0x6472_6966_7421_2121,
        }
    }
}

/// One SplitMix64 output for state `x` (a good 64-bit mixing function).
fn mix(x: u64) -> u64 {
    SplitMix64(x).next_u64()
}

/// The seed of `stream` for flight `index` of a campaign seeded with `seed`.
pub fn stream_seed(seed: u64, index: u64, stream: Stream) -> u64 {
    mix(mix(seed ^ mix(index)) ^ stream.tag())
}

/// Uniform and Gaussian variates from one SplitMix64 stream.
#[derive(Clone, Debug)]
pub struct Rng {
    raw: SplitMix64,
    spare: Option<f64>,
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng {
            raw: SplitMix64(seed),
            spare: None,
        }
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.raw.next_unit()
    }

    /// Uniform in `[lo, hi]` (`lo` when `lo == hi`, without consuming less).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = self.unit();
        if lo == hi {
            lo
        } else {
            lo + (hi - lo) * u
        }
    }

    /// Standard normal by Box–Muller: with `u1 ∈ (0, 1]`, `u2 ∈ [0, 1)`,
    /// `r = √(−2 ln u1)`, the pair `(r cos 2πu2, r sin 2πu2)` is two
    /// independent N(0, 1) variates; the second is kept for the next call.
    pub fn gauss(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - self.unit();
        let u2 = self.unit();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_are_reproducible() {
        let a = stream_seed(1, 0, Stream::Noise);
        assert_eq!(a, stream_seed(1, 0, Stream::Noise));
        assert_ne!(a, stream_seed(1, 0, Stream::Turbulence));
        assert_ne!(a, stream_seed(1, 1, Stream::Noise));
        assert_ne!(a, stream_seed(2, 0, Stream::Noise));
    }

    #[test]
    fn gaussian_moments() {
        let mut r = Rng::new(42);
        let n = 200_000;
        let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.gauss();
            s1 += z;
            s2 += z * z;
            s4 += z * z * z * z;
        }
        let n = n as f64;
        assert!((s1 / n).abs() < 0.01, "{}", s1 / n);
        assert!((s2 / n - 1.0).abs() < 0.01, "{}", s2 / n);
        assert!((s4 / n - 3.0).abs() < 0.06, "{}", s4 / n);
    }
}
