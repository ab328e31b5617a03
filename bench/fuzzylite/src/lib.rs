//! Bench-only helper: fuzzylite (C++) behind a tiny C shim, to time fsmc's
//! fuzzy kernels side by side with it (issue 13: one input; issue 22: two
//! inputs, the 7 × 7 PD table [`pd`]) and to test fsmc against it. Built only when
//! `libfuzzylite-dev` is installed (`cfg(has_fuzzylite)`, set by build.rs);
//! otherwise [`Fuzzylite::new`] returns `None` and the bench says it skipped.

use fsmc_dsl::model::{Conjunction, Defuzzifier, RuleBase};

/// Which fuzzylite engine to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Takagi–Sugeno, constant consequents (the output terms' peaks),
    /// weighted average: fsmc's centre of average.
    WeightedAverage,
    /// Mamdani, min implication, max aggregation, centroid sampled at
    /// `resolution` points (fuzzylite's default is 1000).
    Centroid { resolution: i32 },
}

/// A fuzzylite engine built from a rule base of one or two inputs, one rule
/// per combination of input terms.
pub struct Fuzzylite {
    engine: Engine,
}

/// One input of [`Fuzzylite::with_rules`]: its triangles and its universe.
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    pub terms: &'a [[f64; 3]],
    pub universe: (f64, f64),
}

#[cfg(has_fuzzylite)]
extern "C" {
    #[allow(clippy::too_many_arguments)]
    fn fsmc_fl_new(
        kind: i32,
        conjunction: i32,
        n_inputs: i32,
        n_terms: *const i32,
        terms: *const f64,
        universes: *const f64,
        n_outputs: i32,
        outputs: *const f64,
        out_lo: f64,
        out_hi: f64,
        rules: *const i32,
        resolution: i32,
    ) -> *mut core::ffi::c_void;
    fn fsmc_fl_from_fll(text: *const core::ffi::c_char, resolution: i32) -> *mut core::ffi::c_void;
    fn fsmc_fl_eval_engine(engine: *mut core::ffi::c_void, x: *const f64, n: i32) -> f64;
    fn fsmc_fl_free_engine(engine: *mut core::ffi::c_void);
}

/// An `fl::Engine` owned on the Rust side: built by the shim from a rule
/// base or read from FLL text, evaluated and freed by the same functions.
#[cfg_attr(not(has_fuzzylite), allow(dead_code))]
struct Engine {
    #[cfg(has_fuzzylite)]
    ptr: *mut core::ffi::c_void,
}

impl Engine {
    #[cfg(has_fuzzylite)]
    fn from_ptr(ptr: *mut core::ffi::c_void) -> Option<Engine> {
        (!ptr.is_null()).then_some(Engine { ptr })
    }

    /// The first output at `inputs`, in the engine's input order.
    #[allow(unused_variables)]
    #[inline]
    fn eval(&mut self, inputs: &[f64]) -> f64 {
        #[cfg(has_fuzzylite)]
        {
            // SAFETY: a live engine from the shim, `inputs.len()` values
            // behind the pointer, one thread (`&mut self`).
            unsafe { fsmc_fl_eval_engine(self.ptr, inputs.as_ptr(), inputs.len() as i32) }
        }
        #[cfg(not(has_fuzzylite))]
        0.0
    }
}

impl Drop for Engine {
    fn drop(&mut self) {
        #[cfg(has_fuzzylite)]
        // SAFETY: freed once, here.
        unsafe {
            fsmc_fl_free_engine(self.ptr)
        }
    }
}

/// An engine read from FLL text by fuzzylite's own importer (to check
/// `fsmc import` against the tool it imports from).
pub struct FllEngine {
    engine: Engine,
}

impl FllEngine {
    /// fuzzylite's engine for `fll`, its integral defuzzifiers at
    /// `resolution` samples; `None` without fuzzylite or when it refuses
    /// the text.
    #[allow(unused_variables)]
    pub fn new(fll: &str, resolution: i32) -> Option<FllEngine> {
        #[cfg(has_fuzzylite)]
        {
            let text = std::ffi::CString::new(fll).ok()?;
            // SAFETY: a NUL-terminated string that outlives the call.
            let ptr = unsafe { fsmc_fl_from_fll(text.as_ptr(), resolution) };
            Engine::from_ptr(ptr).map(|engine| FllEngine { engine })
        }
        #[cfg(not(has_fuzzylite))]
        None
    }

