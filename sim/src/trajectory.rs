//! Reference trajectories of docs/scenarios.md, with analytic first and second
//! derivatives. Altitude `h` is up; references are NED (`pd = −h`).
use fsmc_runtime::Reference;

/// A reference trajectory over `0 ≤ t ≤ duration()`.
pub trait Trajectory: Send + Sync {
    /// Position, velocity and acceleration (NED) at time `t` [s]; outside the
    /// time range the trajectory is evaluated at the nearest end.
    fn reference(&self, t: f64) -> Reference;
    /// Length of the trajectory [s].
    fn duration(&self) -> f64;
}

/// Position, velocity, acceleration of one coordinate.
type Pva = (f64, f64, f64);

/// A reference from (north, east, h) position/velocity/acceleration triples.
fn from_neh(n: Pva, e: Pva, h: Pva) -> Reference {
    Reference {
        position: [n.0, e.0, -h.0],
        velocity: [n.1, e.1, -h.1],
        acceleration: [n.2, e.2, -h.2],
        roll: 0.0,
    }
}

/// A polynomial `c0 + c1 τ + … + c5 τ⁵` in `τ = t − t0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly {
    pub c: [f64; 6],
}

impl Poly {
    /// The cubic with end positions and velocities `p0, v0, p1, v1` over
    /// `[0, T]` (eq. 5.1, `hermite` of docs/scenarios.md).
    pub fn hermite(p0: f64, v0: f64, p1: f64, v1: f64, t: f64) -> Poly {
        let d = (p1 - p0) / t;
        Poly {
            c: [
                p0,
                v0,
                (3.0 * d - 2.0 * v0 - v1) / t,
                (-2.0 * d + v0 + v1) / (t * t),
                0.0,
                0.0,
            ],
        }
    }

    /// The quintic with end positions, velocities and accelerations over `[0, T]`.
    pub fn quintic(p0: [f64; 3], p1: [f64; 3], t: f64) -> Poly {
        let [y0, v0, a0] = p0;
        let [y1, v1, a1] = p1;
        let dp = y1 - y0 - v0 * t - 0.5 * a0 * t * t;
        let dv = (v1 - v0 - a0 * t) * t;
        let da = (a1 - a0) * t * t;
        let t3 = t * t * t;
        Poly {
            c: [
                y0,
                v0,
                0.5 * a0,
                (10.0 * dp - 4.0 * dv + 0.5 * da) / t3,
                (-15.0 * dp + 7.0 * dv - da) / (t3 * t),
                (6.0 * dp - 3.0 * dv + 0.5 * da) / (t3 * t * t),
            ],
        }
    }

    /// Value, first and second derivative at `τ`.
    pub fn eval(&self, tau: f64) -> Pva {
        let c = &self.c;
        let p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
        let v =
            c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
        let a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
        (p, v, a)
    }
}

/// Thesis 5.2.1: `north = 10 cos t, east = 10 sin t, h = t`, 30 s.
#[derive(Clone, Copy, Debug, Default)]
pub struct Helix;

impl Trajectory for Helix {
    fn reference(&self, t: f64) -> Reference {
        let t = t.clamp(0.0, 30.0);
        let (s, c) = t.sin_cos();
        from_neh(
            (10.0 * c, -10.0 * s, -10.0 * c),
            (10.0 * s, 10.0 * c, -10.0 * s),
            (t, 1.0, 0.0),
        )
    }
    fn duration(&self) -> f64 {
        30.0
    }
}

/// The flyable helix: radius 150 m, 20 m/s, climb 1 m/s, 60 s.
#[derive(Clone, Copy, Debug, Default)]
pub struct HelixWide;

impl Trajectory for HelixWide {
    fn reference(&self, t: f64) -> Reference {
        let t = t.clamp(0.0, 60.0);
        let (r, w) = (150.0, 2.0 / 15.0);
        let (s, c) = (w * t).sin_cos();
        from_neh(
            (r * s, r * w * c, -r * w * w * s),
            (r * (1.0 - c), r * w * s, r * w * w * c),
            (100.0 + t, 1.0, 0.0),
        )
    }
    fn duration(&self) -> f64 {
        60.0
    }
}

