//! The interpreter ≡ the plain evaluator of the IR (`ir::eval`), bit for
//! bit, on every shipped spec, every feature spec and the test-only
//! variants: stateful step sequences from rest, with resets and spoiled
//! inputs (NaN, ±∞, absurd values, bad dt) so the hold path runs.
//! `tests/codegen_equivalence.rs` checks the generated Rust against the
//! interpreter on the same controllers, which closes the chain
//! eval = interpreter = generated code. The f32 evaluation of every program
//! runs too (its values are issue 24's to bound; here: every program is
//! well typed in both precisions).
mod common;

use std::path::PathBuf;

use fsmc_codegen::ir::eval::{Evaluator, Val};
use fsmc_codegen::ir::Precision;
use fsmc_codegen::{lower, Interpreted, Program};
use fsmc_runtime::{Command, Controller, Reference, State};
use rand::{rngs::StdRng, Rng, SeedableRng};

/// Every controller spec: `specs/` (not the plant files), the feature specs
/// and the test-only variants.
fn corpus() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["specs", "codegen/tests/features", "tests/ui/specs"] {
        let mut here: Vec<PathBuf> = std::fs::read_dir(common::repo(dir))
            .expect("a spec folder")
            .map(|e| e.expect("an entry").path())
            .filter(|p| {
                let name = p.file_name().unwrap_or_default().to_string_lossy();
                name.ends_with(".fsmc") && !name.ends_with("_plant.fsmc")
            })
            .collect();
        here.sort();
        files.extend(here);
    }
    assert!(files.len() >= 20, "the corpus: {files:?}");
    files
}

fn program(path: &PathBuf) -> Program {
    let model = match fsmc_dsl::load_file(path) {
        Ok(l) => l.model,
        Err(r) => panic!("{}:\n{}", path.display(), r.render(false)),
    };
    lower(&model).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bits(c: &Command) -> Vec<u64> {
    let mut v = vec![
        c.thrust.to_bits(),
        c.delta_a.to_bits(),
        c.delta_e.to_bits(),
        c.delta_r.to_bits(),
        c.delta_t.to_bits(),
        c.held as u64,
    ];
    v.extend(c.surfaces.iter().map(|x| x.to_bits()));
    v.extend(c.attitude_reference.iter().map(|x| x.to_bits()));
    v
}

fn memory_bits(m: &[Val<f64>]) -> Vec<u64> {
    m.iter()
        .map(|v| match *v {
            Val::Float(x) => x.to_bits(),
            Val::Bool(b) => f64::from(u8::from(b)).to_bits(),
            Val::Unit => panic!("a slot holds a value"),
        })
        .collect()
}

/// A flight state near cruise with its reference, widened past the envelope.
fn random_inputs(rng: &mut StdRng) -> (State, Reference) {
    let va: f64 = rng.gen_range(5.0..40.0);
    let (alpha, beta): (f64, f64) = (rng.gen_range(-0.4..0.6), rng.gen_range(-0.3..0.3));
    let x = State {
        pn: rng.gen_range(-500.0..500.0),
        pe: rng.gen_range(-500.0..500.0),
        pd: rng.gen_range(-300.0..10.0),
        u: va * alpha.cos() * beta.cos(),
        v: va * beta.sin(),
        w: va * alpha.sin() * beta.cos(),
        phi: rng.gen_range(-1.2..1.2),
        theta: rng.gen_range(-0.8..0.8),
        psi: rng.gen_range(-12.0..12.0),
        p: rng.gen_range(-2.0..2.0),
        q: rng.gen_range(-2.0..2.0),
        r: rng.gen_range(-2.0..2.0),
        va: va + rng.gen_range(-1.0..1.0),
        alpha,
        beta,
    };
    let r = Reference {
        position: [
            x.pn + rng.gen_range(-50.0..50.0),
            x.pe + rng.gen_range(-50.0..50.0),
            x.pd + rng.gen_range(-20.0..20.0),
        ],
        velocity: [rng.gen_range(-25.0..25.0), rng.gen_range(-25.0..25.0), 0.0],
        acceleration: [rng.gen_range(-5.0..5.0), 0.0, rng.gen_range(-2.0..2.0)],
        roll: rng.gen_range(-0.5..0.5),
    };
    (x, r)
}

/// Drifts the state a little, so filters and memory see a trajectory, and
/// now and then spoils one input.
fn next_inputs(rng: &mut StdRng, x: &mut State, r: &mut Reference, dt: &mut f64) {
    x.pn += x.u * 0.01;
    x.phi += x.p * 0.01;
    x.psi += x.r * 0.01 + rng.gen_range(-0.01..0.01);
    x.q = (x.q + rng.gen_range(-0.05..0.05)).clamp(-3.0, 3.0);
    x.va = (x.va + rng.gen_range(-0.2..0.2)).clamp(3.0, 45.0);
    *dt = if rng.gen_bool(0.1) { 0.02 } else { 0.01 };
    if rng.gen_bool(0.06) {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, 0.0, -1.0];
        let v = bad[rng.gen_range(0..bad.len())];
        match rng.gen_range(0..4) {
            0 => x.phi = v,
            1 => x.va = v,
            2 => r.position[rng.gen_range(0..3)] = v,
            _ => *dt = v,
        }
    }
}

#[test]
fn interpreter_equals_the_plain_evaluator() {
    for path in corpus() {
        let p = program(&path);
        let mut interp = Interpreted::from_program(p.clone());
        let mut eval = Evaluator::<f64>::new(p);
        let mut rng = StdRng::seed_from_u64(0xE7A1 ^ path.as_os_str().len() as u64);
        let mut held = 0;
        for seq in 0..40 {
            if seq % 3 != 0 {
                interp.reset();
                Controller::reset(&mut eval);
            }
            let (mut x, mut r) = random_inputs(&mut rng);
            let mut dt = 0.01;
            for step in 0..50 {
                let want = eval.step(&x, &r, dt);
                let got = interp.step(&x, &r, dt);
                held += usize::from(want.held);
                assert_eq!(
                    bits(&want),
                    bits(&got),
                    "{} sequence {seq} step {step}: eval {want:?}, interpreter {got:?}",
                    path.display()
                );
                assert_eq!(
                    memory_bits(eval.memory()),
                    interp
                        .memory()
                        .iter()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    "{} sequence {seq} step {step}: memory",
                    path.display()
                );
                next_inputs(&mut rng, &mut x, &mut r, &mut dt);
            }
        }
        assert!(
            held > 10,
            "{}: the hold path ran {held} times",
            path.display()
        );
    }
}

#[test]
fn every_program_evaluates_in_f32() {
    for path in corpus() {
        let mut p = program(&path);
        p.precision = Precision::F32;
        let mut eval = Evaluator::<f32>::new(p);
        let mut rng = StdRng::seed_from_u64(3);
        let (mut x, mut r) = random_inputs(&mut rng);
        let mut dt = 0.01;
        for _ in 0..20 {
            eval.step(&x, &r, dt);
            next_inputs(&mut rng, &mut x, &mut r, &mut dt);
        }
    }
}
