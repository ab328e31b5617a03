//! One fuzzy evaluation, fsmc side by side with fuzzylite (when it is
//! installed: `apt-get install -y libfuzzylite-dev`), in one run; prints
//! medians and the ratios.
//!
//! * One input (issue 13): the thesis's seven-term rule base (Table 4.1,
//!   triangles, identity rules): fsmc's closed form as generated code runs
//!   it (a `const` table, benches/tables.rs) and as the interpreter runs it
//!   (a runtime slice), its exact sweeps, fuzzylite.
//! * Two inputs (issue 22): the 7 × 7 PD table on (s, ṡ) (`pd`, src/lib.rs):
//!   product AND and centre of average (`fuzzy::bilinear`), min AND and the
//!   exact centroid (`fuzzy::rule_cells`: the closed form over the
//!   complementary output partition), each as generated code and from a
//!   slice; the same cells replaying the sweep's operations (the kernel
//!   before the closed form, bit for bit the sweep: "sweep-exact"); the
//!   sweeps over all 49 rules they compute (`fsmc eval`'s evaluation),
//!   fuzzylite on the same rule base.
//!
//! `CARGO_TARGET_DIR=… cargo bench -p fsmc-fuzzylite-bench --bench fuzzy -- --warm-up-time 1 --measurement-time 3`
use std::hint::black_box;

use criterion::{criterion_group, Criterion};
use fsmc_dsl::model::{Conjunction, Defuzzifier};
use fsmc_fuzzylite_bench::{pd, pd_tables, seven, seven_tables, Fuzzylite, Kind};
use fsmc_runtime::fuzzy;

mod tables;
use tables::{PD_BILINEAR, PD_RULE_CELLS, SEVEN_CENTRE_OF_AVERAGE, SEVEN_CENTROID};

/// [`PD_RULE_CELLS`] with the sweep's centroid (defuzz 1) instead of the
/// closed form (defuzz 2): the cells replaying the reference sweep's
/// operations, bit for bit, as generated code ran them before.
const PD_RULE_CELLS_SWEEP: [f64; PD_RULE_CELLS.len()] = {
    let mut t = PD_RULE_CELLS;
    t[1] = 1.0;
    t
};

const GEN_COA: &str = "fsmc generated code, centre of average";
const GEN_CENTROID: &str = "fsmc generated code, centroid (exact)";
const SLICE_COA: &str = "fsmc closed form (slice), centre of average";
const SLICE_CENTROID: &str = "fsmc closed form (slice), centroid (exact)";
const SWEEP_COA: &str = "fsmc sweep, centre of average";
const SWEEP_CENTROID: &str = "fsmc sweep, centroid (exact)";
const FL_WA: &str = "fuzzylite, weighted average (TSK)";
const FL_CENTROID: &str = "fuzzylite, Mamdani centroid (1000 samples)";

const GEN2_COA: &str = "fsmc generated code, product / centre of average (bilinear)";
const GEN2_CENTROID: &str = "fsmc generated code, min / centroid (exact, closed form)";
const GEN2_CENTROID_SWEEP: &str = "fsmc generated code, min / centroid (sweep-exact cells)";
const SLICE2_COA: &str = "fsmc table (slice), product / centre of average";
const SLICE2_CENTROID: &str = "fsmc table (slice), min / centroid (exact)";
const SWEEP2_COA: &str = "fsmc sweep of 49 rules, product / centre of average";
const SWEEP2_CENTROID: &str = "fsmc sweep of 49 rules, min / centroid (exact)";
const FL2_WA: &str = "fuzzylite, TSK weighted average, product AND";
const FL2_CENTROID: &str = "fuzzylite, Mamdani min/max centroid (1000 samples)";
const FL2_CENTROID_HIGH: &str = "fuzzylite, Mamdani min/max centroid (10000 samples)";

/// fuzzylite's default centroid resolution, and the high one of the
/// two-input comparison (its sampling error 100 times smaller).
const DEFAULT_RESOLUTION: i32 = 1000;
const HIGH_RESOLUTION: i32 = 10_000;

/// 1024 inputs spread over [-1, 1] (no two neighbours in one piece).
fn inputs() -> Vec<f64> {
    (0..1024)
        .map(|k| -1.0 + 2.0 * ((k as f64 * 0.618_033_988_749_894_9) % 1.0))
        .collect()
}

