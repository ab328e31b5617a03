//! Generated code (through the `controller!` macro) ≡ interpreter, bit for
//! bit, on every shipped spec: random stateful sequences (≥ 100 000 steps per
//! spec, with bad inputs mixed in so the hold path runs), a whole closed-loop
//! flight on the full plant, and a property test that garbage inputs always
//! give finite commands within limits.
use fsmc_codegen::Interpreted;
use fsmc_dsl::model::Model;
use fsmc_runtime::{Command, Controller, Reference, State, Widened};
use fsmc_tests::repo_root;
use proptest::prelude::*;
use rand::{rngs::StdRng, Rng, SeedableRng};

/// Each spec's generated controller, in f64 (module `$m`) and in f32
/// (module `in_f32::$m`, `precision = f32`), and [`specs`] / [`specs_f32`]:
/// (stem or path, constructor) of each, in the order listed (the shipped
/// specs first, in `fsmc_tests::controller_specs` order, then the test-only
/// ones).
macro_rules! generated {
    ($($m:ident $path:tt $stem:tt $ty:ident;)*) => {
        $(mod $m {
            fsmc_macros::controller!($path);
        })*
        mod in_f32 {
            $(pub mod $m {
                fsmc_macros::controller!($path, precision = f32);
            })*
        }

        fn all_specs() -> Vec<(&'static str, Make)> {
            vec![$(($stem, || Box::new($m::$ty::new()))),*]
        }

        /// Every spec of [`specs`] generated in f32, each flown through
        /// `Widened` (inputs rounded to f32 once, the command widened
        /// exactly), in the same order.
        fn specs_f32() -> Vec<(&'static str, Make)> {
            vec![$(($stem, || Box::new(Widened(in_f32::$m::$ty::new())))),*]
        }
    };
}

generated! {
    fsmc "../specs/aerosonde_fsmc.fsmc" "aerosonde_fsmc" AerosondeFsmc;
    fsmc_pd "../specs/aerosonde_fsmc_pd.fsmc" "aerosonde_fsmc_pd" AerosondeFsmcPd;
    fsmc_pd_tuned "../specs/aerosonde_fsmc_pd_tuned.fsmc" "aerosonde_fsmc_pd_tuned" AerosondeFsmcPdTuned;
    fsmc_thesis "../specs/aerosonde_fsmc_thesis.fsmc" "aerosonde_fsmc_thesis" AerosondeFsmcThesis;
    smc "../specs/aerosonde_smc.fsmc" "aerosonde_smc" AerosondeSmc;
    smc_tanh "../specs/aerosonde_smc_tanh.fsmc" "aerosonde_smc_tanh" AerosondeSmcTanh;
    smc_tanh_thesis "../specs/aerosonde_smc_tanh_thesis.fsmc" "aerosonde_smc_tanh_thesis" AerosondeSmcTanhThesis;
    smc_tanh_tuned "../specs/aerosonde_smc_tanh_tuned.fsmc" "aerosonde_smc_tanh_tuned" AerosondeSmcTanhTuned;
    smc_thesis "../specs/aerosonde_smc_thesis.fsmc" "aerosonde_smc_thesis" AerosondeSmcThesis;
    j3cub "../specs/j3cub_fsmc.fsmc" "j3cub_fsmc" J3cubFsmc;
    ultrastick "../specs/ultrastick_fsmc.fsmc" "ultrastick_fsmc" UltrastickFsmc;
    // Test-only: model compensation, trajectory roll, raw references, centroid, sat.
    compensated "ui/specs/compensated.fsmc" "tests/ui/specs/compensated.fsmc" CompensatedVariant;
    // Test-only: integral surfaces, input filters and rate limits on the thesis allocation.
    features "ui/specs/features.fsmc" "tests/ui/specs/features.fsmc" FeaturesVariant;
    // Test-only: two-input rule bases on (s, ṡ): min/centroid (rule_cells,
    // the closed-form centroid over its complementary output partition),
    // product/centre of average (bilinear), overlapping terms (rule_cells).
    fuzzy2 "ui/specs/fuzzy2.fsmc" "tests/ui/specs/fuzzy2.fsmc" AerosondeFsmcPdTest;
    fuzzy2_coa "../codegen/tests/features/law_fuzzy2_center_of_average.fsmc" "codegen/tests/features/law_fuzzy2_center_of_average.fsmc" LawFuzzy2CenterOfAverage;
    fuzzy2_overlap "../codegen/tests/features/law_fuzzy2_overlap.fsmc" "codegen/tests/features/law_fuzzy2_overlap.fsmc" LawFuzzy2Overlap;
}

