//! The world a flight happens in: the constants, presets and bounds that the
//! language's checker (`environment NAME { … }` files) and the simulator's
//! flight loop share, so a checked environment is one the simulator accepts
//! (dsl/README.md § Environment files, docs/environment.md).

use core::f64::consts::PI;

/// The plant's integration rate (docs/scenarios.md: RK4 at 1 kHz); a
/// controller rate must divide it.
pub const PLANT_RATE_HZ: u32 = 1000;

/// Default tracking threshold: a completed flight tracks when its RMS
/// tracking error is at most this [m] (issue 8).
pub const TRACKING_THRESHOLD: f64 = 2.0;

/// Slowest controller rate [Hz].
pub const MIN_CONTROLLER_RATE_HZ: f64 = 1.0;

/// Longest controller delay [samples]: the flight loop delays by at most one.
pub const MAX_DELAY_SAMPLES: u32 = 1;

/// Dryden turbulence intensities and scale lengths (MIL-F-8785C, low
/// altitude), per body axis u, v, w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenParameters {
    /// σ_u, σ_v, σ_w [m/s].
    pub sigma: [f64; 3],
    /// L_u, L_v, L_w [m].
    pub length: [f64; 3],
}

/// Light turbulence (issue 8): σ_u = σ_v = 1.06 m/s, σ_w = 0.7 m/s,
/// L_u = L_v = 200 m, L_w = 50 m.
pub const DRYDEN_LIGHT: DrydenParameters = DrydenParameters {
    sigma: [1.06, 1.06, 0.7],
    length: [200.0, 200.0, 50.0],
};

/// Moderate turbulence: σ_u = σ_v = 2.12 m/s, σ_w = 1.4 m/s, the same lengths.
pub const DRYDEN_MODERATE: DrydenParameters = DrydenParameters {
    sigma: [2.12, 2.12, 1.4],
    length: [200.0, 200.0, 50.0],
};

/// Largest magnitudes an environment may state (SI). Beyond the physical
/// ones they refuse absurd inputs (`1e300`), never a sensible environment;
/// the checker names them in its messages, the simulator validates against
/// them.
pub mod bounds {
    use super::PI;

    /// Mean wind speed [m/s].
    pub const STEADY_WIND: f64 = 50.0;
    /// Dryden σ [m/s] and scale length [m].
    pub const DRYDEN_SIGMA: f64 = 20.0;
    pub const DRYDEN_LENGTH: f64 = 10_000.0;
    /// Gust onset [s], duration [s] and amplitude per axis [m/s].
    pub const GUST_START: f64 = 3600.0;
    pub const GUST_LENGTH: f64 = 600.0;
    pub const GUST_AMPLITUDE: f64 = 50.0;
    /// Actuator lag τ [s] (surfaces and motor).
    pub const LAG: f64 = 10.0;
    /// Surface rate limit [rad/s] and position limit [rad].
    pub const SURFACE_RATE: f64 = 1000.0;
    pub const SURFACE_LIMIT: f64 = PI / 2.0;
    /// Thrust rate limit [N/s].
    pub const THRUST_RATE: f64 = 1e6;
    /// Gauss–Markov correlation time [s].
    pub const DRIFT_TAU: f64 = 86_400.0;
    /// Additive coefficient offsets (dimensionless).
    pub const ADDITIVE: f64 = 100.0;
    /// Ground altitude [m].
    pub const GROUND_ALTITUDE: f64 = 10_000.0;
    /// Tracking threshold [m].
    pub const TRACKING_MAX_RMS: f64 = 1000.0;
    /// Sensor noise σ, bias and drift σ per group, in the order position
    /// [m], velocity [m/s], attitude [rad], rates [rad/s], airspeed [m/s],
    /// α and β [rad].
    pub const SENSORS: [f64; 6] = [1000.0, 100.0, PI / 2.0, 10.0, 100.0, PI / 2.0];
}
