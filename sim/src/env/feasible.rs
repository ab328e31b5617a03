//! Infeasible draws: can the true aircraft fly the reference at all, in the
//! draw's mean wind? A point-mass test before the flight.
//!
//! At every `sample` seconds of the reference (position p_d, velocity v_d,
//! acceleration a_d, NED) the aircraft must produce the force
//! `F = m (a_d − g e_down)` with the air velocity `v_a = v_d − w` (w the
//! steady wind). Split `F` along `v̂ = v_a/|v_a|` (`F∥`) and across it
//! (`|F⊥|`). With β = 0, angle of attack α, thrust `T` along the body x
//! axis and the trimmed lift and drag curves of the true plant
//! (docs/model.md §1: `C_L(α) = C_L0 + C_Lα α + C_Lδe δe(α)`, `C_D` alike,
//! `δe(α) = −(C_m0 + C_mα α)/C_mδe` the pitch-trim elevator, q̄ = ½ρVa²):
//!
//! ```text
//! along v̂:   T cos α − q̄ S C_D(α) = F∥    ⇒   T(α) = (F∥ + q̄ S C_D(α)) / cos α
//! across v̂:  q̄ S C_L(α) + T(α) sin α = |F⊥|   (the bank points it where needed)
//! ```
//!
//! The sample is flyable when some α in the envelope `[α_min, α_max]`
//! (searched on a 0.1° grid) has `T(α)` within `[T_min, T_max]` — the spec's
//! thrust limits, capped by the true propeller's full-throttle thrust at
//! that airspeed — and the across-force range of those α contains `|F⊥|`.
//! This covers both examples of the issue: a tailwind that pushes the needed
//! airspeed below the stall-limited minimum (`|F⊥|` out of reach at α_max),
//! and a headwind or climb that needs more than full throttle.
//!
//! Reference transients are not steady flight (the catapult release of
//! `tnl` at 15 m/s is below the level-flight minimum by design; phase
//! joins step the acceleration), so a draw is **infeasible** only when the
//! unflyable samples last `sustain` seconds in a row (default 3 s).
use crate::feasibility::{split, Split};
use crate::plant::Aircraft;
use crate::scenario::Scenario;
use fsmc_runtime::Limits;

/// The test's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Feasibility {
    /// Angle-of-attack envelope `[α_min, α_max]` [rad] (the spec's envelope).
    pub alpha: [f64; 2],
    /// Reference sampling period [s].
    pub sample: f64,
    /// Shortest unflyable stretch that makes a draw infeasible [s].
    pub sustain: f64,
}

impl Feasibility {
    /// The test for a spec's angle-of-attack envelope `[α_min, α_max]`
    /// [rad]: 0.1 s samples, infeasible after 3 s unflyable in a row.
    pub fn for_alpha(alpha: [f64; 2]) -> Feasibility {
        Feasibility {
            alpha,
            sample: 0.1,
            sustain: 3.0,
        }
    }

    /// [`Feasibility::for_alpha`] with the Aerosonde specs' envelope
    /// (−10° … 16°): the presets', which have no spec.
    pub fn aerosonde() -> Feasibility {
        Feasibility::for_alpha([(-10f64).to_radians(), 16f64.to_radians()])
    }
}

/// Why a draw cannot be flown.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Infeasible {
    /// Start of the unflyable stretch and its length [s].
    pub from: f64,
    pub length: f64,
    pub reason: String,
    /// Why its first sample is unflyable, typed (the campaign's key).
    pub why: Unflyable,
}

/// Why one reference sample is unflyable.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Unflyable {
    /// Airspeed at most 1 m/s (or not a number).
    Airspeed,
    /// The force along the path is beyond the thrust range at every α.
    Thrust,
    /// More lift than α_max gives: below the stall-limited airspeed.
    StallLift,
    /// Less lift than α_min gives at the thrust that holds the speed.
    MinimumLift,
    /// The true aircraft has no wings-level trim at the start's airspeed
    /// (it is released there anyway, docs/model.md §1.1).
    NoTrim,
}

impl Unflyable {
    /// The stable key a campaign counts it by (what its message parsed to
    /// before the reasons were typed).
    pub fn key(self) -> &'static str {
        match self {
            Unflyable::Airspeed => "airspeed",
            Unflyable::Thrust | Unflyable::MinimumLift => "needs",
            Unflyable::StallLift => "below the stall-limited airspeed",
            Unflyable::NoTrim => "no trim of the drawn aircraft",
        }
    }
}