pub(crate) type Make = fn() -> Box<dyn Controller>;

/// Every shipped controller spec (by stem) and the test-only variants (by
/// path from the repository root), each with its generated code.
pub(crate) fn specs() -> Vec<(&'static str, Make)> {
    let list = all_specs();
    // Fail when a spec is shipped without being covered here.
    let shipped: Vec<String> = fsmc_tests::controller_specs()
        .into_iter()
        .map(|(s, _)| s)
        .collect();
    let covered: Vec<String> = list
        .iter()
        .map(|(s, _)| s.to_string())
        .filter(|s| !s.ends_with(".fsmc"))
        .collect();
    assert_eq!(shipped, covered, "add every shipped spec to this test");
    list
}

/// The f32 interpreter of a spec, flown as an f64 controller.
fn interpreted_f32(m: &Model) -> Widened<Interpreted<f32>> {
    Widened(Interpreted::<f32>::new_in(m).unwrap())
}

pub(crate) fn model(stem: &str) -> Model {
    let rel = if stem.ends_with(".fsmc") {
        stem.to_string()
    } else {
        format!("specs/{stem}.fsmc")
    };
    fsmc_codegen::load_spec_at(&repo_root(), &rel).unwrap()
}

pub(crate) fn bits(c: &Command) -> Vec<u64> {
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

/// A plausible flight state around 20 m/s cruise, widened to the envelope
/// edges and beyond.
pub(crate) fn random_state(rng: &mut StdRng) -> State {
    let va: f64 = rng.gen_range(5.0..40.0);
    let alpha: f64 = rng.gen_range(-0.4..0.6);
    let beta: f64 = rng.gen_range(-0.3..0.3);
    State {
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
    }
}

pub(crate) fn random_reference(rng: &mut StdRng, x: &State) -> Reference {
    Reference {
        position: [
            x.pn + rng.gen_range(-50.0..50.0),
            x.pe + rng.gen_range(-50.0..50.0),
            x.pd + rng.gen_range(-20.0..20.0),
        ],
        velocity: [
            rng.gen_range(-25.0..25.0),
            rng.gen_range(-25.0..25.0),
            rng.gen_range(-3.0..3.0),
        ],
        acceleration: [
            rng.gen_range(-5.0..5.0),
            rng.gen_range(-5.0..5.0),
            rng.gen_range(-2.0..2.0),
        ],
        roll: rng.gen_range(-0.5..0.5),
    }
}

/// Small random walk of the state, so filters and memory see a trajectory.
pub(crate) fn drift(rng: &mut StdRng, x: &mut State, dt: f64) {
    x.pn += x.u * dt;
    x.pd += rng.gen_range(-0.05..0.05);
    x.phi += x.p * dt;
    x.theta += x.q * dt;
    x.psi += x.r * dt + rng.gen_range(-0.01..0.01);
    x.p = (x.p + rng.gen_range(-0.05..0.05)).clamp(-3.0, 3.0);
    x.q = (x.q + rng.gen_range(-0.05..0.05)).clamp(-3.0, 3.0);
    x.r = (x.r + rng.gen_range(-0.05..0.05)).clamp(-3.0, 3.0);
    x.va = (x.va + rng.gen_range(-0.2..0.2)).clamp(3.0, 45.0);
}

/// Occasionally spoil one input (NaN, ±inf, absurd, bad dt).
pub(crate) fn spoil(rng: &mut StdRng, x: &mut State, r: &mut Reference, dt: &mut f64) {
    let bad = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e12,
        0.0,
        -1.0,
    ];
    let v = bad[rng.gen_range(0..bad.len())];
    match rng.gen_range(0..6) {
        0 => x.phi = v,
        1 => x.va = v,
        2 => r.position[rng.gen_range(0..3)] = v,
        3 => *dt = v,
        4 => x.q = v,
        _ => r.roll = v,
    }
}

