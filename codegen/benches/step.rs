//! One full control step of the shipped FSMC (specs/aerosonde_fsmc.fsmc):
//! generated code (generated/aerosonde_fsmc.rs, kept fresh by
//! tests/codegen_fresh.rs) against the interpreter, in the same run.
//!
//! `CARGO_TARGET_DIR=… cargo bench -p fsmc-codegen --bench step`
use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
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

criterion_group!(benches, bench);
criterion_main!(benches);
