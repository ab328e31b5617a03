//! One full control step of the two shipped FSMC specs
//! (specs/aerosonde_fsmc.fsmc "lift", specs/aerosonde_fsmc_thesis.fsmc
//! "thesis"): the frozen baseline (codegen/benches/baseline/, today's code
//! before issue 13), today's generated code (generated/, kept fresh by
//! tests/codegen_fresh.rs) and the interpreter, on the same inputs, in the
//! same run.
//!
//! `CARGO_TARGET_DIR=… cargo bench -p fsmc-codegen --bench step -- --warm-up-time 1 --measurement-time 3`
use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, Criterion};
use fsmc_codegen::Interpreted;
use fsmc_runtime::{Controller, Reference, State};

mod baseline;
mod clock;

use clock::{median, thread_cpu_ns};

mod lift {
    include!("current/aerosonde_fsmc.rs");
}
mod thesis {
    include!("current/aerosonde_fsmc_thesis.rs");
}

const SPECS: [(&str, &str); 2] = [
    ("lift", "codegen/benches/baseline/specs/aerosonde_fsmc.fsmc"),
    (
        "thesis",
        "codegen/benches/baseline/specs/aerosonde_fsmc_thesis.fsmc",
    ),
];

/// (name, controller) for one spec: baseline, generated, interpreted.
fn controllers(spec: &str, path: &str) -> Vec<(String, Box<dyn Controller>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = fsmc_codegen::load_spec_at(&root, path).expect("spec loads");
    let (b, g): (Box<dyn Controller>, Box<dyn Controller>) = if spec == "lift" {
        (
            Box::new(baseline::lift::AerosondeFsmc::new()),
            Box::new(lift::AerosondeFsmc::new()),
        )
    } else {
        (
            Box::new(baseline::thesis::AerosondeFsmcThesis::new()),
            Box::new(thesis::AerosondeFsmcThesis::new()),
        )
    };
    vec![
        (format!("{spec}/baseline"), b),
        (format!("{spec}/generated"), g),
        (
            format!("{spec}/interpreted"),
            Box::new(Interpreted::new(&model).expect("lowers")),
        ),
    ]
}

fn step_of(c: &mut dyn Controller, inputs: &[(State, Reference)], k: usize) {
    let (x, r) = &inputs[k & 1023];
    black_box(c.step(black_box(x), black_box(r), black_box(0.01)));
}

fn bench(c: &mut Criterion) {
    let inputs = baseline::inputs();
    let mut g = c.benchmark_group("fsmc_step");
    for (spec, path) in SPECS {
        for (name, mut ctl) in controllers(spec, path) {
            let mut k = 0usize;
            g.bench_function(name, |b| {
                b.iter(|| {
                    k += 1;
                    step_of(ctl.as_mut(), &inputs, k)
                })
            });
        }
    }
    g.finish();
}

/// The side-by-side figures: baseline, generated and interpreted timed in
/// alternating rounds of the same run (thread CPU time), so machine load hits all alike;
/// prints the medians and their ratios.
fn ratio_summary() {
    let inputs = baseline::inputs();
    for (spec, path) in SPECS {
        let mut ctls = controllers(spec, path);
        let rounds = 41;
        let mut ns = vec![Vec::new(); ctls.len()];
        for _ in 0..rounds {
            for (i, (name, c)) in ctls.iter_mut().enumerate() {
                let n = if name.ends_with("interpreted") {
                    2_000
                } else {
                    10_000
                };
                let t = thread_cpu_ns();
                for k in 0..n {
                    step_of(c.as_mut(), &inputs, k);
                }
                ns[i].push((thread_cpu_ns() - t) / n as f64);
            }
        }
        let m: Vec<f64> = ns.iter_mut().map(|s| median(s)).collect();
        println!(
            "fsmc_step {spec} ({rounds} alternating rounds, thread CPU time): baseline {:.1} ns, generated {:.1} ns \
             ({:+.1} % vs baseline), interpreted {:.1} ns ({:.2}x generated)",
            m[0],
            m[1],
            100.0 * (m[1] / m[0] - 1.0),
            m[2],
            m[2] / m[1]
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratio_summary();
}
