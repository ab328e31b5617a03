//! One fuzzy evaluation of the thesis's seven-term rule base (Table 4.1, one
//! input, triangles, identity rules): fsmc's closed form (issue 13) as
//! generated code runs it (a `const` table, benches/tables.rs) and as the
//! interpreter runs it (a runtime slice), its exact sweeps, side by side with
//! fuzzylite when it is installed
//! (`apt-get install -y libfuzzylite-dev`), in one run; prints the ratios.
//!
//! `CARGO_TARGET_DIR=… cargo bench -p fsmc-fuzzylite-bench --bench fuzzy -- --warm-up-time 1 --measurement-time 3`
use std::hint::black_box;

use criterion::{criterion_group, Criterion};
use fsmc_fuzzylite_bench::{seven, seven_tables, Fuzzylite, Kind};
use fsmc_runtime::fuzzy;

mod tables;
use tables::{SEVEN_CENTRE_OF_AVERAGE, SEVEN_CENTROID};

const GEN_COA: &str = "fsmc generated code, centre of average";
const GEN_CENTROID: &str = "fsmc generated code, centroid (exact)";

/// 1024 inputs spread over the universe (no two neighbours in one piece).
fn inputs() -> Vec<f64> {
    (0..1024)
        .map(|k| -1.0 + 2.0 * ((k as f64 * 0.618_033_988_749_894_9) % 1.0))
        .collect()
}

struct Case {
    name: &'static str,
    eval: Box<dyn FnMut(f64) -> f64>,
}

fn cases() -> Vec<Case> {
    let t = seven();
    let peaks: Vec<f64> = t.iter().map(|t| t[1]).collect();
    let (coa, cen) = seven_tables();
    let mut v: Vec<Case> = vec![
        Case {
            name: GEN_COA,
            eval: Box::new(|x| fuzzy::closed_form(x, &SEVEN_CENTRE_OF_AVERAGE)),
        },
        Case {
            name: GEN_CENTROID,
            eval: Box::new(|x| fuzzy::closed_form(x, &SEVEN_CENTROID)),
        },
        Case {
            name: "fsmc closed form (slice), centre of average",
            eval: Box::new(move |x| fuzzy::closed_form(x, &coa)),
        },
        Case {
            name: "fsmc closed form (slice), centroid (exact)",
            eval: Box::new(move |x| fuzzy::closed_form(x, &cen)),
        },
    ];
    let (t1, p1) = (t.clone(), peaks.clone());
    v.push(Case {
        name: "fsmc sweep, centre of average",
        eval: Box::new(move |x| fuzzy::center_of_average(x, &t1, &p1)),
    });
    let t2 = t.clone();
    v.push(Case {
        name: "fsmc sweep, centroid (exact)",
        eval: Box::new(move |x| fuzzy::centroid(x, &t2, &t2, -1.0, 1.0)),
    });
    let u = (-1.0, 1.0);
    if let Some(mut f) = Fuzzylite::new(Kind::WeightedAverage, &t, &t, u, u) {
        v.push(Case {
            name: "fuzzylite, weighted average (TSK)",
            eval: Box::new(move |x| f.eval(x)),
        });
    }
    if let Some(mut f) = Fuzzylite::new(Kind::Centroid { resolution: 1000 }, &t, &t, u, u) {
        v.push(Case {
            name: "fuzzylite, Mamdani centroid (1000 samples)",
            eval: Box::new(move |x| f.eval(x)),
        });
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
    g.bench_function("fsmc closed form (slice), centre of average", |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), black_box(&coa))
        })
    });
    g.bench_function("fsmc closed form (slice), centroid (exact)", |b| {
        b.iter(|| {
            k += 1;
            fuzzy::closed_form(black_box(xs[k & 1023]), black_box(&cen))
        })
    });
    g.bench_function("fsmc sweep, centre of average", |b| {
        b.iter(|| {
            k += 1;
            fuzzy::center_of_average(black_box(xs[k & 1023]), black_box(&t), &peaks)
        })
    });
    g.bench_function("fsmc sweep, centroid (exact)", |b| {
        b.iter(|| {
            k += 1;
            fuzzy::centroid(black_box(xs[k & 1023]), black_box(&t), &t, -1.0, 1.0)
        })
    });
    let u = (-1.0, 1.0);
    if let Some(mut f) = Fuzzylite::new(Kind::WeightedAverage, &t, &t, u, u) {
        g.bench_function("fuzzylite, weighted average (TSK)", |b| {
            b.iter(|| {
                k += 1;
                f.eval(black_box(xs[k & 1023]))
            })
        });
    }
    if let Some(mut f) = Fuzzylite::new(Kind::Centroid { resolution: 1000 }, &t, &t, u, u) {
        g.bench_function("fuzzylite, Mamdani centroid (1000 samples)", |b| {
            b.iter(|| {
                k += 1;
                f.eval(black_box(xs[k & 1023]))
            })
        });
    }
    g.finish();
}

