//! The shipped lift FSMC's generated step in f64 and in f32 on the host,
//! side by side in one run (issue: "the f32 host step no slower than f64"):
//! `generated/aerosonde_fsmc.rs` and `generated/aerosonde_fsmc_f32.rs`
//! (both kept fresh by tests/codegen_fresh.rs) on the same 1024 inputs, the
//! f32 one's inputs rounded once beforehand so only the step is timed.
//! Alternating rounds of thread CPU time, so machine load hits both alike;
//! prints the medians and their ratio.
//!
//! `cargo bench -p fsmc-codegen --bench precision`
use std::hint::black_box;

use fsmc_runtime::{Reference, State};

mod baseline;
mod clock;

use clock::{median, thread_cpu_ns};

mod f64_step {
    include!("../../generated/aerosonde_fsmc.rs");
}
mod f32_step {
    include!("../../generated/aerosonde_fsmc_f32.rs");
}

fn main() {
    let inputs: Vec<(State, Reference)> = baseline::inputs();
    let inputs32: Vec<(State<f32>, Reference<f32>)> =
        inputs.iter().map(|(x, r)| (x.cast(), r.cast())).collect();
    let mut c64 = f64_step::AerosondeFsmc::new();
    let mut c32 = f32_step::AerosondeFsmc::new();
    let (rounds, n) = (41, 20_000);
    let (mut t64, mut t32) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t = thread_cpu_ns();
        for k in 0..n {
            let (x, r) = &inputs[k & 1023];
            black_box(c64.step(black_box(x), black_box(r), black_box(0.01)));
        }
        t64.push((thread_cpu_ns() - t) / n as f64);
        let t = thread_cpu_ns();
        for k in 0..n {
            let (x, r) = &inputs32[k & 1023];
            black_box(c32.step(black_box(x), black_box(r), black_box(0.01f32)));
        }
        t32.push((thread_cpu_ns() - t) / n as f64);
    }
    let (m64, m32) = (median(&mut t64), median(&mut t32));
    println!(
        "lift step on the host ({rounds} alternating rounds of {n} steps, thread CPU time): \
         f64 {m64:.1} ns, f32 {m32:.1} ns, f32/f64 = {:.3}",
        m32 / m64
    );
}
