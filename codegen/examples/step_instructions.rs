//! Runs `N` generated FSMC steps on varied inputs, for instruction counting
//! (`valgrind --tool=callgrind`), which is repeatable on a noisy machine:
//!
//! ```sh
//! cargo build --release -p fsmc-codegen --example step_instructions
//! valgrind --tool=callgrind target/release/examples/step_instructions 0
//! valgrind --tool=callgrind target/release/examples/step_instructions 100000
//! ```
//! (instructions per step = difference of the two totals / 100000).
use std::hint::black_box;

use fsmc_runtime::{Reference, State};

mod generated {
    include!("../../generated/aerosonde_fsmc.rs");
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100_000);
    let mut c = generated::AerosondeFsmc::new();
    let mut acc = 0.0;
    for k in 0..n {
        let t = k as f64 * 0.001;
        let x = State {
            pn: 20.0 * t,
            pe: 5.0 * (0.3 * t).sin(),
            pd: -100.0 - 0.5 * t,
            u: 19.7 + 0.1 * (3.0 * t).sin(),
            v: 0.3,
            w: 3.4,
            phi: 0.3,
            theta: 0.17,
            psi: 0.1 * t,
            p: 0.05,
            q: -0.02,
            r: 0.1,
            va: 20.0,
            alpha: 0.17,
            beta: 0.01,
        };
        let r = Reference {
            position: [20.0 * t + 2.0, 0.0, -100.5],
            velocity: [20.0, 0.5, -0.5],
            acceleration: [0.0, 1.0, 0.0],
            roll: 0.0,
        };
        acc += c
            .step(black_box(&x), black_box(&r), black_box(0.001))
            .thrust;
    }
    println!("{acc}");
}