/// The step scenario's reference (docs/scenarios.md "step").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Design plant: (north, east, h) = (5, 5, 5) m from t = 0, 30 s.
    Design,
    /// Full plant: north at 20 m/s, h = 100; from t = 5 s the same line 10 m
    /// east and 10 m up; 30 s.
    Full,
}

impl Step {
    /// Time of the step [s] and its size in NED [m].
    pub fn change(&self) -> (f64, [f64; 3]) {
        match self {
            Step::Design => (0.0, [5.0, 5.0, -5.0]),
            Step::Full => (5.0, [0.0, 10.0, -10.0]),
        }
    }
}

impl Trajectory for Step {
    fn reference(&self, t: f64) -> Reference {
        let t = t.clamp(0.0, 30.0);
        match self {
            Step::Design => from_neh((5.0, 0.0, 0.0), (5.0, 0.0, 0.0), (5.0, 0.0, 0.0)),
            Step::Full => {
                let after = if t >= 5.0 { 10.0 } else { 0.0 };
                from_neh(
                    (20.0 * t, 20.0, 0.0),
                    (after, 0.0, 0.0),
                    (100.0 + after, 0.0, 0.0),
                )
            }
        }
    }
    fn duration(&self) -> f64 {
        30.0
    }
}

/// Take-off, navigation, landing (docs/scenarios.md "tnl", thesis 5.3).
#[derive(Clone, Debug)]
pub struct Tnl {
    tan15: f64,
    tan3: f64,
    /// End of the take-off climb line (x) and its altitude.
    x_line: f64,
    h_line: f64,
    takeoff_x: Poly,
    /// North at the end of take-off.
    x_takeoff: f64,
    turn_n: Poly,
    turn_e: Poly,
    /// Position (north, east) at the end of the turn.
    turn_end: [f64; 2],
    /// Position at the start of the glide phase.
    glide_start: [f64; 2],
    /// Glide slope: altitude at s = 60 and flare start s_f.
    h60: f64,
    s_flare: f64,
    /// Flare constants of Appendix B (docs/corrections.md item 26).
    pub z_c: f64,
    pub k_x: f64,
}

/// Phase start times [s]: take-off, cruise, turn, cruise, glide; end.
const TNL_T: [f64; 6] = [0.0, 13.5, 21.5, 25.5, 33.5, 84.5];
const TNL_V: f64 = 20.0;
const FLARE_H: f64 = 6.0;
const TOUCHDOWN_S: f64 = 1020.0;

impl Default for Tnl {
    fn default() -> Self {
        Tnl::new()
    }
}

impl Tnl {
    pub fn new() -> Tnl {
        let tan15 = 15f64.to_radians().tan();
        let tan3 = 3f64.to_radians().tan();
        // Climb line from h = 1.45, then a 100 m parabola of slope tan15 → 0
        // that gains 50·tan15 and levels at h = 50.
        let h_line = 50.0 - 50.0 * tan15;
        let x_line = (h_line - 1.45) / tan15;
        let x_takeoff = x_line + 100.0;
        let takeoff_x = Poly::hermite(0.0, 15.0 * 15f64.to_radians().cos(), x_takeoff, TNL_V, 13.5);
        let n_turn0 = x_takeoff + TNL_V * (TNL_T[2] - TNL_T[1]);
        let r = 320.0 / std::f64::consts::PI;
        let (s45, c45) = std::f64::consts::FRAC_PI_4.sin_cos();
        let turn_end = [n_turn0 + r * s45, r * (1.0 - c45)];
        let tt = TNL_T[3] - TNL_T[2];
        let turn_n = Poly::hermite(n_turn0, TNL_V, turn_end[0], TNL_V * c45, tt);
        let turn_e = Poly::hermite(0.0, 0.0, turn_end[1], TNL_V * s45, tt);
        let cruise2 = TNL_V * (TNL_T[4] - TNL_T[3]);
        let glide_start = [turn_end[0] + cruise2 * c45, turn_end[1] + cruise2 * s45];
        let h60 = 50.0 - tan3 * 60.0 * 60.0 / 120.0;
        let s_flare = 60.0 + (h60 - FLARE_H) / tan3;
        let z_c = flare_z_c(FLARE_H, TOUCHDOWN_S - s_flare, tan3).unwrap_or(f64::NAN);
        Tnl {
            tan15,
            tan3,
            x_line,
            h_line,
            takeoff_x,
            x_takeoff,
            turn_n,
            turn_e,
            turn_end,
            glide_start,
            h60,
            s_flare,
            z_c,
            k_x: tan3 / (FLARE_H + z_c),
        }
    }

