//! The scenario disturbance of docs/scenarios.md: a seeded, piecewise-constant
//! random acceleration in NED for 10 ≤ t < 20 s, redrawn every 500 steps.

/// Default seed of `--disturbance`.
pub const DEFAULT_SEED: u64 = 7;
/// First step (t = 10 s at 1 kHz), last step + 1 (t = 20 s), redraw period.
const FIRST: usize = 10_000;
const END: usize = 20_000;
const PERIOD: usize = 500;

/// SplitMix64 (Steele, Lea, Flood 2014).
#[derive(Clone, Copy, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): `(x >> 11) · 2⁻⁵³`.
    pub fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The 20 draws of (north, east, down) acceleration [m/s²], each in [−1, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    pub seed: u64,
    levels: Vec<[f64; 3]>,
}

impl Disturbance {
    pub fn new(seed: u64) -> Disturbance {
        let mut rng = SplitMix64(seed);
        let levels = (0..(END - FIRST) / PERIOD)
            .map(|_| [0; 3].map(|_| 2.0 * rng.next_unit() - 1.0))
            .collect();
        Disturbance { seed, levels }
    }

    /// Acceleration (NED) over 1 kHz step `k`, i.e. on [k·1 ms, (k+1)·1 ms).
    pub fn at_step(&self, k: usize) -> [f64; 3] {
        if (FIRST..END).contains(&k) {
            self.levels[(k - FIRST) / PERIOD]
        } else {
            [0.0; 3]
        }
    }

    /// Acceleration at time `t` [s] (rounded to the 1 kHz step grid).
    pub fn at_time(&self, t: f64) -> [f64; 3] {
        let k = (t * 1000.0).round();
        if k >= 0.0 && k < END as f64 {
            self.at_step(k as usize)
        } else {
            [0.0; 3]
        }
    }

    pub fn levels(&self) -> &[[f64; 3]] {
        &self.levels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference output of SplitMix64 seeded with 0 (the published test vector).
    #[test]
    fn splitmix_known_values() {
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn deterministic_bounded_and_piecewise_constant() {
        let (a, b) = (Disturbance::new(7), Disturbance::new(7));
        assert_eq!(a, b);
        assert_ne!(a, Disturbance::new(8));
        assert_eq!(a.levels().len(), 20);
        assert!(a
            .levels()
            .iter()
            .flatten()
            .all(|v| (-1.0..=1.0).contains(v)));
        assert_eq!(a.at_step(9_999), [0.0; 3]);
        assert_eq!(a.at_step(20_000), [0.0; 3]);
        assert_eq!(a.at_step(10_000), a.levels()[0]);
        assert_eq!(a.at_step(10_499), a.levels()[0]);
        assert_eq!(a.at_step(10_500), a.levels()[1]);
        assert_eq!(a.at_step(19_999), a.levels()[19]);
        assert_eq!(a.at_time(10.5), a.levels()[1]);
        // The first draw is the first three SplitMix64 outputs, in order N, E, D.
        let mut r = SplitMix64(7);
        let first = [0; 3].map(|_| 2.0 * ((r.next_u64() >> 11) as f64 / 9007199254740992.0) - 1.0);
        assert_eq!(a.levels()[0], first);
    }
}
