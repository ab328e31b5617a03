//! Sensor models: what the controller receives instead of the true state.
//!
//! Each state group (position, velocity, attitude, body rates, airspeed,
//! air angles α/β) gets, per component and per controller sample `j`:
//!
//! ```text
//! measured = true + b + d_j + σ n_j        n_j ~ N(0, 1), white
//! ```
//!
//! - `b`: a constant bias, drawn once per flight uniformly from `[lo, hi]`
//!   (a fixed bias is `lo = hi`);
//! - `d_j` (position only, optional): first-order Gauss–Markov drift, the
//!   usual model of GPS error (e.g. Rankin, "GPS and differential GPS: an
//!   error model for sensor simulation", PLANS 1994), discretised exactly at
//!   the controller period `T`:
//!   `d_{j+1} = e^(−T/τ) d_j + σ_d √(1 − e^(−2T/τ)) m_j`, `d_0 ~ N(0, σ_d²)`,
//!   so `d` is stationary with standard deviation `σ_d` and correlation time τ.
//!
//! A group with σ = 0, no bias and no drift passes its true values through
//! untouched (bit for bit). Units: position m, velocity m/s (the body-axis
//! ground velocity u, v, w), attitude rad, rates rad/s, airspeed m/s, air
//! angles rad.
use fsmc_runtime::State;

use super::rng::Rng;

/// Noise and bias of one group of measured quantities.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorGroup {
    /// White noise standard deviation σ (the group's unit).
    pub noise: f64,
    /// Range `[lo, hi]` the constant bias of each component is drawn from.
    pub bias: [f64; 2],
}

impl SensorGroup {
    pub const PERFECT: SensorGroup = SensorGroup {
        noise: 0.0,
        bias: [0.0, 0.0],
    };

    /// White noise σ, no bias.
    pub const fn noise(sigma: f64) -> SensorGroup {
        SensorGroup {
            noise: sigma,
            bias: [0.0, 0.0],
        }
    }

    pub fn is_perfect(&self) -> bool {
        self.noise == 0.0 && self.bias == [0.0, 0.0]
    }
}

/// First-order Gauss–Markov drift.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GaussMarkov {
    /// Stationary standard deviation σ_d.
    pub sigma: f64,
    /// Correlation time τ [s] (> 0).
    pub tau: f64,
}

/// All sensors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sensors {
    /// pn, pe, pd [m].
    pub position: SensorGroup,
    /// u, v, w [m/s].
    pub velocity: SensorGroup,
    /// φ, θ, ψ [rad].
    pub attitude: SensorGroup,
    /// p, q, r [rad/s].
    pub rates: SensorGroup,
    /// Va [m/s].
    pub airspeed: SensorGroup,
    /// α, β [rad].
    pub air_angles: SensorGroup,
    /// Optional GPS-like drift on the position [m].
    pub position_drift: Option<GaussMarkov>,
}

impl Sensors {
    pub const PERFECT: Sensors = Sensors {
        position: SensorGroup::PERFECT,
        velocity: SensorGroup::PERFECT,
        attitude: SensorGroup::PERFECT,
        rates: SensorGroup::PERFECT,
        airspeed: SensorGroup::PERFECT,
        air_angles: SensorGroup::PERFECT,
        position_drift: None,
    };

    pub fn is_perfect(&self) -> bool {
        self.groups().iter().all(|g| g.is_perfect()) && self.position_drift.is_none()
    }

    /// Groups in [`SensorBiases`] order.
    pub fn groups(&self) -> [&SensorGroup; 6] {
        [
            &self.position,
            &self.velocity,
            &self.attitude,
            &self.rates,
            &self.airspeed,
            &self.air_angles,
        ]
    }

    /// Draws each component's constant bias.
    pub fn draw_biases(&self, rng: &mut Rng) -> SensorBiases {
        let mut v = |g: &SensorGroup| rng.uniform(g.bias[0], g.bias[1]);
        SensorBiases {
            position: [0; 3].map(|_| v(&self.position)),
            velocity: [0; 3].map(|_| v(&self.velocity)),
            attitude: [0; 3].map(|_| v(&self.attitude)),
            rates: [0; 3].map(|_| v(&self.rates)),
            airspeed: v(&self.airspeed),
            air_angles: [0; 2].map(|_| v(&self.air_angles)),
        }
    }
}

/// One flight's constant sensor biases (units of each group).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorBiases {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude: [f64; 3],
    pub rates: [f64; 3],
    pub airspeed: f64,
    /// α, β.
    pub air_angles: [f64; 2],
}

/// The running sensor state of one flight.
#[derive(Clone, Debug)]
pub struct SensorState {
    sensors: Sensors,
    biases: SensorBiases,
    noise: Rng,
    drift_rng: Rng,
    drift: [f64; 3],
    /// e^(−T/τ) and σ_d √(1 − e^(−2T/τ)).
    drift_a: f64,
    drift_b: f64,
    perfect: bool,
}

