//! Open-loop replay of recorded inputs through the full plant (`fsmc plant
//! replay`): row k's inputs act on [t_k, t_k + dt); the output row k is the
//! state at t_k.
use std::fmt::Write as _;

use crate::csv::{CsvError, Table};
use crate::plant::{FullPlant, Inputs};

/// Input rows of a replay file.
#[derive(Clone, Debug, PartialEq)]
pub struct InputTrace {
    pub t: Vec<f64>,
    pub inputs: Vec<Inputs>,
}

/// Reads `t,delta_e,delta_a,delta_r,delta_t` (any order, other columns
/// ignored); `t` must strictly increase.
pub fn parse_inputs(text: &str) -> Result<InputTrace, CsvError> {
    let table = Table::parse(text)?;
    let t = table.column("t")?;
    let de = table.column("delta_e")?;
    let da = table.column("delta_a")?;
    let dr = table.column("delta_r")?;
    let dt = table.column("delta_t")?;
    table.require_increasing("t")?;
    // docs/model.md §0: the throttle is a fraction, δt ∈ [0, 1].
    if let Some(i) = dt.iter().position(|v| !(0.0..=1.0).contains(v)) {
        return Err(CsvError::at(
            table.line(i),
            "delta_t",
            format!("throttle {} is outside [0, 1]", crate::fmt::num(dt[i])),
        ));
    }
    let inputs = (0..t.len())
        .map(|i| Inputs {
            delta_e: de[i],
            delta_a: da[i],
            delta_r: dr[i],
            delta_t: dt[i],
        })
        .collect();
    Ok(InputTrace { t, inputs })
}

/// The state at every input row, starting from `initial` at row 0.
pub fn replay(
    plant: &FullPlant,
    initial: [f64; 12],
    trace: &InputTrace,
    dt: f64,
) -> Vec<[f64; 12]> {
    let mut x = initial;
    let mut out = Vec::with_capacity(trace.inputs.len());
    for (i, u) in trace.inputs.iter().enumerate() {
        out.push(x);
        if i + 1 < trace.inputs.len() {
            x = plant.step(&x, u, &[0.0; 3], dt);
        }
    }
    out
}

/// Header of the replay output.
pub const OUTPUT_HEADER: &str =
    "t,pn,pe,pd,u,v,w,phi,theta,psi,p,q,r,delta_e,delta_a,delta_r,delta_t,Va,alpha,beta";

/// The replay output as CSV, every number in shortest round-trip form.
pub fn write_output(plant: &FullPlant, trace: &InputTrace, states: &[[f64; 12]]) -> String {
    let mut s = String::with_capacity(states.len() * 400);
    s.push_str(OUTPUT_HEADER);
    s.push('\n');
    for ((t, u), x) in trace.t.iter().zip(&trace.inputs).zip(states) {
        let (va, alpha, beta) = plant.air_data(x);
        let _ = write!(s, "{t:?}");
        let tail = [u.delta_e, u.delta_a, u.delta_r, u.delta_t, va, alpha, beta];
        for v in x.iter().chain(&tail) {
            let _ = write!(s, ",{v:?}");
        }
        s.push('\n');
    }
    s
}

/// Parses `N` comma-separated finite numbers (e.g. `--initial`, `--wind`).
pub fn parse_vector<const N: usize>(text: &str, what: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "{what}: expected {N} comma-separated numbers, got {}",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (i, p) in parts.iter().enumerate() {
        out[i] = match p.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(format!(
                    "{what}: item {} '{p}' is not a finite number",
                    i + 1
                ))
            }
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Aircraft;

    #[test]
    fn parses_any_column_order_and_ignores_extras() {
        let tr = parse_inputs(
            "delta_t, note, t,delta_r,delta_a,delta_e\n0.3,x,0,0,0,-0.1\n0.3,y,0.01,0,0,-0.2\n",
        )
        .unwrap();
        assert_eq!(tr.t, vec![0.0, 0.01]);
        assert_eq!(tr.inputs[1].delta_e, -0.2);
        assert_eq!(tr.inputs[0].delta_t, 0.3);
    }

    #[test]
    fn bad_files_are_errors() {
        let e = parse_inputs("t,delta_e,delta_a,delta_r\n0,0,0,0\n").unwrap_err();
        assert_eq!(e.column.as_deref(), Some("delta_t"));
        let e = parse_inputs("t,delta_e,delta_a,delta_r,delta_t\n0,0,0,0,0\n0.01,0,nan,0,0\n")
            .unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("delta_a")));
        let e = parse_inputs("t,delta_e,delta_a,delta_r,delta_t\n0,0,0,0,0.5\n0.01,0,0,0,1.5\n")
            .unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("delta_t")));
        let e = parse_inputs("t,delta_e,delta_a,delta_r,delta_t\n0.02,0,0,0,0\n0.01,0,0,0,0\n")
            .unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("t")));
        assert!(parse_inputs("").is_err());
        assert!(parse_vector::<3>("1,2", "wind").is_err());
        assert!(parse_vector::<3>("1,2,inf", "wind").is_err());
        assert_eq!(
            parse_vector::<3>(" 1, 2 ,3", "wind").unwrap(),
            [1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn trim_replay_holds_and_round_trips() {
        let plant = FullPlant::new(Aircraft::aerosonde());
        let trim = plant.trim(20.0).unwrap();
        let trace = InputTrace {
            t: (0..5).map(|k| k as f64 * 0.01).collect(),
            inputs: vec![trim.inputs; 5],
        };
        let states = replay(&plant, trim.state, &trace, 0.01);
        assert_eq!(states.len(), 5);
        assert_eq!(states[0], trim.state);
        let out = write_output(&plant, &trace, &states);
        let table = Table::parse(&out).unwrap();
        assert_eq!(table.column("w").unwrap()[4], states[4][5]);
        assert!((table.column("Va").unwrap()[2] - 20.0).abs() < 1e-12);
    }
}
