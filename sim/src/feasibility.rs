//! Can the full plant fly a trajectory at all? A point-mass check before a
//! flight, so an infeasible path is reported as such instead of being flown
//! into a large error (docs/scenarios.md, user trajectories).
//!
//! The limits come from the plant (docs/model.md §1): the trimmed lift curve
//! `C_L(α) = C_L0 + C_Lα α + C_Lδe δe(α)` with `δe(α)` from `C_m = 0`, its
//! value at the envelope's largest α (the stall-limited lift), the
//! propeller's thrust at δt = 0 and δt = 1 (capped by the controller's thrust
//! limit), and the drag at the needed α. At every point the air-relative
//! velocity and the specific force the path asks for (`a − g`) are split
//! along and across the velocity: across is lift (load factor), along is
//! thrust minus drag (climb angle, acceleration).
use std::fmt;

use crate::fmt::num;
use crate::plant::{Aircraft, FullPlant};
use crate::trajectory::Trajectory;

/// Largest pitch attitude a path may ask for [deg]: the plant's and the
/// controller's Euler angles are singular at θ = ±90° (docs/model.md §1),
/// so θ = γ + α keeps a 15° margin from it.
pub const MAX_PITCH_DEG: f64 = 75.0;

/// Spacing of the checked points between knots [s].
pub const CHECK_STEP: f64 = 0.05;

/// What the plant can fly, derived from its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightLimits {
    /// Largest angle of attack [rad] (the envelope's, i.e. the stall margin).
    pub alpha_max: f64,
    /// Trimmed lift coefficient at `alpha_max`.
    pub c_l_max: f64,
    /// Level 1 g flight at `alpha_max` [m/s]: the stall-limited minimum.
    pub v_min: f64,
    /// Fastest level trim at full throttle (or the thrust limit) [m/s].
    pub v_max: f64,
    /// Thrust limit of the controller [N] (the propeller may give more).
    pub thrust_max: f64,
}

impl FlightLimits {
    /// The limits of `aircraft` with the envelope's largest α and the
    /// controller's largest thrust. `None` when the airframe cannot fly
    /// level at all (no lift at `alpha_max`, or no level trim).
    pub fn of(aircraft: &Aircraft, alpha_max: f64, thrust_max: f64) -> Option<FlightLimits> {
        let a = aircraft;
        let c_l_max = a.trimmed(alpha_max).c_l;
        if !(c_l_max > 0.0 && alpha_max.is_finite()) {
            return None;
        }
        let v_min = a.level_airspeed(c_l_max);
        // Fastest level trim within both throttle ≤ 1 and the thrust limit:
        // bisection on "trims" from the stall speed up.
        let plant = FullPlant::new(*a);
        let trims = |v: f64| {
            plant
                .trim(v)
                .is_ok_and(|t| t.thrust <= thrust_max && t.alpha <= alpha_max)
        };
        let (mut lo, mut hi) = (v_min, v_min);
        if !trims(lo) {
            return None;
        }
        while trims(hi) {
            lo = hi;
            hi *= 1.5;
            if hi > 1e4 {
                return None;
            }
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if trims(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(FlightLimits {
            alpha_max,
            c_l_max,
            v_min,
            v_max: lo,
            thrust_max,
        })
    }
}

/// Which limit a point exceeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// Below the stall-limited level-flight airspeed.
    MinAirspeed,
    /// Above the full-throttle level-flight airspeed.
    MaxAirspeed,
    /// More lift than the wing gives at α_max (turn rate, pull-up).
    LoadFactor,
    /// Steeper than thrust (or the pitch attitude) allows.
    ClimbAngle,
    /// Steeper than the idle propeller's drag allows.
    DescentAngle,
    /// More acceleration along the path than the spare thrust gives.
    Acceleration,
    /// More deceleration than idle thrust and drag give.
    Deceleration,
}

impl Limit {
    pub fn name(self) -> &'static str {
        match self {
            Limit::MinAirspeed => "airspeed below the stall-limited minimum",
            Limit::MaxAirspeed => "airspeed above the full-throttle maximum",
            Limit::LoadFactor => "load factor beyond the lift at the largest α",
            Limit::ClimbAngle => "climb angle beyond what thrust and attitude allow",
            Limit::DescentAngle => "descent angle beyond what idle thrust and drag allow",
            Limit::Acceleration => "acceleration beyond the spare thrust",
            Limit::Deceleration => "deceleration beyond idle thrust and drag",
        }
    }
}

