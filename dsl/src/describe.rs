//! The model's options in spec syntax, one line: what generated-file
//! headers, IR listings and `fsmc check` print, so all three name them alike.
use crate::model::{Allocation, FlightPath, Options, ReferenceDerivatives, RollReference};

/// The spec's `options { … }` in spec syntax, one line.
pub fn options(o: &Options) -> String {
    let allocation = match o.allocation {
        Allocation::Thesis => "thesis",
        Allocation::Lift => "lift",
    };
    let compensate = match (o.compensate.position, o.compensate.attitude) {
        (false, false) => "none",
        (true, true) => "model",
        (true, false) => "model(position)",
        (false, true) => "model(attitude)",
    };
    let derivatives = match o.reference_derivatives {
        ReferenceDerivatives::Zero => "zero".to_string(),
        ReferenceDerivatives::Filter { omega: [r, p, y] } => {
            let mut t = format!("filter(omega {r} rad/s");
            for (name, w) in [("pitch", p), ("yaw", y)] {
                if w != r {
                    t.push_str(&format!(", {name} {w} rad/s"));
                }
            }
            t + ")"
        }
    };
    let roll = match o.roll_reference {
        RollReference::Zero => "zero",
        RollReference::Trajectory => "trajectory",
        RollReference::CoordinatedTurn => "coordinated_turn",
    };
    let path = match o.flight_path {
        FlightPath::Ground => "",
        FlightPath::Air => ", flight_path air",
    };
    let smoothing = match o.allocation_filter {
        Some(w) => format!(", allocation_filter {w} rad/s"),
        None => String::new(),
    };
    let airspeed = match o.airspeed_filter {
        Some(w) => format!(", airspeed_filter {w} rad/s"),
        None => String::new(),
    };
    let protection = match (o.alpha_protection, o.alpha_protection_lead) {
        (Some(k), Some(t)) => format!(", alpha_protection {k}, alpha_protection_lead {t} s"),
        (Some(k), None) => format!(", alpha_protection {k}"),
        _ => String::new(),
    };
    format!(
        "allocation {allocation}, compensate {compensate}, reference_derivatives {derivatives}, roll_reference {roll}{path}{smoothing}{airspeed}{protection}"
    )
}
