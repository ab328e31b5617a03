//! How a flight ended, and why, as types: each reason has its human text
//! (`Display`) and a stable key ([`DivergeReason::key`], …) that the
//! campaign counts flights by, so no caller parses an English message.
use std::fmt;

use crate::fmt::num_sig;
use crate::scenario::{MAX_POSITION_ERROR, MAX_SPEED};

/// Why a flight was stopped early: a non-finite or absurd state or command.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum DivergeReason {
    /// The controller's command in force is not finite.
    NonFiniteCommand,
    /// The plant state is not finite.
    NonFiniteState,
    /// |p − p_d| [m] beyond [`MAX_POSITION_ERROR`].
    PositionError(f64),
    /// Altitude [m] far below any ground ([`crate::scenario::MIN_ALTITUDE`]).
    FarBelowGround(f64),
    /// Speed [m/s] beyond [`MAX_SPEED`].
    Speed(f64),
    /// A body rate beyond [`crate::flight_plant::MAX_BODY_RATE`].
    BodyRate,
}

impl DivergeReason {
    /// The stable key a campaign counts it by.
    pub fn key(&self) -> &'static str {
        match self {
            DivergeReason::NonFiniteCommand => "non-finite command",
            DivergeReason::NonFiniteState => "non-finite state",
            DivergeReason::PositionError(_) => "position error",
            DivergeReason::FarBelowGround(_) => "altitude",
            DivergeReason::Speed(_) => "speed",
            DivergeReason::BodyRate => "body rate",
        }
    }

    /// True for a non-finite state or command.
    pub fn non_finite(&self) -> bool {
        matches!(
            self,
            DivergeReason::NonFiniteCommand | DivergeReason::NonFiniteState
        )
    }
}

impl fmt::Display for DivergeReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DivergeReason::NonFiniteCommand => f.write_str("non-finite command"),
            DivergeReason::NonFiniteState => f.write_str("non-finite state"),
            DivergeReason::PositionError(e) => write!(
                f,
                "position error {} m > {MAX_POSITION_ERROR} m",
                num_sig(*e, 6)
            ),
            DivergeReason::FarBelowGround(h) => {
                write!(f, "altitude {} m, far below ground", num_sig(*h, 6))
            }
            DivergeReason::Speed(v) => {
                write!(f, "speed {} m/s > {MAX_SPEED} m/s", num_sig(*v, 6))
            }
            DivergeReason::BodyRate => write!(
                f,
                "body rate > {} rad/s",
                crate::flight_plant::MAX_BODY_RATE
            ),
        }
    }
}

/// Why a ground contact is a crash (see [`super::ground`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum CrashReason {
    /// Contact in a scenario that does not land, at (north, east) [m].
    NoLanding { position: [f64; 2] },
    /// Sink rate [m/s] over the touchdown limit [m/s].
    SinkRate { sink_rate: f64, limit: f64 },
    /// Off the runway: along and across the planned point [m], and the
    /// runway's half-length and half-width [m].
    OffRunway {
        along: f64,
        cross: f64,
        half_length: f64,
        half_width: f64,
    },
}

impl CrashReason {
    /// The stable key a campaign counts it by.
    pub fn key(&self) -> &'static str {
        match self {
            CrashReason::NoLanding { .. } => "hit the ground (this scenario does not land)",
            CrashReason::SinkRate { .. } => "hit the ground",
            CrashReason::OffRunway { .. } => "touched down off the",
        }
    }
}

impl fmt::Display for CrashReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            CrashReason::NoLanding { position } => write!(
                f,
                "hit the ground at ({:.1}, {:.1}) m (this scenario does not land)",
                position[0], position[1]
            ),
            CrashReason::SinkRate { sink_rate, limit } => write!(
                f,
                "hit the ground at {sink_rate:.2} m/s sink rate (touchdown limit {limit} m/s)"
            ),
            CrashReason::OffRunway {
                along,
                cross,
                half_length,
                half_width,
            } => write!(
                f,
                "touched down off the runway: {along:.1} m along, {cross:.1} m across the \
                 planned point (runway ±{half_length} m × ±{half_width} m)"
            ),
        }
    }
}

/// How a flight ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Outcome {
    /// Flown to the end of the reference, or to a touchdown.
    Completed,
    /// Hit the ground (see [`super::ground`]): when, where (north, east, h
    /// [m]) and why.
    Crashed {
        time: f64,
        position: [f64; 3],
        reason: CrashReason,
    },
    /// Stopped: non-finite or absurd state or command.
    Diverged { time: f64, reason: DivergeReason },
    /// Stopped at `time` [s]: beyond the true aircraft's stall onset for
    /// `beyond` [s] in a row, more than [`STALL_TIME`] (docs/model.md §1.1).
    Stalled { time: f64, beyond: f64 },
}