/// A trajectory sample time and the file line it came from (a CSV knot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knot {
    /// Time relative to the trajectory's start [s].
    pub t: f64,
    /// 1-based file line.
    pub line: usize,
}

/// The first point the plant cannot fly.
#[derive(Clone, Debug, PartialEq)]
pub struct Infeasible {
    /// Time relative to the trajectory's start [s].
    pub t: f64,
    /// The knot's file line, or the lines of the knots around `t`.
    pub rows: Option<(usize, usize)>,
    pub limit: Limit,
    /// The path's value and the bound it exceeds, in `unit`.
    pub value: f64,
    pub bound: f64,
    pub unit: &'static str,
    /// Airspeed at the point [m/s].
    pub airspeed: f64,
}

impl fmt::Display for Infeasible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = match self.rows {
            Some((a, b)) if a == b => format!("row {a} (t = {} s)", num(self.t)),
            Some((a, b)) => format!("between rows {a} and {b} (t = {} s)", num(self.t)),
            None => format!("t = {} s", num(self.t)),
        };
        let cmp = if self.value > self.bound { ">" } else { "<" };
        write!(
            f,
            "infeasible at {at}: {}: {} {} {cmp} {} {}",
            self.limit.name(),
            num(self.value),
            self.unit,
            num(self.bound),
            self.unit,
        )?;
        if !matches!(self.limit, Limit::MinAirspeed | Limit::MaxAirspeed) {
            write!(f, " at airspeed {} m/s", num(self.airspeed))?;
        }
        Ok(())
    }
}

impl std::error::Error for Infeasible {}

/// Checks the path at every knot and every [`CHECK_STEP`] between them
/// (the spline can overshoot between knots); `knots` may be empty (a
/// built-in trajectory). Returns the first infeasible point.
pub fn check(
    aircraft: &Aircraft,
    limits: &FlightLimits,
    trajectory: &dyn Trajectory,
    wind_ned: [f64; 3],
    knots: &[Knot],
) -> Result<(), Infeasible> {
    let duration = trajectory.duration();
    let mut times: Vec<f64> = knots.iter().map(|k| k.t).collect();
    let n = (duration / CHECK_STEP).ceil().clamp(0.0, 1e7) as usize;
    times.extend((0..=n).map(|i| (i as f64 * CHECK_STEP).min(duration)));
    times.sort_by(f64::total_cmp);
    times.dedup();
    for t in times {
        if let Some((limit, value, bound, unit, airspeed)) =
            check_point(aircraft, limits, trajectory, wind_ned, t)
        {
            let rows = rows_at(knots, t);
            return Err(Infeasible {
                t,
                rows,
                limit,
                value,
                bound,
                unit,
                airspeed,
            });
        }
    }
    Ok(())
}

/// Lowest and highest airspeed along the path, each with its time [s]
/// (sampled like [`check`]).
pub fn airspeed_extremes(
    trajectory: &dyn Trajectory,
    wind_ned: [f64; 3],
) -> ((f64, f64), (f64, f64)) {
    let duration = trajectory.duration();
    let n = (duration / CHECK_STEP).ceil().clamp(0.0, 1e7) as usize;
    let mut lo = (f64::INFINITY, 0.0);
    let mut hi = (f64::NEG_INFINITY, 0.0);
    for i in 0..=n {
        let t = (i as f64 * CHECK_STEP).min(duration);
        let v = trajectory.reference(t).velocity;
        let va = ((v[0] - wind_ned[0]).powi(2)
            + (v[1] - wind_ned[1]).powi(2)
            + (v[2] - wind_ned[2]).powi(2))
        .sqrt();
        if va < lo.0 {
            lo = (va, t);
        }
        if va > hi.0 {
            hi = (va, t);
        }
    }
    (lo, hi)
}

fn rows_at(knots: &[Knot], t: f64) -> Option<(usize, usize)> {
    let i = knots.partition_point(|k| k.t <= t);
    match (i.checked_sub(1).map(|j| knots[j]), knots.get(i)) {
        (Some(k), _) if k.t == t => Some((k.line, k.line)),
        (Some(a), Some(b)) => Some((a.line, b.line)),
        (Some(a), None) => Some((a.line, a.line)),
        (None, Some(b)) => Some((b.line, b.line)),
        (None, None) => None,
    }
}