    /// The first output at `inputs`, in the file's input order.
    pub fn eval(&mut self, inputs: &[f64]) -> f64 {
        self.engine.eval(inputs)
    }
}

impl Fuzzylite {
    /// True when the crate was built against fuzzylite.
    pub const AVAILABLE: bool = cfg!(has_fuzzylite);

    /// A one-input engine with rules `input[i] → consequents[i]` on the
    /// given universes; `None` without fuzzylite (or if it refused the
    /// engine).
    pub fn new(
        kind: Kind,
        input: &[[f64; 3]],
        consequents: &[[f64; 3]],
        input_universe: (f64, f64),
        output_universe: (f64, f64),
    ) -> Option<Fuzzylite> {
        if input.len() != consequents.len() {
            return None;
        }
        let rules: Vec<usize> = (0..input.len()).collect();
        let inputs = [Input {
            terms: input,
            universe: input_universe,
        }];
        let out = (consequents, output_universe);
        Fuzzylite::with_rules(kind, Conjunction::Min, &inputs, out, &rules)
    }

    /// The engine of a checked fsmc rule base (one or two inputs), its
    /// conjunction the rule base's `and`.
    pub fn from_rule_base(kind: Kind, rb: &RuleBase) -> Option<Fuzzylite> {
        let terms = |u: &fsmc_dsl::model::Universe| -> Vec<[f64; 3]> {
            u.terms.iter().map(|t| [t.a, t.b, t.c]).collect()
        };
        let (s, out) = (terms(&rb.input), terms(&rb.output));
        let r = rb.rate.as_ref().map(terms);
        let mut inputs = vec![Input {
            terms: &s,
            universe: (rb.input.range.min, rb.input.range.max),
        }];
        if let (Some(u), Some(r)) = (&rb.rate, &r) {
            inputs.push(Input {
                terms: r,
                universe: (u.range.min, u.range.max),
            });
        }
        let universe = (rb.output.range.min, rb.output.range.max);
        Fuzzylite::with_rules(kind, rb.and, &inputs, (&out, universe), &rb.rules)
    }

    /// An engine on one or two `inputs` whose rule for each combination of
    /// input terms (row-major, the first input's term outermost) has the
    /// output term `outputs.0[rules[k]]` on the output universe `outputs.1`.
    #[allow(unused_variables)]
    pub fn with_rules(
        kind: Kind,
        and: Conjunction,
        inputs: &[Input],
        outputs: (&[[f64; 3]], (f64, f64)),
        rules: &[usize],
    ) -> Option<Fuzzylite> {
        #[cfg(has_fuzzylite)]
        {
            let combinations: usize = inputs.iter().map(|i| i.terms.len()).product();
            if !(1..=2).contains(&inputs.len())
                || rules.len() != combinations
                || rules.iter().any(|&o| o >= outputs.0.len())
            {
                return None;
            }
            let n_terms: Vec<i32> = inputs.iter().map(|i| i.terms.len() as i32).collect();
            let terms: Vec<f64> = inputs
                .iter()
                .flat_map(|i| i.terms.iter().flatten())
                .copied()
                .collect();
            let universes: Vec<f64> = inputs
                .iter()
                .flat_map(|i| [i.universe.0, i.universe.1])
                .collect();
            let out: Vec<f64> = outputs.0.iter().flatten().copied().collect();
            let rules: Vec<i32> = rules.iter().map(|&o| o as i32).collect();
            let (k, res) = match kind {
                Kind::WeightedAverage => (0, 0),
                Kind::Centroid { resolution } => (1, resolution),
            };
            let conjunction = match and {
                Conjunction::Min => 0,
                Conjunction::Product => 1,
            };
            // SAFETY: the shim reads `n_inputs` term counts, 3 doubles per
            // term, 2 per universe, 3 per output term and one rule per
            // combination of input terms, all of which the vectors hold
            // (checked above), copies them and returns null on failure.
            let ptr = unsafe {
                fsmc_fl_new(
                    k,
                    conjunction,
                    inputs.len() as i32,
                    n_terms.as_ptr(),
                    terms.as_ptr(),
                    universes.as_ptr(),
                    outputs.0.len() as i32,
                    out.as_ptr(),
                    outputs.1 .0,
                    outputs.1 .1,
                    rules.as_ptr(),
                    res,
                )
            };
            Engine::from_ptr(ptr).map(|engine| Fuzzylite { engine })
        }
        #[cfg(not(has_fuzzylite))]
        None
    }