    /// Altitude over along-track `x` in the take-off phase, and dh/dx, d²h/dx².
    fn takeoff_h(&self, x: f64) -> Pva {
        if x <= self.x_line {
            (1.45 + self.tan15 * x, self.tan15, 0.0)
        } else {
            let d = (x - self.x_line).min(100.0);
            if x - self.x_line >= 100.0 {
                return (50.0, 0.0, 0.0);
            }
            let k = self.tan15 / 200.0;
            (
                self.h_line + self.tan15 * d - k * d * d,
                self.tan15 - 2.0 * k * d,
                -2.0 * k,
            )
        }
    }

    /// Altitude over along-track `s` in the glide phase, with dh/ds, d²h/ds².
    fn glide_h(&self, s: f64) -> Pva {
        if s <= 60.0 {
            let k = self.tan3 / 120.0;
            (50.0 - k * s * s, -2.0 * k * s, -2.0 * k)
        } else if s <= self.s_flare {
            (self.h60 - self.tan3 * (s - 60.0), -self.tan3, 0.0)
        } else {
            let e = (FLARE_H + self.z_c) * (-self.k_x * (s - self.s_flare)).exp();
            (-self.z_c + e, -self.k_x * e, self.k_x * self.k_x * e)
        }
    }
}

/// Solves Appendix B's `(Z_f0 + Z_c) exp(−tanγ L / (Z_f0 + Z_c)) = Z_c` for
/// Z_c (docs/corrections.md item 26), `L = X_t − X_f0`; a root exists only if `L tanγ > Z_f0`.
pub fn flare_z_c(z_f0: f64, len: f64, tan_gamma: f64) -> Option<f64> {
    let f = |z: f64| (z_f0 + z) * (-tan_gamma * len / (z_f0 + z)).exp() - z;
    if !(len * tan_gamma > z_f0 && z_f0 > 0.0) {
        return None;
    }
    // f(0) > 0 and f → z_f0 − L tanγ < 0 as z → ∞: bracket and bisect.
    let (mut lo, mut hi) = (0.0, z_f0);
    while f(hi) > 0.0 {
        hi *= 2.0;
        if hi > 1e12 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

impl Trajectory for Tnl {
    fn reference(&self, t: f64) -> Reference {
        let t = t.clamp(0.0, TNL_T[5]);
        let (s45, c45) = std::f64::consts::FRAC_PI_4.sin_cos();
        if t < TNL_T[1] {
            let (x, vx, ax) = self.takeoff_x.eval(t);
            let (h, dh, ddh) = self.takeoff_h(x);
            from_neh(
                (x, vx, ax),
                (0.0, 0.0, 0.0),
                (h, dh * vx, ddh * vx * vx + dh * ax),
            )
        } else if t < TNL_T[2] {
            let tau = t - TNL_T[1];
            from_neh(
                (self.x_takeoff + TNL_V * tau, TNL_V, 0.0),
                (0.0, 0.0, 0.0),
                (50.0, 0.0, 0.0),
            )
        } else if t < TNL_T[3] {
            let tau = t - TNL_T[2];
            from_neh(
                self.turn_n.eval(tau),
                self.turn_e.eval(tau),
                (50.0, 0.0, 0.0),
            )
        } else if t < TNL_T[4] {
            let d = TNL_V * (t - TNL_T[3]);
            from_neh(
                (self.turn_end[0] + d * c45, TNL_V * c45, 0.0),
                (self.turn_end[1] + d * s45, TNL_V * s45, 0.0),
                (50.0, 0.0, 0.0),
            )
        } else {
            let s = TNL_V * (t - TNL_T[4]);
            let (h, dh, ddh) = self.glide_h(s);
            from_neh(
                (self.glide_start[0] + s * c45, TNL_V * c45, 0.0),
                (self.glide_start[1] + s * s45, TNL_V * s45, 0.0),
                (h, TNL_V * dh, TNL_V * TNL_V * ddh),
            )
        }
    }
    fn duration(&self) -> f64 {
        TNL_T[5]
    }
}

/// A piecewise polynomial over sorted knots.
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise {
    knots: Vec<f64>,
    pieces: Vec<Poly>,
}

impl Piecewise {
    /// Natural cubic spline through `(t_i, y_i)` (continuous first and second
    /// derivatives, zero curvature at the ends). Needs ≥ 2 strictly
    /// increasing knots.
    pub fn natural_spline(t: &[f64], y: &[f64]) -> Piecewise {
        let n = t.len();
        assert!(n >= 2 && y.len() == n, "spline needs ≥ 2 knots");
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        // Second derivatives M, M_0 = M_{n−1} = 0: tridiagonal (Thomas).
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for i in 0..k {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                rhs[i] = 6.0 * ((y[i + 2] - y[i + 1]) / h[i + 1] - (y[i + 1] - y[i]) / h[i]);
            }
            for i in 1..k {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * h[i];
                rhs[i] -= w * rhs[i - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for i in (0..k - 1).rev() {
                m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i];
            }
        }
        let pieces = (0..n - 1)
            .map(|i| {
                let hi = h[i];
                Poly {
                    c: [
                        y[i],
                        (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0,
                        0.5 * m[i],
                        (m[i + 1] - m[i]) / (6.0 * hi),
                        0.0,
                        0.0,
                    ],
                }
            })
            .collect();
        Piecewise {
            knots: t.to_vec(),
            pieces,
        }
    }

    /// Quintic Hermite through knot positions, velocities and accelerations.
    pub fn quintic_hermite(t: &[f64], y: &[f64], v: &[f64], a: &[f64]) -> Piecewise {
        let pieces = (0..t.len() - 1)
            .map(|i| {
                Poly::quintic(
                    [y[i], v[i], a[i]],
                    [y[i + 1], v[i + 1], a[i + 1]],
                    t[i + 1] - t[i],
                )
            })
            .collect();
        Piecewise {
            knots: t.to_vec(),
            pieces,
        }
    }

    /// Value and first two derivatives at `t` (clamped to the knot range).
    pub fn eval(&self, t: f64) -> Pva {
        let last = self.knots.len() - 1;
        let t = t.clamp(self.knots[0], self.knots[last]);
        let i = self.knots.partition_point(|&k| k <= t).clamp(1, last) - 1;
        self.pieces[i].eval(t - self.knots[i])
    }
}

/// A user trajectory from CSV: `t,north,east,h` and optionally `vn,ve,vh`
/// and `an,ae,ah` (each group all or none; accelerations need velocities).
/// Positions only: a natural cubic spline. With velocities (and
/// accelerations): a quintic Hermite through them, missing accelerations
/// taken from a natural spline through the velocities. Either way the
/// reference has continuous first and second derivatives and passes through
/// every given knot.
#[derive(Clone, Debug)]
pub struct CsvTrajectory {
    t0: f64,
    duration: f64,
    axes: [Piecewise; 3],
    /// Knot times relative to `t0` and their file lines.
    knots: Vec<crate::feasibility::Knot>,
}

/// Largest |north|, |east| a trajectory may hold [m] (1000 km: 600 s at
/// 80 m/s is 48 km).
pub const MAX_HORIZONTAL: f64 = 1e6;
/// Altitude range a trajectory may hold [m]: from the depth at which a flight
/// is abandoned to 100 km (the plant's air density is constant).
pub const H_RANGE: (f64, f64) = (-100.0, 1e5);
/// Largest |velocity| component [m/s] and |acceleration| component [m/s²].
pub const MAX_SPEED: f64 = 1e3;
pub const MAX_ACCELERATION: f64 = 1e3;

/// Checks every value of `column` against `[lo, hi]`, naming the row.
fn require_range(
    table: &crate::csv::Table,
    column: &str,
    values: &[f64],
    (lo, hi): (f64, f64),
    unit: &str,
) -> Result<(), crate::csv::CsvError> {
    use crate::fmt::num;
    match values.iter().position(|v| !(lo..=hi).contains(v)) {
        Some(i) => Err(crate::csv::CsvError::at(
            table.line(i),
            column,
            format!(
                "{} {unit} is beyond any physical range for this plant ({} .. {} {unit})",
                num(values[i]),
                num(lo),
                num(hi)
            ),
        )),
        None => Ok(()),
    }
}

impl CsvTrajectory {
    /// Parses the CSV text; errors name the row and column.
    pub fn parse(text: &str) -> Result<CsvTrajectory, crate::csv::CsvError> {
        use crate::csv::{CsvError, Table};
        let table = Table::parse(text)?;
        let t = table.column("t")?;
        let pos = [
            table.column("north")?,
            table.column("east")?,
            table.column("h")?,
        ];
        let group = |names: [&str; 3]| -> Result<Option<[Vec<f64>; 3]>, CsvError> {
            let found: Vec<bool> = names.iter().map(|n| table.has(n)).collect();
            if found.iter().all(|f| !f) {
                return Ok(None);
            }
            if let Some(i) = found.iter().position(|f| !f) {
                return Err(CsvError::missing(
                    names[i],
                    "the others of its group are present",
                ));
            }
            Ok(Some([
                table.column(names[0])?,
                table.column(names[1])?,
                table.column(names[2])?,
            ]))
        };
        let vel = group(["vn", "ve", "vh"])?;
        let acc = group(["an", "ae", "ah"])?;
        if acc.is_some() && vel.is_none() {
            return Err(CsvError::missing(
                "vn",
                "accelerations an,ae,ah need velocities",
            ));
        }
        table.require_increasing("t")?;
        if t.len() < 2 {
            return Err(CsvError::general("a trajectory needs at least 2 rows"));
        }
        let h = MAX_HORIZONTAL;
        require_range(&table, "north", &pos[0], (-h, h), "m")?;
        require_range(&table, "east", &pos[1], (-h, h), "m")?;
        require_range(&table, "h", &pos[2], H_RANGE, "m")?;
        for (group, names, bound, unit) in [
            (&vel, ["vn", "ve", "vh"], MAX_SPEED, "m/s"),
            (&acc, ["an", "ae", "ah"], MAX_ACCELERATION, "m/s²"),
        ] {
            if let Some(g) = group {
                for (v, name) in g.iter().zip(names) {
                    require_range(&table, name, v, (-bound, bound), unit)?;
                }
            }
        }
        let axes = [0, 1, 2].map(|i| match (&vel, &acc) {
            (None, _) => Piecewise::natural_spline(&t, &pos[i]),
            (Some(v), Some(a)) => Piecewise::quintic_hermite(&t, &pos[i], &v[i], &a[i]),
            (Some(v), None) => {
                let vs = Piecewise::natural_spline(&t, &v[i]);
                let a: Vec<f64> = t.iter().map(|&tk| vs.eval(tk).1).collect();
                Piecewise::quintic_hermite(&t, &pos[i], &v[i], &a)
            }
        });
        let knots = t
            .iter()
            .enumerate()
            .map(|(i, &tk)| crate::feasibility::Knot {
                t: tk - t[0],
                line: table.line(i),
            })
            .collect();
        Ok(CsvTrajectory {
            t0: t[0],
            duration: t[t.len() - 1] - t[0],
            axes,
            knots,
        })
    }

    /// The file's rows as knots (time from the start, file line), for
    /// messages that name a row.
    pub fn knots(&self) -> &[crate::feasibility::Knot] {
        &self.knots
    }

    /// Reads and parses a file.
    pub fn from_file(path: &std::path::Path) -> Result<CsvTrajectory, crate::csv::CsvError> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::csv::CsvError::io(path, &e))?;
        CsvTrajectory::parse(&text)
    }
}

impl Trajectory for CsvTrajectory {
    /// `t` is relative to the file's first time.
    fn reference(&self, t: f64) -> Reference {
        let tt = self.t0 + t.clamp(0.0, self.duration);
        from_neh(
            self.axes[0].eval(tt),
            self.axes[1].eval(tt),
            self.axes[2].eval(tt),
        )
    }
    fn duration(&self) -> f64 {
        self.duration
    }
}

/// A trajectory flown `k` times as fast (docs/scenarios.md "At another
/// airspeed"): time × k and every position (from the NED origin, the
/// ground point below the start) × k², so velocities × k while
/// accelerations — hence bank angles `tan φ = V²/(g R)` and flight-path
/// angles `sin γ = ḣ/V` — stay those of the definition.
pub struct AtSpeed {
    pub inner: std::sync::Arc<dyn Trajectory>,
    pub k: f64,
}

impl Trajectory for AtSpeed {
    fn reference(&self, t: f64) -> Reference {
        let (k, k2) = (self.k, self.k * self.k);
        let r = self.inner.reference(t / k);
        Reference {
            position: r.position.map(|p| k2 * p),
            velocity: r.velocity.map(|v| k * v),
            acceleration: r.acceleration,
            roll: r.roll,
        }
    }
    fn duration(&self) -> f64 {
        self.inner.duration() * self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn neh(r: &Reference) -> [f64; 3] {
        [r.position[0], r.position[1], -r.position[2]]
    }

    #[test]
    fn tnl_check_values() {
        let tnl = Tnl::new();
        let checks = [
            (5.0, [77.048694, 0.0, 22.095135]),
            (13.5, [231.191067, 0.0, 50.0]),
            (23.5, [430.132652, 7.845861, 50.0]),
            (25.5, [463.216372, 29.833858, 50.0]),
            (35.0, [597.566660, 164.184147, 49.606942]),
            (40.0, [668.277339, 234.894825, 44.759222]),
            (60.0, [951.120051, 517.737537, 23.796110]),
            (80.0, [1233.962763, 800.580250, 3.171283]),
            (84.5, [1297.602374, 864.219860, 0.0]),
        ];
        for (t, want) in checks {
            let got = neh(&tnl.reference(t));
            for i in 0..3 {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-6,
                    "t={t} axis {i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
        assert!((tnl.z_c - 7.749032926).abs() < 1e-9, "Z_c {}", tnl.z_c);
        assert!((tnl.k_x - 0.003811743).abs() < 1e-9, "K_x {}", tnl.k_x);
        assert!((tnl.x_line - 131.191067).abs() < 1e-6);
        assert!((tnl.h_line - 36.602540).abs() < 1e-6);
        assert!((tnl.h60 - 48.427767).abs() < 1e-6);
        assert!((tnl.s_flare - 869.570014).abs() < 1e-6);
        // Touchdown sink rate 0.59 m/s.
        let sink = tnl.reference(84.5).velocity[2];
        assert!((sink - 0.59).abs() < 0.005, "sink {sink}");
        assert_eq!(tnl.duration(), 84.5);
    }

    /// docs/corrections.md item 26 example: γ = 3°, Z_f0 = 10 m, L = 300 m.
    #[test]
    fn flare_example_of_corrections() {
        let tan3 = 3f64.to_radians().tan();
        let z = flare_z_c(10.0, 300.0, tan3).unwrap();
        assert!((z - 5.958).abs() < 5e-4, "{z}");
        assert!((tan3 / (10.0 + z) - 0.003284).abs() < 5e-7);
        assert!(flare_z_c(10.0, 100.0, tan3).is_none());
    }

    /// Positions and velocities are continuous at the tnl phase ends.
    #[test]
    fn tnl_is_c1() {
        let tnl = Tnl::new();
        for &t in &TNL_T[1..5] {
            let (a, b) = (tnl.reference(t - 1e-9), tnl.reference(t + 1e-9));
            for i in 0..3 {
                assert!((a.position[i] - b.position[i]).abs() < 1e-6);
                assert!(
                    (a.velocity[i] - b.velocity[i]).abs() < 1e-6,
                    "t={t} axis {i}"
                );
            }
        }
        // Largest accelerations: the turn's ends (≈ 4.1 m/s² lateral).
        let a = tnl.reference(21.5).acceleration;
        assert!((a[1].hypot(a[0]) - 4.1).abs() < 0.1, "{a:?}");
    }

    /// Analytic derivatives agree with central differences of the positions.
    fn check_derivatives(traj: &dyn Trajectory, skip: &[f64]) {
        let h = 1e-5;
        let n = 400;
        for k in 1..n {
            let t = traj.duration() * k as f64 / n as f64;
            if skip.iter().any(|s| (t - s).abs() < 1e-3) {
                continue;
            }
            let (m, c, p) = (
                traj.reference(t - h),
                traj.reference(t),
                traj.reference(t + h),
            );
            for i in 0..3 {
                let v = (p.position[i] - m.position[i]) / (2.0 * h);
                let a = (p.velocity[i] - m.velocity[i]) / (2.0 * h);
                let tol = 1e-6 * (1.0 + c.velocity[i].abs());
                assert!(
                    (v - c.velocity[i]).abs() < tol,
                    "t={t} v{i}: {v} vs {}",
                    c.velocity[i]
                );
                let acc2 = (p.position[i] - 2.0 * c.position[i] + m.position[i]) / (h * h);
                assert!((a - c.acceleration[i]).abs() < 1e-5, "t={t} a{i}");
                assert!(
                    (acc2 - c.acceleration[i]).abs() < 1e-1,
                    "t={t} a{i} from positions"
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        check_derivatives(&Helix, &[]);
        check_derivatives(&HelixWide, &[]);
        let tnl = Tnl::new();
        // Also the take-off line/parabola and glide breakpoints (in time).
        let x_t = {
            // time the take-off x reaches the line's end (bisection)
            let (mut lo, mut hi) = (0.0, 13.5);
            for _ in 0..100 {
                let mid: f64 = 0.5 * (lo + hi);
                if tnl.takeoff_x.eval(mid).0 < tnl.x_line {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let glide = [33.5 + 3.0, 33.5 + tnl.s_flare / 20.0];
        check_derivatives(&tnl, &[13.5, 21.5, 25.5, 33.5, x_t, glide[0], glide[1]]);
        check_derivatives(&Step::Design, &[]);
        check_derivatives(&Step::Full, &[5.0]);
    }

    #[test]
    fn step_references() {
        let r = Step::Design.reference(0.0);
        assert_eq!(r.position, [5.0, 5.0, -5.0]);
        let r = Step::Full.reference(4.999);
        assert!(
            (r.position[0] - 99.98).abs() < 1e-12
                && r.position[1] == 0.0
                && r.position[2] == -100.0
        );
        let r = Step::Full.reference(5.0);
        assert_eq!(
            (r.position[1], r.position[2], r.velocity[0]),
            (10.0, -110.0, 20.0)
        );
    }

    #[test]
    fn hermite_and_quintic_end_conditions() {
        let p = Poly::hermite(1.0, 2.0, 5.0, -1.0, 2.0);
        let (a, b) = (p.eval(0.0), p.eval(2.0));
        assert!((a.0 - 1.0).abs() < 1e-14 && (a.1 - 2.0).abs() < 1e-14);
        assert!((b.0 - 5.0).abs() < 1e-14 && (b.1 + 1.0).abs() < 1e-14);
        let q = Poly::quintic([1.0, 2.0, 3.0], [-4.0, 0.5, -1.0], 1.5);
        let (a, b) = (q.eval(0.0), q.eval(1.5));
        assert!((a.0 - 1.0).abs() + (a.1 - 2.0).abs() + (a.2 - 3.0).abs() < 1e-13);
        assert!((b.0 + 4.0).abs() + (b.1 - 0.5).abs() + (b.2 + 1.0).abs() < 1e-12);
    }

    #[test]
    fn csv_spline_reproduces_knots_and_smooth_derivatives() {
        // sin(t), cos(t), t² sampled every 0.1 s for 10 s.
        let mut text = String::from("t, north ,east,h\r\n");
        let ts: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        for &t in &ts {
            text.push_str(&format!("{t},{},{},{}\r\n", t.sin(), t.cos(), t * t));
        }
        let traj = CsvTrajectory::parse(&text).unwrap();
        assert!((traj.duration() - 10.0).abs() < 1e-12);
        for &t in &ts {
            let p = neh(&traj.reference(t));
            assert!((p[0] - t.sin()).abs() < 1e-12 && (p[1] - t.cos()).abs() < 1e-12);
            assert!((p[2] - t * t).abs() < 1e-11);
        }
        // Away from the natural ends, derivatives match the function's.
        for k in 20..80 {
            let t = k as f64 * 0.1 + 0.037;
            let r = traj.reference(t);
            assert!((r.velocity[0] - t.cos()).abs() < 1e-4, "t={t}");
            assert!((r.acceleration[0] + t.sin()).abs() < 2e-3, "t={t}");
            assert!((r.position[0] - t.sin()).abs() < 1e-5);
            assert!((-r.velocity[2] - 2.0 * t).abs() < 1e-6);
        }
        check_derivatives(&traj, &ts);
    }

    #[test]
    fn csv_with_velocities_is_exact_on_a_quadratic() {
        let mut text = String::from("t,north,east,h,vn,ve,vh\n");
        for k in 0..=10 {
            let t = k as f64;
            text.push_str(&format!(
                "{t},{},{},{},{},{},{}\n",
                t * t,
                3.0 * t,
                1.0,
                2.0 * t,
                3.0,
                0.0
            ));
        }
        let traj = CsvTrajectory::parse(&text).unwrap();
        let r = traj.reference(4.3);
        assert!((r.position[0] - 4.3 * 4.3).abs() < 1e-9);
        assert!((r.velocity[0] - 8.6).abs() < 1e-9);
        assert!((r.acceleration[0] - 2.0).abs() < 0.1);
        assert!((r.position[1] - 12.9).abs() < 1e-12 && (r.position[2] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn csv_trajectory_errors() {
        assert!(CsvTrajectory::parse("").is_err());
        assert!(CsvTrajectory::parse("t,north,east\n0,1,2\n").is_err());
        assert!(CsvTrajectory::parse("t,north,east,h\n0,0,0,0\n").is_err());
        let e = CsvTrajectory::parse("t,north,east,h\n0,0,0,0\n1,x,0,0\n").unwrap_err();
        assert!(e.to_string().contains("north"), "{e}");
        let e = CsvTrajectory::parse("t,north,east,h\n1,0,0,0\n0,0,0,0\n").unwrap_err();
        assert!(e.to_string().contains("row"), "{e}");
        assert!(CsvTrajectory::parse("t,north,east,h,vn\n0,0,0,0,1\n1,0,0,0,1\n").is_err());
        assert!(
            CsvTrajectory::parse("t,north,east,h,an,ae,ah\n0,0,0,0,1,1,1\n1,0,0,0,1,1,1\n")
                .is_err()
        );
    }
}