/// Medians of alternating rounds, thread CPU time, so machine load hits every case alike.
fn ratio_summary() {
    if !Fuzzylite::AVAILABLE {
        println!("fuzzylite not found, skipped (apt-get install -y libfuzzylite-dev)");
    }
    let xs = inputs();
    let mut cases = cases();
    // Agreement first: the closed form against the sweeps and fuzzylite.
    let mut worst = vec![0.0f64; cases.len()];
    let index = |name: &str| {
        cases
            .iter()
            .position(|c| c.name == name)
            .expect("the sweeps are always cases")
    };
    let (sweep_coa, sweep_centroid) = (
        index("fsmc sweep, centre of average"),
        index("fsmc sweep, centroid (exact)"),
    );
    for &x in &xs {
        let v: Vec<f64> = cases.iter_mut().map(|c| (c.eval)(x)).collect();
        for (i, vi) in v.iter().enumerate() {
            let reference = if cases[i].name.contains("centroid") {
                v[sweep_centroid]
            } else {
                v[sweep_coa]
            };
            worst[i] = worst[i].max((vi - reference).abs());
        }
    }
    let rounds = 31;
    let mut ns: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    for _ in 0..rounds {
        for (i, c) in cases.iter_mut().enumerate() {
            let n = if c.name.contains("Mamdani") {
                2_000
            } else {
                50_000
            };
            let t = thread_cpu_ns();
            for k in 0..n {
                black_box((c.eval)(black_box(xs[k & 1023])));
            }
            ns[i].push((thread_cpu_ns() - t) / n as f64);
        }
    }
    let med: Vec<f64> = ns
        .iter_mut()
        .map(|s| {
            s.sort_by(|a, b| a.total_cmp(b));
            s[s.len() / 2]
        })
        .collect();
    println!("fuzzy evaluation, 7 terms, medians of {rounds} alternating rounds, thread CPU time:");
    for (i, c) in cases.iter().enumerate() {
        println!(
            "  {:<44} {:>9.1} ns   max |F - exact sweep| = {:.1e}",
            c.name, med[i], worst[i]
        );
    }
    let find = |s: &str| cases.iter().position(|c| c.name == s);
    let pairs = [
        (GEN_COA, "fsmc closed form (slice), centre of average"),
        (GEN_CENTROID, "fsmc closed form (slice), centroid (exact)"),
        (GEN_COA, "fsmc sweep, centre of average"),
        (GEN_CENTROID, "fsmc sweep, centroid (exact)"),
        (GEN_COA, "fuzzylite, weighted average (TSK)"),
        (GEN_CENTROID, "fuzzylite, Mamdani centroid (1000 samples)"),
    ];
    for (fast, slow) in pairs {
        if let (Some(a), Some(b)) = (find(fast), find(slow)) {
            println!("  {fast} is {:.0}x faster than {slow}", med[b] / med[a]);
        }
    }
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
