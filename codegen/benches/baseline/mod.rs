//! Frozen copies of today's two shipped controllers and the math kernels they
//! called (issue 13), so every optimisation is measured against the same code
//! on the same inputs, in the same run.
#![allow(dead_code, clippy::all)]

pub mod math;

pub mod lift {
    include!("aerosonde_fsmc.rs");
}

pub mod thesis {
    include!("aerosonde_fsmc_thesis.rs");
}

use fsmc_runtime::{Reference, State};

/// A 20 m/s banked, climbing turn sampled at 100 Hz: 1024 varied inputs,
/// shared by the step bench and the instruction-count example.
pub fn inputs() -> Vec<(State, Reference)> {
    (0..1024)
        .map(|k| {
            let t = k as f64 * 0.01;
            let psi = 0.1 * t;
            let x = State {
                pn: 20.0 * t,
                pe: 5.0 * (0.3 * t).sin(),
                pd: -100.0 - 0.5 * t,
                u: 19.7 + 0.1 * (3.0 * t).sin(),
                v: 0.3 * (2.0 * t).cos(),
                w: 3.4,
                phi: 0.3 + 0.05 * (5.0 * t).sin(),
                theta: 0.17 + 0.02 * (4.0 * t).cos(),
                psi,
                p: 0.05 * (5.0 * t).cos(),
                q: -0.02,
                r: 0.1,
                va: 20.0 + 0.2 * (t).sin(),
                alpha: 0.17,
                beta: 0.01,
            };
            let r = Reference {
                position: [20.0 * t + 2.0, 0.0, -100.5],
                velocity: [20.0, 0.5, -0.5],
                acceleration: [0.0, 1.0, 0.0],
                roll: 0.0,
            };
            (x, r)
        })
        .collect()
}