impl SensorState {
    /// Sensors sampled every `period` seconds, with the draw's biases and
    /// streams.
    pub fn new(
        sensors: &Sensors,
        biases: SensorBiases,
        noise_seed: u64,
        drift_seed: u64,
        period: f64,
    ) -> SensorState {
        let mut drift_rng = Rng::new(drift_seed);
        let (mut drift, mut a, mut b) = ([0.0; 3], 0.0, 0.0);
        if let Some(gm) = sensors.position_drift {
            a = (-period / gm.tau).exp();
            b = gm.sigma * (-(-2.0 * period / gm.tau).exp_m1()).sqrt();
            drift = [0; 3].map(|_| gm.sigma * drift_rng.gauss());
        }
        SensorState {
            sensors: *sensors,
            biases,
            noise: Rng::new(noise_seed),
            drift_rng,
            drift,
            drift_a: a,
            drift_b: b,
            perfect: sensors.is_perfect(),
        }
    }

    /// The current position drift [m].
    pub fn drift(&self) -> [f64; 3] {
        self.drift
    }

    /// One controller sample: the measurement of the true `s`.
    pub fn measure(&mut self, s: &State) -> State {
        if self.perfect {
            return *s;
        }
        let mut m = *s;
        let (sn, b) = (self.sensors, self.biases);
        let noise = &mut self.noise;
        let mut apply = |g: &SensorGroup, v: &mut [&mut f64], bias: &[f64], extra: &[f64]| {
            if g.is_perfect() && extra.iter().all(|e| *e == 0.0) {
                return;
            }
            for (i, x) in v.iter_mut().enumerate() {
                let n = if g.noise > 0.0 {
                    g.noise * noise.gauss()
                } else {
                    0.0
                };
                **x += bias[i] + extra.get(i).copied().unwrap_or(0.0) + n;
            }
        };
        let drift = self.drift;
        apply(
            &sn.position,
            &mut [&mut m.pn, &mut m.pe, &mut m.pd],
            &b.position,
            &drift,
        );
        apply(
            &sn.velocity,
            &mut [&mut m.u, &mut m.v, &mut m.w],
            &b.velocity,
            &[],
        );
        apply(
            &sn.attitude,
            &mut [&mut m.phi, &mut m.theta, &mut m.psi],
            &b.attitude,
            &[],
        );
        apply(
            &sn.rates,
            &mut [&mut m.p, &mut m.q, &mut m.r],
            &b.rates,
            &[],
        );
        apply(&sn.airspeed, &mut [&mut m.va], &[b.airspeed], &[]);
        apply(
            &sn.air_angles,
            &mut [&mut m.alpha, &mut m.beta],
            &b.air_angles,
            &[],
        );
        if self.sensors.position_drift.is_some() {
            for d in &mut self.drift {
                *d = self.drift_a * *d + self.drift_b * self.drift_rng.gauss();
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> State {
        State::from_array(
            [1.0, 2.0, -3.0, 20.0, 0.0, 1.0, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0],
            20.0,
            0.05,
            0.0,
        )
    }

    #[test]
    fn perfect_sensors_pass_through() {
        let mut s = SensorState::new(&Sensors::PERFECT, SensorBiases::default(), 1, 2, 0.001);
        assert_eq!(s.measure(&state()), state());
    }

    /// Measured σ and bias of the noise: 20 000 samples, σ within 3 %.
    #[test]
    fn noise_sigma_and_bias_measured() {
        let mut sn = Sensors::PERFECT;
        sn.position = SensorGroup {
            noise: 0.5,
            bias: [0.2, 0.2],
        };
        sn.rates = SensorGroup::noise(1f64.to_radians());
        let b = sn.draw_biases(&mut Rng::new(3));
        assert_eq!(b.position, [0.2; 3]);
        let mut s = SensorState::new(&sn, b, 11, 12, 0.005);
        let truth = state();
        let n = 20_000;
        let (mut m1, mut m2, mut q2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let m = s.measure(&truth);
            let e = m.pe - truth.pe;
            m1 += e;
            m2 += e * e;
            q2 += (m.q - truth.q).powi(2);
            // Untouched groups stay exact.
            assert_eq!((m.u, m.va, m.phi), (truth.u, truth.va, truth.phi));
        }
        let n = n as f64;
        let mean = m1 / n;
        let sd = (m2 / n - mean * mean).sqrt();
        assert!((mean - 0.2).abs() < 0.015, "{mean}");
        assert!((sd - 0.5).abs() < 0.015, "{sd}");
        let sq = (q2 / n).sqrt();
        assert!((sq / 1f64.to_radians() - 1.0).abs() < 0.03, "{sq}");
    }

    /// Gauss–Markov drift: stationary σ and lag-τ autocorrelation e^(−1).
    #[test]
    fn position_drift_is_gauss_markov() {
        let mut sn = Sensors::PERFECT;
        sn.position_drift = Some(GaussMarkov {
            sigma: 2.0,
            tau: 1.0,
        });
        let period = 0.01;
        let mut s = SensorState::new(&sn, SensorBiases::default(), 1, 5, period);
        let truth = state();
        let n = 400_000; // 4000 s = 4000 τ
        let lag = 100; // τ
        let mut hist = Vec::with_capacity(n);
        for _ in 0..n {
            hist.push(s.measure(&truth).pn - truth.pn);
        }
        let var = hist.iter().map(|d| d * d).sum::<f64>() / n as f64;
        let cov = hist.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (n - lag) as f64;
        assert!((var.sqrt() - 2.0).abs() < 0.1, "{}", var.sqrt());
        assert!((cov / var - (-1f64).exp()).abs() < 0.06, "{}", cov / var);
    }
}