/// 1024 points spread over [-1, 1]² (the R2 low-discrepancy sequence of the
/// plastic number): consecutive points are never in one cell of the 6 × 6
/// grid of term peaks (asserted), so the cell search cannot be predicted.
fn inputs2() -> Vec<(f64, f64)> {
    const G: f64 = 1.324_717_957_244_746;
    let (a, b) = (1.0 / G, 1.0 / (G * G));
    let v: Vec<(f64, f64)> = (0..1024)
        .map(|k| {
            let k = k as f64;
            (
                -1.0 + 2.0 * ((0.5 + a * k) % 1.0),
                -1.0 + 2.0 * ((0.5 + b * k) % 1.0),
            )
        })
        .collect();
    let cell = |(x, y): (f64, f64)| (((x + 1.0) * 3.0) as i32, ((y + 1.0) * 3.0) as i32);
    for k in 0..v.len() {
        let next = v[(k + 1) % v.len()];
        assert_ne!(
            cell(v[k]),
            cell(next),
            "points {k} and {} share a cell",
            k + 1
        );
    }
    v
}

/// A contender: its evaluation at (x, y) (one-input cases ignore y) and
/// the case whose values it is compared with.
struct Case {
    name: &'static str,
    reference: &'static str,
    eval: Box<dyn FnMut(f64, f64) -> f64>,
}

fn case(
    name: &'static str,
    reference: &'static str,
    eval: impl FnMut(f64, f64) -> f64 + 'static,
) -> Case {
    Case {
        name,
        reference,
        eval: Box::new(eval),
    }
}

fn cases() -> Vec<Case> {
    let t = seven();
    let peaks: Vec<f64> = t.iter().map(|t| t[1]).collect();
    let (coa, cen) = seven_tables();
    let (t1, t2) = (t.clone(), t.clone());
    let mut v: Vec<Case> = vec![
        case(GEN_COA, SWEEP_COA, |x, _| {
            fuzzy::closed_form(x, &SEVEN_CENTRE_OF_AVERAGE)
        }),
        case(GEN_CENTROID, SWEEP_CENTROID, |x, _| {
            fuzzy::closed_form(x, &SEVEN_CENTROID)
        }),
        case(SLICE_COA, SWEEP_COA, move |x, _| {
            fuzzy::closed_form(x, &coa)
        }),
        case(SLICE_CENTROID, SWEEP_CENTROID, move |x, _| {
            fuzzy::closed_form(x, &cen)
        }),
        case(SWEEP_COA, SWEEP_COA, move |x, _| {
            fuzzy::center_of_average(x, &t1, &peaks)
        }),
        case(SWEEP_CENTROID, SWEEP_CENTROID, move |x, _| {
            fuzzy::centroid(x, &t2, &t2, -1.0, 1.0)
        }),
    ];
    let u = (-1.0, 1.0);
    if let Some(mut f) = Fuzzylite::new(Kind::WeightedAverage, &t, &t, u, u) {
        v.push(case(FL_WA, SWEEP_COA, move |x, _| f.eval(x)));
    }
    let centroid = Kind::Centroid {
        resolution: DEFAULT_RESOLUTION,
    };
    if let Some(mut f) = Fuzzylite::new(centroid, &t, &t, u, u) {
        v.push(case(FL_CENTROID, SWEEP_CENTROID, move |x, _| f.eval(x)));
    }
    v
}

fn cases2() -> Vec<Case> {
    let (coa, cen) = pd_tables();
    let rb_coa = pd(Conjunction::Product, Defuzzifier::CenterOfAverage);
    let rb_cen = pd(Conjunction::Min, Defuzzifier::Centroid);
    let mut v: Vec<Case> = vec![
        case(GEN2_COA, SWEEP2_COA, |x, y| {
            fuzzy::bilinear(x, y, &PD_BILINEAR)
        }),
        case(GEN2_CENTROID, SWEEP2_CENTROID, |x, y| {
            fuzzy::rule_cells(x, y, &PD_RULE_CELLS)
        }),
        case(GEN2_CENTROID_SWEEP, SWEEP2_CENTROID, |x, y| {
            fuzzy::rule_cells(x, y, &PD_RULE_CELLS_SWEEP)
        }),
        case(SLICE2_COA, SWEEP2_COA, move |x, y| {
            fuzzy::bilinear(x, y, &coa)
        }),
        case(SLICE2_CENTROID, SWEEP2_CENTROID, move |x, y| {
            fuzzy::rule_cells(x, y, &cen)
        }),
    ];
    let (a, b) = (rb_coa.clone(), rb_cen.clone());
    v.push(case(SWEEP2_COA, SWEEP2_COA, move |x, y| {
        fsmc_dsl::fuzzy::eval2(&a, x, y)
    }));
    v.push(case(SWEEP2_CENTROID, SWEEP2_CENTROID, move |x, y| {
        fsmc_dsl::fuzzy::eval2(&b, x, y)
    }));
    // Centre of average reads only the consequents' peaks: a zero-order
    // Takagi–Sugeno engine with each output term a constant at that peak,
    // the product as its conjunction and the weighted average computes the
    // same Σ w c / Σ w (no aggregation: one activated term per rule that
    // fires), exactly, with no sampling; fuzzylite's other defuzzifiers
    // (Mamdani centroid, bisector, maxima) compute something else. So this
    // is the like-for-like engine, as for one input.
    if let Some(mut f) = Fuzzylite::from_rule_base(Kind::WeightedAverage, &rb_coa) {
        v.push(case(FL2_WA, SWEEP2_COA, move |x, y| f.eval2(x, y)));
    }
    for (name, resolution) in [
        (FL2_CENTROID, DEFAULT_RESOLUTION),
        (FL2_CENTROID_HIGH, HIGH_RESOLUTION),
    ] {
        if let Some(mut f) = Fuzzylite::from_rule_base(Kind::Centroid { resolution }, &rb_cen) {
            v.push(case(name, SWEEP2_CENTROID, move |x, y| f.eval2(x, y)));
        }
    }
    v
}

