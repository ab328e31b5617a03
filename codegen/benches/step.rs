//! One full control step of the shipped FSMC (specs/aerosonde_fsmc.fsmc):
//! generated code (generated/aerosonde_fsmc.rs, kept fresh by
//! tests/codegen_fresh.rs) against the interpreter, in the same run.
//!
//! `CARGO_TARGET_DIR=… cargo bench -p fsmc-codegen --bench step`
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{criterion_group, Criterion};
use fsmc_codegen::Interpreted;
use fsmc_runtime::{Controller, Reference, State};

mod generated {
    include!("../../generated/aerosonde_fsmc.rs");
}

/// A 20 m/s banked, climbing turn sampled at 100 Hz: 1024 varied inputs.
fn inputs() -> Vec<(State, Reference)> {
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

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = fsmc_codegen::load_spec_at(&root, "specs/aerosonde_fsmc.fsmc").expect("spec loads");
    let inputs = inputs();
    let mut g = c.benchmark_group("fsmc_step");
    let mut gen = generated::AerosondeFsmc::new();
    let mut k = 0usize;
    g.bench_function("generated", |b| {
        b.iter(|| {
            let (x, r) = &inputs[k & 1023];
            k += 1;
            black_box(gen.step(black_box(x), black_box(r), black_box(0.01)))
        })
    });
    let mut interp = Interpreted::new(&model).expect("lowers");
    let mut k = 0usize;
    g.bench_function("interpreted", |b| {
        b.iter(|| {
            let (x, r) = &inputs[k & 1023];
            k += 1;
            black_box(interp.step(black_box(x), black_box(r), black_box(0.01)))
        })
    });
    g.finish();
}

/// Median ns per step of `f` over `rounds` interleaved rounds of `n` steps.
fn per_step_ns(samples: &mut [f64]) -> f64 {
    samples.sort_by(|a, b| a.total_cmp(b));
    samples[samples.len() / 2]
}

/// The side-by-side figure the issue asks for: generated and interpreted
/// timed in alternating rounds of the same run, so machine load hits both
/// alike; prints both medians and their ratio.
fn ratio_summary() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = fsmc_codegen::load_spec_at(&root, "specs/aerosonde_fsmc.fsmc").expect("spec loads");
    let inputs = inputs();
    let mut gen = generated::AerosondeFsmc::new();
    let mut interp = Interpreted::new(&model).expect("lowers");
    let (rounds, n_gen, n_int) = (41, 20_000usize, 2_000usize);
    let (mut g_ns, mut i_ns) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t = Instant::now();
        for k in 0..n_gen {
            let (x, r) = &inputs[k & 1023];
            black_box(gen.step(black_box(x), black_box(r), black_box(0.01)));
        }
        g_ns.push(t.elapsed().as_nanos() as f64 / n_gen as f64);
        let t = Instant::now();
        for k in 0..n_int {
            let (x, r) = &inputs[k & 1023];
            black_box(interp.step(black_box(x), black_box(r), black_box(0.01)));
        }
        i_ns.push(t.elapsed().as_nanos() as f64 / n_int as f64);
    }
    let (g, i) = (per_step_ns(&mut g_ns), per_step_ns(&mut i_ns));
    println!(
        "fsmc_step side by side ({rounds} alternating rounds): generated {g:.1} ns, \
         interpreted {i:.1} ns, generated is {:.1}x faster",
        i / g
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratio_summary();
}