#[test]
fn generated_equals_interpreter_bit_for_bit() {
    for (stem, make) in specs() {
        let m = model(stem);
        let interp = Interpreted::new(&m).unwrap();
        random_sequences(stem, Box::new(interp), make(), 1000, 0xF5AC);
    }
}

/// The same in f32: generated f32 code ≡ the f32 interpreter (a third of
/// the sequences: the f64 test above covers the sequence generator).
#[test]
fn generated_f32_equals_f32_interpreter_bit_for_bit() {
    for (stem, make) in specs_f32() {
        let m = model(stem);
        random_sequences(stem, Box::new(interpreted_f32(&m)), make(), 300, 0xF32);
    }
}

/// `sequences` random stateful sequences of 120 steps (with spoiled inputs
/// so the hold path runs), `interp` and `gen` compared bit for bit.
fn random_sequences(
    stem: &str,
    mut interp: Box<dyn Controller>,
    mut gen: Box<dyn Controller>,
    sequences: usize,
    seed: u64,
) {
    let mut rng = StdRng::seed_from_u64(seed ^ stem.len() as u64);
    let length = 120;
    let (mut steps, mut held) = (0usize, 0usize);
    for seq in 0..sequences {
        interp.reset();
        gen.reset();
        let mut x = random_state(&mut rng);
        let mut r = random_reference(&mut rng, &x);
        for k in 0..length {
            let mut dt = if rng.gen_bool(0.5) {
                0.001
            } else {
                rng.gen_range(1e-4..0.2)
            };
            drift(&mut rng, &mut x, dt);
            if k % 10 == 0 {
                r = random_reference(&mut rng, &x);
            }
            let (mut xs, mut rs) = (x, r);
            if rng.gen_bool(0.03) {
                spoil(&mut rng, &mut xs, &mut rs, &mut dt);
            }
            let a = interp.step(&xs, &rs, dt);
            let b = gen.step(&xs, &rs, dt);
            assert_eq!(
                bits(&a),
                bits(&b),
                "{stem}: sequence {seq} step {k} differs\ninterp {a:?}\ngen    {b:?}\nstate {xs:?}\nref {rs:?} dt {dt}"
            );
            steps += 1;
            held += a.held as usize;
        }
    }
    assert!(steps >= sequences * length);
    assert!(
        held > sequences / 10 && held < steps / 10,
        "{stem}: hold path exercised {held} times"
    );
}

/// Runs generated and interpreted side by side inside a closed loop and
/// records the first difference.
struct Twin {
    gen: Box<dyn Controller>,
    interp: Box<dyn Controller>,
    steps: usize,
    first_diff: Option<(usize, Command, Command)>,
}

impl Controller for Twin {
    fn step(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        let a = self.interp.step(x, r, dt);
        let b = self.gen.step(x, r, dt);
        if self.first_diff.is_none() && bits(&a) != bits(&b) {
            self.first_diff = Some((self.steps, a, b));
        }
        self.steps += 1;
        b
    }
    fn reset(&mut self) {
        self.gen.reset();
        self.interp.reset();
    }
}

#[test]
fn closed_loop_flight_is_bit_identical() {
    for (stem, make) in specs() {
        let interp = Interpreted::new(&model(stem)).unwrap();
        closed_loop_twin(stem, Box::new(interp), make());
    }
}