/// Why one reference sample is unflyable, if it is.
fn sample_unflyable(
    a: &Aircraft,
    v_air: [f64; 3],
    acc: [f64; 3],
    limits: &Limits,
    alpha: [f64; 2],
) -> Option<(Unflyable, String)> {
    let f = [
        a.mass * acc[0],
        a.mass * acc[1],
        a.mass * (acc[2] - a.gravity),
    ];
    let Split {
        airspeed: va,
        along: f_par,
        across: f_perp,
        ..
    } = split(v_air, f);
    if va.is_nan() || va <= 1.0 {
        return Some((Unflyable::Airspeed, format!("airspeed {va:.1} m/s")));
    }
    let qs = 0.5 * a.rho * va * va * a.wing_area;
    let t_max = limits.thrust.max.min(a.thrust(1.0, va));
    let t_min = limits.thrust.min.max(a.thrust(0.0, va));
    let steps = ((alpha[1] - alpha[0]) / 0.1f64.to_radians())
        .ceil()
        .max(1.0) as usize;
    let (mut n_lo, mut n_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=steps {
        let al = alpha[0] + (alpha[1] - alpha[0]) * i as f64 / steps as f64;
        let trimmed = a.trimmed(al);
        let t = (f_par + qs * trimmed.c_d) / al.cos();
        if t < t_min || t > t_max {
            continue;
        }
        let n = qs * trimmed.c_l + t * al.sin();
        n_lo = n_lo.min(n);
        n_hi = n_hi.max(n);
    }
    if n_lo > n_hi {
        return Some((
            Unflyable::Thrust,
            format!(
                "needs {:.0} N along the path at Va {va:.1} m/s: beyond the thrust range \
             {t_min:.0} … {t_max:.0} N at every α in the envelope",
                f_par
            ),
        ));
    }
    if f_perp > n_hi {
        return Some((
            Unflyable::StallLift,
            format!(
                "needs {f_perp:.0} N of lift at Va {va:.1} m/s, at most {n_hi:.0} N within \
             α ≤ {:.1}° (below the stall-limited airspeed)",
                alpha[1].to_degrees()
            ),
        ));
    }
    if f_perp < n_lo {
        return Some((
            Unflyable::MinimumLift,
            format!(
                "needs {f_perp:.0} N of lift at Va {va:.1} m/s, at least {n_lo:.0} N within \
             α ≥ {:.1}° at the thrust that holds the speed",
                alpha[0].to_degrees()
            ),
        ));
    }
    None
}

/// Runs the test for `truth` on `scenario` in the steady `wind_ned`.
/// `Ok` on the design plant (no air, nothing to test).
pub fn check(
    scenario: &Scenario,
    truth: &Aircraft,
    wind_ned: [f64; 3],
    limits: &Limits,
    test: &Feasibility,
) -> Result<(), Infeasible> {
    if scenario.plant != crate::scenario::PlantKind::Full {
        return Ok(());
    }
    let n = (scenario.duration / test.sample).floor().max(0.0) as usize;
    let mut run: Option<(f64, (Unflyable, String))> = None;
    for k in 0..=n {
        let t = k as f64 * test.sample;
        let r = scenario.trajectory.reference(t);
        let v_air = [0, 1, 2].map(|i| r.velocity[i] - wind_ned[i]);
        match sample_unflyable(truth, v_air, r.acceleration, limits, test.alpha) {
            Some(why) => {
                let (from, (kind, first)) = run.get_or_insert((t, why));
                let length = t - *from;
                if length >= test.sustain - 1e-9 {
                    return Err(Infeasible {
                        from: *from,
                        length,
                        reason: format!("from t = {:.1} s for {length:.1} s: {first}", *from),
                        why: *kind,
                    });
                }
            }
            None => run = None,
        }
    }
    Ok(())
}

/// The longest unflyable stretch [s] of `scenario` (for tuning and tests).
pub fn longest_unflyable(
    scenario: &Scenario,
    truth: &Aircraft,
    wind_ned: [f64; 3],
    limits: &Limits,
    test: &Feasibility,
) -> f64 {
    let mut t = *test;
    t.sustain = f64::INFINITY;
    let n = (scenario.duration / test.sample).floor().max(0.0) as usize;
    let (mut best, mut from) = (0.0_f64, None);
    for k in 0..=n {
        let time = k as f64 * test.sample;
        let r = scenario.trajectory.reference(time);
        let v_air = [0, 1, 2].map(|i| r.velocity[i] - wind_ned[i]);
        if sample_unflyable(truth, v_air, r.acceleration, limits, t.alpha).is_some() {
            let f = *from.get_or_insert(time);
            best = best.max(time - f + test.sample);
        } else {
            from = None;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlantKind;

    #[test]
    fn nominal_scenarios_are_feasible_and_a_tailwind_is_not() {
        let a = Aircraft::aerosonde();
        let lim = Limits::thesis();
        let test = Feasibility::aerosonde();
        let tnl = Scenario::tnl(a, PlantKind::Full);
        let hw = Scenario::helix_wide(a).unwrap();
        for s in [&tnl, &hw] {
            let longest = longest_unflyable(s, &a, [0.0; 3], &lim, &test);
            eprintln!("{}: longest unflyable stretch {longest:.1} s", s.name);
            assert_eq!(check(s, &a, [0.0; 3], &lim, &test), Ok(()), "{}", s.name);
        }
        // A 6 m/s tailwind on tnl's 45° glide: 14 m/s of air, below the stall limit.
        let (s45, c45) = std::f64::consts::FRAC_PI_4.sin_cos();
        let e = check(&tnl, &a, [6.0 * c45, 6.0 * s45, 0.0], &lim, &test).unwrap_err();
        assert!(e.reason.contains("stall"), "{e:?}");
        // A 3 m/s headwind is fine.
        assert!(check(&tnl, &a, [-3.0 * c45, -3.0 * s45, 0.0], &lim, &test).is_ok());
        // The design plant is never tested.
        let h = Scenario::helix(a);
        assert!(check(&h, &a, [9.0, 0.0, 0.0], &lim, &test).is_ok());
    }
}