    /// F(x) of a one-input engine as fuzzylite computes it.
    #[inline]
    pub fn eval(&mut self, x: f64) -> f64 {
        self.engine.eval(&[x])
    }

    /// F(x, y) of a two-input engine as fuzzylite computes it.
    #[inline]
    pub fn eval2(&mut self, x: f64, y: f64) -> f64 {
        self.engine.eval(&[x, y])
    }
}

/// Seven evenly spaced triangles on [-1, 1] (thesis Table 4.1): the input
/// terms and, with identity rules, the consequents.
pub fn seven() -> Vec<[f64; 3]> {
    (0..7)
        .map(|i| {
            let b = -1.0 + i as f64 / 3.0;
            [b - 1.0 / 3.0, b, b + 1.0 / 3.0]
        })
        .collect()
}

/// The closed-form tables of [`seven`] with identity rules:
/// (centre of average, centroid over [-1, 1]).
pub fn seven_tables() -> (Vec<f64>, Vec<f64>) {
    use fsmc_codegen::closed_form::{build, Defuzz};
    let t = seven();
    let peaks: Vec<f64> = t.iter().map(|t| t[1]).collect();
    let coa = build(&t, -1.0, 1.0, Defuzz::CenterOfAverage { peaks: &peaks })
        .expect("the thesis rule base has a closed form");
    let centroid = build(
        &t,
        -1.0,
        1.0,
        Defuzz::Centroid {
            consequents: &t,
            lo: -1.0,
            hi: 1.0,
        },
    )
    .expect("the thesis rule base has a closed form");
    (coa, centroid)
}

/// The 7 × 7 PD table of docs/fuzzy.md (the rule base `pd` of
/// tests/ui/specs/fuzzy2.fsmc and the `law_fuzzy2_*` feature specs): seven
/// even complementary triangles on each of s, ṡ and u over [-1, 1], a table
/// monotone in each input and saturating in its corners. `and` and
/// `defuzzify` are filled in by [`pd`].
const PD: &str = "\
rulebase pd {
    input s in -1 .. 1 { NB NM NS ZE PS PM PB }
    input ds in -1 .. 1 { NB NM NS ZE PS PM PB }
    output u in -1 .. 1 { NB NM NS ZE PS PM PB }
    rules table {    // rows: s, columns: ds
      NB   NB   NB   NB   NM   NS   ZE
      NB   NB   NB   NM   NS   ZE   PS
      NB   NB   NM   NS   ZE   PS   PM
      NB   NM   NS   ZE   PS   PM   PB
      NM   NS   ZE   PS   PM   PB   PB
      NS   ZE   PS   PM   PB   PB   PB
      ZE   PS   PM   PB   PB   PB   PB
    }
    and AND
    defuzzify DEFUZZ
}
";

/// The checked rule base [`PD`] with the given `and` and defuzzifier.
pub fn pd(and: Conjunction, defuzzifier: Defuzzifier) -> RuleBase {
    let text = PD
        .replace(
            "AND",
            match and {
                Conjunction::Min => "min",
                Conjunction::Product => "product",
            },
        )
        .replace(
            "DEFUZZ",
            match defuzzifier {
                Defuzzifier::CenterOfAverage => "center_of_average",
                Defuzzifier::Centroid => "centroid",
            },
        );
    let loaded = fsmc_dsl::load_rule_base_str("pd.fsmc", &text)
        .unwrap_or_else(|r| panic!("the PD rule base checks:\n{}", r.render(false)));
    loaded.rule_bases.into_iter().next().expect("one rule base")
}

/// The compiled tables of [`pd`] as the code generator builds them
/// (`fsmc_codegen::closed_form2`): product / centre of average (the table
/// of `fuzzy::bilinear`) and min / centroid (the table of
/// `fuzzy::rule_cells`).
pub fn pd_tables() -> (Vec<f64>, Vec<f64>) {
    use fsmc_codegen::closed_form2::{build, Table2};
    let coa = match build(&pd(Conjunction::Product, Defuzzifier::CenterOfAverage)) {
        Ok(Table2::Bilinear(t)) => t,
        other => panic!("product / centre of average is bilinear: {other:?}"),
    };
    let centroid = match build(&pd(Conjunction::Min, Defuzzifier::Centroid)) {
        Ok(Table2::RuleCells(t)) => t,
        other => panic!("min / centroid is a table of rule cells: {other:?}"),
    };
    (coa, centroid)
}