fn bench(c: &mut Criterion) {
    let xs = inputs();
    let t = seven();
    let peaks: Vec<f64> = t.iter().map(|t| t[1]).collect();
    let (coa, cen) = seven_tables();
    println!(
        "closed form tables: centre of average {} pieces, centroid {} pieces",
        coa[0], cen[0]
    );
    let mut g = c.benchmark_group("fuzzy_eval_7_terms");
    let mut k = 0usize;
    g.bench_function(GEN_COA, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), &SEVEN_CENTRE_OF_AVERAGE)
        })
    });
    g.bench_function(GEN_CENTROID, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), &SEVEN_CENTROID)
        })
    });
    g.bench_function(SLICE_COA, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), black_box(&coa))
        })
    });
    g.bench_function(SLICE_CENTROID, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), black_box(&cen))
        })
    });
    g.bench_function(SWEEP_COA, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::center_of_average(black_box(xs[k & 1023]), black_box(&t), &peaks)
        })
    });
    g.bench_function(SWEEP_CENTROID, |b| {
        b.iter(|| {
            k += 1;
            fuzzy::centroid(black_box(xs[k & 1023]), black_box(&t), &t, -1.0, 1.0)
        })
    });
    let u = (-1.0, 1.0);
    if let Some(mut f) = Fuzzylite::new(Kind::WeightedAverage, &t, &t, u, u) {
        g.bench_function(FL_WA, |b| {
            b.iter(|| {
                k += 1;
                f.eval(black_box(xs[k & 1023]))
            })
        });
    }
    let centroid = Kind::Centroid {
        resolution: DEFAULT_RESOLUTION,
    };
    if let Some(mut f) = Fuzzylite::new(centroid, &t, &t, u, u) {
        g.bench_function(FL_CENTROID, |b| {
            b.iter(|| {
                k += 1;
                f.eval(black_box(xs[k & 1023]))
            })
        });
    }
    g.finish();
    bench2(c);
}

/// The two-input group: generated code calls the kernels on its `const`
/// tables directly, as here; the rest through a slice or an engine.
fn bench2(c: &mut Criterion) {
    let ps = inputs2();
    let (coa, cen) = pd_tables();
    println!(
        "PD tables: bilinear {} numbers, rule cells {} numbers",
        coa.len(),
        cen.len()
    );
    let mut g = c.benchmark_group("fuzzy_eval_7x7_pd");
    let mut k = 0usize;
    let mut at = || {
        k += 1;
        black_box(ps[k & 1023])
    };
    g.bench_function(GEN2_COA, |b| {
        b.iter(|| {
            let (x, y) = at();
            fuzzy::bilinear(x, y, &PD_BILINEAR)
        })
    });
    g.bench_function(GEN2_CENTROID, |b| {
        b.iter(|| {
            let (x, y) = at();
            fuzzy::rule_cells(x, y, &PD_RULE_CELLS)
        })
    });
    g.bench_function(GEN2_CENTROID_SWEEP, |b| {
        b.iter(|| {
            let (x, y) = at();
            fuzzy::rule_cells(x, y, &PD_RULE_CELLS_SWEEP)
        })
    });
    g.bench_function(SLICE2_COA, |b| {
        b.iter(|| {
            let (x, y) = at();
            fuzzy::bilinear(x, y, black_box(&coa))
        })
    });
    g.bench_function(SLICE2_CENTROID, |b| {
        b.iter(|| {
            let (x, y) = at();
            fuzzy::rule_cells(x, y, black_box(&cen))
        })
    });
    let rb_coa = pd(Conjunction::Product, Defuzzifier::CenterOfAverage);
    let rb_cen = pd(Conjunction::Min, Defuzzifier::Centroid);
    g.bench_function(SWEEP2_COA, |b| {
        b.iter(|| {
            let (x, y) = at();
            fsmc_dsl::fuzzy::eval2(black_box(&rb_coa), x, y)
        })
    });
    g.bench_function(SWEEP2_CENTROID, |b| {
        b.iter(|| {
            let (x, y) = at();
            fsmc_dsl::fuzzy::eval2(black_box(&rb_cen), x, y)
        })
    });
    if let Some(mut f) = Fuzzylite::from_rule_base(Kind::WeightedAverage, &rb_coa) {
        g.bench_function(FL2_WA, |b| {
            b.iter(|| {
                let (x, y) = at();
                f.eval2(x, y)
            })
        });
    }
    for (name, resolution) in [
        (FL2_CENTROID, DEFAULT_RESOLUTION),
        (FL2_CENTROID_HIGH, HIGH_RESOLUTION),
    ] {
        if let Some(mut f) = Fuzzylite::from_rule_base(Kind::Centroid { resolution }, &rb_cen) {
            g.bench_function(name, |b| {
                b.iter(|| {
                    let (x, y) = at();
                    f.eval2(x, y)
                })
            });
        }
    }
    g.finish();
}