#[test]
fn closed_loop_f32_flight_is_bit_identical() {
    for (stem, make) in specs_f32() {
        closed_loop_twin(stem, Box::new(interpreted_f32(&model(stem))), make());
    }
}

/// A tnl flight on the full plant with `interp` and `gen` side by side.
fn closed_loop_twin(stem: &str, interp: Box<dyn Controller>, gen: Box<dyn Controller>) {
    use fsmc_runtime::Limits;
    use fsmc_sim::plant::Aircraft;
    use fsmc_sim::scenario::{fly, Scenario};
    let mut twin = Twin {
        gen,
        interp,
        steps: 0,
        first_diff: None,
    };
    let scenario = Scenario::by_name("tnl", None, Aircraft::aerosonde()).unwrap();
    let flight = fly(&mut twin, &scenario, &Limits::thesis());
    assert!(twin.steps > 1000, "{stem}: only {} steps flown", twin.steps);
    assert!(twin.first_diff.is_none(), "{stem}: {:?}", twin.first_diff);
    eprintln!(
        "{stem}: {} closed-loop steps identical (completed: {})",
        twin.steps,
        flight.completed()
    );
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0..100.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => any::<f64>(),
        1 => prop_oneof![Just(1e308), Just(-1e308), Just(1e-308), Just(5e-324)],
    ]
}

/// Finite and within the spec's limits (an f32 controller's too: its
/// limits are rounded inward, docs/precision.md).
fn within(c: &Command, m: &Model) -> bool {
    let l = &m.limits;
    let all_finite = [c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t]
        .iter()
        .chain(&c.surfaces)
        .chain(&c.attitude_reference)
        .all(|v| v.is_finite());
    all_finite
        && l.thrust.contains(c.thrust)
        && l.aileron.contains(c.delta_a)
        && l.elevator.contains(c.delta_e)
        && l.rudder.contains(c.delta_r)
        && (0.0..=1.0).contains(&c.delta_t)
}

/// Every spec of [`specs`] checked and lowered once for the whole property
/// test (its 2000 cases each run three steps; parsing, checking and lowering
/// per case cost more than the steps).
fn checked_and_lowered() -> &'static [(Model, Interpreted)] {
    static ONCE: std::sync::OnceLock<Vec<(Model, Interpreted)>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        specs()
            .iter()
            .map(|(stem, _)| {
                let m = model(stem);
                let interp = Interpreted::new(&m).unwrap();
                (m, interp)
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]
    #[test]
    fn garbage_in_finite_and_limited_out(
        xs in proptest::collection::vec(any_f64(), 15),
        rs in proptest::collection::vec(any_f64(), 10),
        dts in proptest::collection::vec(any_f64(), 3),
        which in 0usize..7,
    ) {
        let (stem, make) = specs()[which];
        let (m, prototype) = &checked_and_lowered()[which];
        let mut interp = prototype.clone();
        let mut gen = make();
        // The same spec in f32: finite and within the exact limits too.
        let mut gen32 = specs_f32()[which].1();
        let x = State::from_array(xs[..12].try_into().unwrap(), xs[12], xs[13], xs[14]);
        let r = Reference {
            position: [rs[0], rs[1], rs[2]],
            velocity: [rs[3], rs[4], rs[5]],
            acceleration: [rs[6], rs[7], rs[8]],
            roll: rs[9],
        };
        // Several steps so the garbage also reaches the memory paths.
        for &dt in &dts {
            let a = interp.step(&x, &r, dt);
            let b = gen.step(&x, &r, dt);
            prop_assert_eq!(bits(&a), bits(&b));
            prop_assert!(within(&a, m), "{}: {:?}", stem, a);
            let c = gen32.step(&x, &r, dt);
            prop_assert!(within(&c, m), "{} in f32: {:?}", stem, c);
        }
    }
}
