//! Bench-only helper: fuzzylite (C++) behind a tiny C shim, to time fsmc's
//! fuzzy kernels side by side with it (issue 13). Built only when
//! `libfuzzylite-dev` is installed (`cfg(has_fuzzylite)`, set by build.rs);
//! otherwise [`Fuzzylite::new`] returns `None` and the bench says it skipped.

/// Which fuzzylite engine to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Takagi–Sugeno, constant consequents (the peaks), weighted average:
    /// fsmc's centre of average.
    WeightedAverage,
    /// Mamdani, min implication, max aggregation, centroid sampled at
    /// `resolution` points (fuzzylite's default is 1000).
    Centroid { resolution: i32 },
}

/// A fuzzylite engine for a one-input rule base with one rule per input term.
pub struct Fuzzylite {
    #[cfg(has_fuzzylite)]
    engine: *mut core::ffi::c_void,
}

#[cfg(has_fuzzylite)]
extern "C" {
    #[allow(clippy::too_many_arguments)]
    fn fsmc_fl_new(
        kind: i32,
        n: i32,
        input: *const f64,
        cons: *const f64,
        in_lo: f64,
        in_hi: f64,
        out_lo: f64,
        out_hi: f64,
        resolution: i32,
    ) -> *mut core::ffi::c_void;
    fn fsmc_fl_eval(engine: *mut core::ffi::c_void, x: f64) -> f64;
    fn fsmc_fl_free(engine: *mut core::ffi::c_void);
    fn fsmc_fl_from_fll(text: *const core::ffi::c_char, resolution: i32) -> *mut core::ffi::c_void;
    fn fsmc_fl_eval_engine(engine: *mut core::ffi::c_void, x: *const f64, n: i32) -> f64;
    fn fsmc_fl_free_engine(engine: *mut core::ffi::c_void);
}

/// An engine read from FLL text by fuzzylite's own importer (to check
/// `fsmc import` against the tool it imports from).
pub struct FllEngine {
    #[cfg(has_fuzzylite)]
    engine: *mut core::ffi::c_void,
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
            let engine = unsafe { fsmc_fl_from_fll(text.as_ptr(), resolution) };
            (!engine.is_null()).then_some(FllEngine { engine })
        }
        #[cfg(not(has_fuzzylite))]
        None
    }

    /// The first output at `inputs`, in the file's input order.
    #[allow(unused_variables)]
    pub fn eval(&mut self, inputs: &[f64]) -> f64 {
        #[cfg(has_fuzzylite)]
        {
            // SAFETY: a live engine from `fsmc_fl_from_fll`, `inputs.len()`
            // values behind the pointer, one thread (`&mut self`).
            unsafe { fsmc_fl_eval_engine(self.engine, inputs.as_ptr(), inputs.len() as i32) }
        }
        #[cfg(not(has_fuzzylite))]
        0.0
    }
}

impl Drop for FllEngine {
    fn drop(&mut self) {
        #[cfg(has_fuzzylite)]
        // SAFETY: freed once, here.
        unsafe {
            fsmc_fl_free_engine(self.engine)
        }
    }
}

impl Fuzzylite {
    /// True when the crate was built against fuzzylite.
    pub const AVAILABLE: bool = cfg!(has_fuzzylite);

    /// An engine for rules `input[i] → consequents[i]` on the given
    /// universes; `None` without fuzzylite (or if it refused the engine).
    #[allow(unused_variables)]
    pub fn new(
        kind: Kind,
        input: &[[f64; 3]],
        consequents: &[[f64; 3]],
        input_universe: (f64, f64),
        output_universe: (f64, f64),
    ) -> Option<Fuzzylite> {
        #[cfg(has_fuzzylite)]
        {
            if input.len() != consequents.len() {
                return None;
            }
            let (k, res) = match kind {
                Kind::WeightedAverage => (0, 0),
                Kind::Centroid { resolution } => (1, resolution),
            };
            // SAFETY: the shim reads 3·n doubles from each pointer, which the
            // slices hold, and copies them; it returns null on failure.
            let engine = unsafe {
                fsmc_fl_new(
                    k,
                    input.len() as i32,
                    input.as_ptr().cast(),
                    consequents.as_ptr().cast(),
                    input_universe.0,
                    input_universe.1,
                    output_universe.0,
                    output_universe.1,
                    res,
                )
            };
            if engine.is_null() {
                None
            } else {
                Some(Fuzzylite { engine })
            }
        }
        #[cfg(not(has_fuzzylite))]
        None
    }

    /// F(x) as fuzzylite computes it.
    #[allow(unused_variables)]
    pub fn eval(&mut self, x: f64) -> f64 {
        #[cfg(has_fuzzylite)]
        {
            // SAFETY: `engine` is a live engine from `fsmc_fl_new`, used by
            // one thread (`&mut self`).
            unsafe { fsmc_fl_eval(self.engine, x) }
        }
        #[cfg(not(has_fuzzylite))]
        0.0
    }
}

impl Drop for Fuzzylite {
    fn drop(&mut self) {
        #[cfg(has_fuzzylite)]
        // SAFETY: freed once, here.
        unsafe {
            fsmc_fl_free(self.engine)
        }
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