/// Agreement with each case's reference over `points`, then medians of
/// alternating rounds in thread CPU time (so machine load hits every case
/// alike), then `pairs` as "a is N× faster than b".
fn summary(title: &str, points: &[(f64, f64)], mut cases: Vec<Case>, pairs: &[(&str, &str)]) {
    let index = |cases: &[Case], name: &str| cases.iter().position(|c| c.name == name);
    let mut worst = vec![0.0f64; cases.len()];
    for &(x, y) in points {
        let v: Vec<f64> = cases.iter_mut().map(|c| (c.eval)(x, y)).collect();
        for (i, vi) in v.iter().enumerate() {
            let r = index(&cases, cases[i].reference).expect("the references are always cases");
            worst[i] = worst[i].max((vi - v[r]).abs());
        }
    }
    let rounds = 31;
    let mut ns: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    assert_eq!(points.len(), 1024, "indexed by `k & 1023`");
    for _ in 0..rounds {
        for (i, c) in cases.iter_mut().enumerate() {
            let reps = if c.name.contains("10000 samples") {
                200
            } else if c.name.contains("Mamdani") {
                2_000
            } else {
                50_000
            };
            let t = thread_cpu_ns();
            for k in 0..reps {
                let (x, y) = black_box(points[k & 1023]);
                black_box((c.eval)(x, y));
            }
            ns[i].push((thread_cpu_ns() - t) / reps as f64);
        }
    }
    let med: Vec<f64> = ns
        .iter_mut()
        .map(|s| {
            s.sort_by(|a, b| a.total_cmp(b));
            s[s.len() / 2]
        })
        .collect();
    println!("{title}, medians of {rounds} alternating rounds, thread CPU time:");
    for (i, c) in cases.iter().enumerate() {
        let against = if c.name == c.reference {
            String::new()
        } else {
            format!("   max |F - exact sweep| = {:.1e}", worst[i])
        };
        println!("  {:<60} {:>10.1} ns{against}", c.name, med[i]);
    }
    for &(fast, slow) in pairs {
        if let (Some(a), Some(b)) = (index(&cases, fast), index(&cases, slow)) {
            println!("  {fast} is {:.0}x faster than {slow}", med[b] / med[a]);
        }
    }
}

fn ratio_summary() {
    if !Fuzzylite::AVAILABLE {
        println!("fuzzylite not found, skipped (apt-get install -y libfuzzylite-dev)");
    }
    let xs: Vec<(f64, f64)> = inputs().into_iter().map(|x| (x, 0.0)).collect();
    summary(
        "fuzzy evaluation, 7 terms",
        &xs,
        cases(),
        &[
            (GEN_COA, SLICE_COA),
            (GEN_CENTROID, SLICE_CENTROID),
            (GEN_COA, SWEEP_COA),
            (GEN_CENTROID, SWEEP_CENTROID),
            (GEN_COA, FL_WA),
            (GEN_CENTROID, FL_CENTROID),
        ],
    );
    summary(
        "fuzzy evaluation, two inputs, 7 x 7 PD table",
        &inputs2(),
        cases2(),
        &[
            (GEN2_COA, SLICE2_COA),
            (GEN2_CENTROID, SLICE2_CENTROID),
            (GEN2_CENTROID, GEN2_CENTROID_SWEEP),
            (GEN2_COA, SWEEP2_COA),
            (GEN2_CENTROID, SWEEP2_CENTROID),
            (GEN2_COA, FL2_WA),
            (GEN2_CENTROID, FL2_CENTROID),
            (GEN2_CENTROID, FL2_CENTROID_HIGH),
        ],
    );
}

/// CPU time of this thread [ns]: on a shared, oversubscribed machine the
/// wall clock also counts the time other processes ran.
fn thread_cpu_ns() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec, which `t` is.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 * 1e9 + t.tv_nsec as f64
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratio_summary();
}
