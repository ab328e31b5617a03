//! Runs `N` control steps of one controller on the bench's 1024 varied inputs,
//! for instruction counting (`valgrind --tool=callgrind`), which is repeatable
//! on a noisy machine. `SPEC` is `lift` (specs/aerosonde_fsmc.fsmc) or `thesis`
//! (specs/aerosonde_fsmc_thesis.fsmc); `VARIANT` is `generated` (today's
//! generated/ file), `baseline` (the frozen copy in codegen/benches/baseline/)
//! or `interpreted` (`fsmc_codegen::Interpreted` on the spec):
//!
//! ```sh
//! cargo build --release -p fsmc-codegen --example step_instructions
//! valgrind --tool=callgrind target/release/examples/step_instructions lift generated 0
//! valgrind --tool=callgrind target/release/examples/step_instructions lift generated 100000
//! ```
//! (instructions per step = difference of the two totals / 100000; the inputs
//! are built in both runs, so the difference is the steps and their loop only).
use std::hint::black_box;

use fsmc_runtime::Controller;

#[path = "../benches/baseline/mod.rs"]
mod baseline;

mod lift {
    include!("../benches/current/aerosonde_fsmc.rs");
}
mod thesis {
    include!("../benches/current/aerosonde_fsmc_thesis.rs");
}

fn main() {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| "lift".into());
    let variant = args.next().unwrap_or_else(|| "generated".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let mut c: Box<dyn Controller> = match (spec.as_str(), variant.as_str()) {
        ("lift", "generated") => Box::new(lift::AerosondeFsmc::new()),
        ("lift", "baseline") => Box::new(baseline::lift::AerosondeFsmc::new()),
        ("thesis", "generated") => Box::new(thesis::AerosondeFsmcThesis::new()),
        ("thesis", "baseline") => Box::new(baseline::thesis::AerosondeFsmcThesis::new()),
        ("lift" | "thesis", "interpreted") => {
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            let path = if spec == "lift" {
                "codegen/benches/baseline/specs/aerosonde_fsmc.fsmc"
            } else {
                "codegen/benches/baseline/specs/aerosonde_fsmc_thesis.fsmc"
            };
            let model = fsmc_codegen::load_spec_at(&root, path).expect("spec loads");
            Box::new(fsmc_codegen::Interpreted::new(&model).expect("lowers"))
        }
        _ => {
            eprintln!("usage: step_instructions lift|thesis generated|baseline|interpreted N");
            std::process::exit(2);
        }
    };
    let inputs = baseline::inputs();
    let mut acc = 0.0;
    for k in 0..n {
        let (x, r) = &inputs[k & 1023];
        acc += c.step(black_box(x), black_box(r), black_box(0.01)).thrust;
    }
    println!("{acc}");
}