type Violation = (Limit, f64, f64, &'static str, f64);

/// A force the path asks for, split along and across the air velocity: the
/// point-mass decomposition both feasibility tests use (this one before a
/// flight, [`crate::env::feasible`] per draw).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Split {
    /// |v_air| [m/s] (NaN for a non-finite reference).
    pub airspeed: f64,
    /// v_air / |v_air|.
    pub dir: [f64; 3],
    /// The force along `dir` (signed), and the norm of the rest.
    pub along: f64,
    pub across: f64,
}

/// Splits `f` along and across `v_air` (f in whatever scale the caller
/// works in: per unit mass or in newtons).
pub(crate) fn split(v_air: [f64; 3], f: [f64; 3]) -> Split {
    let v = (v_air[0] * v_air[0] + v_air[1] * v_air[1] + v_air[2] * v_air[2]).sqrt();
    let dir = v_air.map(|c| c / v);
    let along = f[0] * dir[0] + f[1] * dir[1] + f[2] * dir[2];
    let p = [
        f[0] - along * dir[0],
        f[1] - along * dir[1],
        f[2] - along * dir[2],
    ];
    Split {
        airspeed: v,
        dir,
        along,
        across: (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt(),
    }
}

fn check_point(
    a: &Aircraft,
    lim: &FlightLimits,
    trajectory: &dyn Trajectory,
    wind: [f64; 3],
    t: f64,
) -> Option<Violation> {
    let r = trajectory.reference(t);
    let va = [
        r.velocity[0] - wind[0],
        r.velocity[1] - wind[1],
        r.velocity[2] - wind[2],
    ];
    // Specific force the path needs: a − g (NED, g down).
    let f = [
        r.acceleration[0],
        r.acceleration[1],
        r.acceleration[2] - a.gravity,
    ];
    let Split {
        airspeed: v,
        dir,
        along,
        across,
    } = split(va, f);
    // NaN (a non-finite reference) fails here too.
    if v.is_nan() || v < lim.v_min {
        return Some((Limit::MinAirspeed, v, lim.v_min, "m/s", v));
    }
    if v > lim.v_max {
        return Some((Limit::MaxAirspeed, v, lim.v_max, "m/s", v));
    }
    let lift = a.mass * across;
    let qs = 0.5 * a.rho * v * v * a.wing_area;
    let n = lift / (a.mass * a.gravity);
    let n_max = qs * lim.c_l_max / (a.mass * a.gravity);
    if n > n_max {
        return Some((Limit::LoadFactor, n, n_max, "g", v));
    }
    // α for that lift on the trimmed lift curve, and its drag.
    let alpha = a.trimmed_alpha_for(lift / qs);
    let drag = qs * a.trimmed(alpha).c_d;
    let thrust_max = a.thrust(1.0, v).min(lim.thrust_max);
    let thrust_min = a.thrust(0.0, v);
    let weight = a.mass * a.gravity;
    // Climb angle γ (positive up) and the acceleration along the path.
    let sin_gamma = -dir[2];
    let gamma = sin_gamma.clamp(-1.0, 1.0).asin();
    let a_t = r.acceleration[0] * dir[0] + r.acceleration[1] * dir[1] + r.acceleration[2] * dir[2];
    let deg = |x: f64| x.to_degrees();
    let pitch_bound = (MAX_PITCH_DEG.to_radians() - alpha).max(0.0);
    let thrust_bound = ((thrust_max - drag) / weight).clamp(-1.0, 1.0).asin();
    let climb_bound = thrust_bound.min(pitch_bound);
    if gamma > climb_bound {
        return Some((Limit::ClimbAngle, deg(gamma), deg(climb_bound), "deg", v));
    }
    let descent_bound = ((thrust_min - drag) / weight).clamp(-1.0, 1.0).asin();
    let descent_bound = descent_bound.max(-pitch_bound);
    if gamma < descent_bound {
        return Some((
            Limit::DescentAngle,
            deg(gamma),
            deg(descent_bound),
            "deg",
            v,
        ));
    }
    // Thrust the path needs: drag plus mass times the specific force along.
    let needed = drag + a.mass * along;
    if needed > thrust_max {
        let bound = (thrust_max - drag) / a.mass - a.gravity * sin_gamma;
        return Some((Limit::Acceleration, a_t, bound, "m/s²", v));
    }
    if needed < thrust_min {
        let bound = (thrust_min - drag) / a.mass - a.gravity * sin_gamma;
        return Some((Limit::Deceleration, a_t, bound, "m/s²", v));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use fsmc_runtime::Reference;

    struct Line {
        v: [f64; 3],
        a: [f64; 3],
    }
    impl Trajectory for Line {
        fn reference(&self, _t: f64) -> Reference {
            Reference {
                position: [0.0; 3],
                velocity: self.v,
                acceleration: self.a,
                roll: 0.0,
            }
        }
        fn duration(&self) -> f64 {
            1.0
        }
    }

    fn limits() -> FlightLimits {
        FlightLimits::of(&Aircraft::aerosonde(), 16f64.to_radians(), 270.0).unwrap()
    }

    fn first(v: [f64; 3], a: [f64; 3]) -> Option<Limit> {
        let line = Line { v, a };
        check(&Aircraft::aerosonde(), &limits(), &line, [0.0; 3], &[])
            .err()
            .map(|e| e.limit)
    }

    #[test]
    fn aerosonde_limits_come_from_the_plant() {
        let l = limits();
        // C_L(16°) trimmed ≈ 1.337 → √(2 m g / (ρ S C_L)) ≈ 16.85 m/s.
        assert!((l.c_l_max - 1.337).abs() < 0.01, "{l:?}");
        assert!((l.v_min - 16.85).abs() < 0.05, "{l:?}");
        assert!(l.v_max > 30.0 && l.v_max < 80.0, "{l:?}");
        // Just inside the maximum: a level trim exists with thrust ≤ 270 N.
        let t = FullPlant::new(Aircraft::aerosonde()).trim(l.v_max).unwrap();
        assert!(t.thrust <= 270.0 + 1e-6);
    }

    #[test]
    fn names_the_limit() {
        assert_eq!(first([20.0, 0.0, 0.0], [0.0; 3]), None);
        assert_eq!(first([14.0, 0.0, 0.0], [0.0; 3]), Some(Limit::MinAirspeed));
        assert_eq!(first([200.0, 0.0, 0.0], [0.0; 3]), Some(Limit::MaxAirspeed));
        // Vertical climb at 20 m/s.
        assert_eq!(first([0.0, 0.0, -20.0], [0.0; 3]), Some(Limit::ClimbAngle));
        // A 3 g turn at 20 m/s: the wing gives ≈ 1.4 g at α = 16°.
        assert_eq!(
            first([20.0, 0.0, 0.0], [0.0, 30.0, 0.0]),
            Some(Limit::LoadFactor)
        );
        assert_eq!(
            first([25.0, 0.0, 0.0], [30.0, 0.0, 0.0]),
            Some(Limit::Acceleration)
        );
        assert_eq!(
            first([25.0, 0.0, 0.0], [-30.0, 0.0, 0.0]),
            Some(Limit::Deceleration)
        );
        assert_eq!(
            first([10.0, 0.0, 25.0], [0.0; 3]),
            Some(Limit::DescentAngle)
        );
        // A gentle climb and a rate-one turn are fine.
        assert_eq!(first([20.0, 0.0, -2.0], [0.0; 3]), None);
        assert_eq!(first([20.0, 0.0, 0.0], [0.0, 20.0 * 0.1, 0.0]), None);
    }

    #[test]
    fn message_names_the_row_and_reads_well() {
        let line = Line {
            v: [14.0, 0.0, 0.0],
            a: [0.0; 3],
        };
        let knots = [Knot { t: 0.0, line: 2 }, Knot { t: 1.0, line: 3 }];
        let e = check(&Aircraft::aerosonde(), &limits(), &line, [0.0; 3], &knots).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("row 2 (t = 0 s)"), "{s}");
        assert!(s.contains("14 m/s < 16.86 m/s"), "{s}");
        assert_eq!(rows_at(&knots, 0.5), Some((2, 3)));
    }
}