/// The longest stretch a flight may spend beyond the stall onset before it
/// is a failure of its own, [`Outcome::Stalled`] [s]: long enough for a gust
/// or a pull-up to pass through the stall and recover, short enough that a
/// flight held in it is not counted as flown.
pub const STALL_TIME: f64 = 2.0;

/// The stable key of a stalled flight.
pub const STALLED_KEY: &str = "beyond stall";

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Crashed { .. } => "crashed",
            Outcome::Diverged { .. } => "diverged",
            Outcome::Stalled { .. } => "stalled",
        }
    }

    /// The stable key of its reason (`None` when completed).
    pub fn reason_key(&self) -> Option<&'static str> {
        match self {
            Outcome::Completed => None,
            Outcome::Crashed { reason, .. } => Some(reason.key()),
            Outcome::Diverged { reason, .. } => Some(reason.key()),
            Outcome::Stalled { .. } => Some(STALLED_KEY),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The words-to-key parser the campaign used before the reasons were
    /// typed (verbatim): the keys must stay what it made of the messages.
    fn parsed_kind(message: &str) -> String {
        let leading = |text: &str| {
            let mut words: Vec<&str> = text
                .split([' ', ','])
                .filter(|w| !w.is_empty())
                .take_while(|w| w.chars().all(|c| c.is_alphabetic() || c == '-' || c == '_'))
                .collect();
            while matches!(
                words.last(),
                Some(
                    &("at"
                        | "of"
                        | "by"
                        | "to"
                        | "from"
                        | "with"
                        | "in"
                        | "for"
                        | "is"
                        | "than"
                        | "t")
                )
            ) {
                words.pop();
            }
            words.join(" ")
        };
        let kind = leading(message);
        let phrase = message
            .split('(')
            .skip(1)
            .filter_map(|s| s.split_once(')').map(|(inner, _)| inner.trim()))
            .filter(|inner| !inner.is_empty() && !inner.chars().any(|c| c.is_ascii_digit()))
            .last();
        match (kind.is_empty(), phrase) {
            (false, Some(p)) => format!("{kind} ({p})"),
            (true, Some(p)) => p.to_string(),
            (false, None) => kind,
            (true, None) => match message.split_once(':') {
                Some((_, rest)) if !leading(rest).is_empty() => leading(rest),
                _ => message.to_string(),
            },
        }
    }

    #[test]
    fn keys_are_what_the_messages_parsed_to() {
        let diverged = [
            DivergeReason::NonFiniteCommand,
            DivergeReason::NonFiniteState,
            DivergeReason::PositionError(1234.5),
            DivergeReason::FarBelowGround(-100.2),
            DivergeReason::Speed(512.0),
            DivergeReason::BodyRate,
        ];
        for d in diverged {
            assert_eq!(d.key(), parsed_kind(&d.to_string()), "{d}");
        }
        let crashed = [
            CrashReason::NoLanding {
                position: [1.0, -2.5],
            },
            CrashReason::SinkRate {
                sink_rate: 3.25,
                limit: 2.0,
            },
            CrashReason::OffRunway {
                along: -160.0,
                cross: 3.0,
                half_length: 150.0,
                half_width: 15.0,
            },
        ];
        for c in crashed {
            assert_eq!(c.key(), parsed_kind(&c.to_string()), "{c}");
        }
        // The infeasible draws' messages (super::feasible), first sample each.
        use crate::env::Unflyable;
        for (why, message) in [
            (Unflyable::Airspeed, "airspeed 0.5 m/s"),
            (
                Unflyable::Thrust,
                "needs 300 N along the path at Va 25.0 m/s: beyond the thrust range \
                 0 … 270 N at every α in the envelope",
            ),
            (
                Unflyable::StallLift,
                "needs 140 N of lift at Va 14.0 m/s, at most 120 N within α ≤ 16.0° \
                 (below the stall-limited airspeed)",
            ),
            (
                Unflyable::MinimumLift,
                "needs 10 N of lift at Va 40.0 m/s, at least 20 N within α ≥ -10.0° at \
                 the thrust that holds the speed",
            ),
        ] {
            let reason = format!("from t = 12.3 s for 3.0 s: {message}");
            assert_eq!(why.key(), parsed_kind(&reason), "{reason}");
        }
        assert_eq!(
            DivergeReason::FarBelowGround(-120.0).to_string(),
            "altitude -120 m, far below ground"
        );
    }
}
