//! The interpreter ≡ the plain evaluator of the IR (`ir::eval`), bit for
//! bit, on every shipped spec, every feature spec and the test-only
//! variants: stateful step sequences from rest, with resets and spoiled
//! inputs (NaN, ±∞, absurd values, bad dt) so the hold path runs.
//! `tests/codegen_equivalence.rs` checks the generated Rust against the
//! interpreter on the same controllers, which closes the chain
//! eval = interpreter = generated code, in f64 and in f32 (each program
//! lowered in f32, the f32 interpreter against the f32 evaluator).
use crate::common;

use std::path::{Path, PathBuf};

use fsmc_codegen::ir::eval::{Evaluator, Float, Val};
use fsmc_codegen::ir::Precision;
use fsmc_codegen::lower::lower_in;
use fsmc_codegen::{Interpreted, Program};
use fsmc_runtime::{Command, Controller, Reference, State, Widened};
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

fn program(path: &Path) -> Program {
    program_in(path, Precision::F64)
}

fn program_in(path: &Path, precision: Precision) -> Program {
    let model = match fsmc_dsl::load_file(path) {
        Ok(l) => l.model,
        Err(r) => panic!("{}:\n{}", path.display(), r.render(false)),
    };
    lower_in(&model, precision).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every field's bits, `held` last.
fn bits(c: &Command) -> Vec<u64> {
    let scalars = [c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t];
    let floats = scalars
        .iter()
        .chain(&c.surfaces)
        .chain(&c.attitude_reference);
    floats
        .map(|x| x.to_bits())
        .chain([u64::from(c.held)])
        .collect()
}

/// Each slot's bits, widened exactly to f64 (booleans as 0/1).
fn memory_bits<T: Float>(m: &[Val<T>]) -> Vec<u64> {
    m.iter()
        .map(|v| match *v {
            Val::Float(x) => x.to_f64().to_bits(),
            Val::Bool(b) => f64::from(u8::from(b)).to_bits(),
            Val::Unit => panic!("a slot holds a value"),
        })
        .collect()
}

/// Level cruise at 20 m/s, 100 m up, every field then pushed by noise of
/// its own scale (wide enough to leave the envelope), with a reference
/// near it.
fn random_inputs(rng: &mut StdRng) -> (State, Reference) {
    let mut x = State {
        u: 19.7,
        w: 3.4,
        theta: 0.17,
        va: 20.0,
        alpha: 0.17,
        pd: -100.0,
        ..State::default()
    };
    let scaled = [
        (&mut x.pn, 500.0),
        (&mut x.pe, 500.0),
        (&mut x.pd, 100.0),
        (&mut x.u, 15.0),
        (&mut x.v, 5.0),
        (&mut x.w, 5.0),
        (&mut x.phi, 1.2),
        (&mut x.theta, 0.6),
        (&mut x.psi, 12.0),
        (&mut x.p, 2.0),
        (&mut x.q, 2.0),
        (&mut x.r, 2.0),
        (&mut x.va, 15.0),
        (&mut x.alpha, 0.4),
        (&mut x.beta, 0.3),
    ];
    for (field, scale) in scaled {
        *field += rng.gen_range(-scale..scale);
    }
    let mut r = Reference {
        position: [x.pn, x.pe, x.pd],
        velocity: [20.0, 0.0, 0.0],
        roll: 0.0,
        ..Reference::default()
    };
    for (field, scale) in r
        .position
        .iter_mut()
        .map(|f| (f, 50.0))
        .chain(r.velocity.iter_mut().map(|f| (f, 25.0)))
        .chain(r.acceleration.iter_mut().map(|f| (f, 5.0)))
        .chain([(&mut r.roll, 0.5)])
    {
        *field += rng.gen_range(-scale..scale);
    }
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
        let interp = Interpreted::from_program(p.clone());
        let memory = |c: &Interpreted| c.memory().to_vec();
        equal_to_evaluator::<f64, _>(&path, p, interp, memory, 40, 0xE7A1, 10);
    }
}

/// The same in f32: each program lowered in f32, the f32 interpreter (fed
/// through `Widened`, as the simulator flies it: inputs rounded once, the
/// command widened exactly) against the f32 evaluator, which rounds and
/// widens the same way.
#[test]
fn f32_interpreter_equals_the_plain_evaluator() {
    for path in corpus() {
        let p = program_in(&path, Precision::F32);
        let interp = Widened(Interpreted::<f32>::compile(p.clone()));
        let memory =
            |c: &Widened<Interpreted<f32>>| c.0.memory().iter().map(|&x| x as f64).collect();
        equal_to_evaluator::<f32, _>(&path, p, interp, memory, 20, 0xF32, 5);
    }
}

/// `interp` (reading its memory, widened, through `memory`) against the
/// evaluator of `p` in `T`, bit for bit, command and memory, over
/// `sequences` stateful sequences of 50 steps (reset at two of three) with
/// spoiled inputs, so the hold path runs more than `min_held` times.
fn equal_to_evaluator<T: Float, C: Controller>(
    path: &Path,
    p: Program,
    mut interp: C,
    memory: impl Fn(&C) -> Vec<f64>,
    sequences: usize,
    seed: u64,
    min_held: usize,
) {
    let mut eval = Evaluator::<T>::new(p);
    let mut rng = StdRng::seed_from_u64(seed ^ path.as_os_str().len() as u64);
    let mut held = 0;
    for seq in 0..sequences {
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
            let m: Vec<u64> = memory(&interp).iter().map(|x| x.to_bits()).collect();
            assert_eq!(
                memory_bits(eval.memory()),
                m,
                "{} sequence {seq} step {step}: memory",
                path.display()
            );
            next_inputs(&mut rng, &mut x, &mut r, &mut dt);
        }
    }
    assert!(
        held > min_held,
        "{}: the hold path ran {held} times",
        path.display()
    );
}
