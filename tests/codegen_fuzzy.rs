//! The fuzzy kernels of fsmc_runtime::fuzzy against a slow, direct
//! evaluation of the definition (docs/model.md §3.7): firing strength = membership,
//! implication min, aggregation max; the centroid integral by a quadrature
//! that is exact for this integrand (Simpson on every interval between a
//! superset of its breakpoints, found independently of the kernel).
//!
//! This is the workspace's one independent fuzzy oracle, on purpose not the
//! kernel's algorithm: membership by the textbook min/max formula, the
//! centroid by quadrature over every pairwise line crossing rather than the
//! kernel's envelope sweep. Everything else (the checks through
//! `fsmc_dsl::fuzzy`, the law reference, generated code, the interpreter)
//! calls the kernels themselves.
use fsmc_runtime::fuzzy;

/// The thesis's seven-term rule base (Table 4.1), from the shipped spec.
fn seven() -> fsmc_dsl::model::RuleBase {
    let path = fsmc_tests::repo_root().join("specs/aerosonde_fsmc.fsmc");
    let model = fsmc_dsl::load_file(&path)
        .expect("the shipped spec loads")
        .model;
    model.rule_bases[0].clone()
}

type Tri = [f64; 3];

fn mu(x: f64, t: &Tri) -> f64 {
    // tri(a, b, c) by the textbook formula max(min((x−a)/(b−a), (c−x)/(c−b)), 0),
    // with shoulders for a = b or b = c.
    let [a, b, c] = *t;
    let left = if b > a {
        (x - a) / (b - a)
    } else if x >= a {
        1.0
    } else {
        0.0
    };
    let right = if c > b {
        (c - x) / (c - b)
    } else if x <= c {
        1.0
    } else {
        0.0
    };
    left.min(right).max(0.0)
}

fn aggregate(y: f64, strengths: &[f64], cons: &[Tri]) -> f64 {
    strengths
        .iter()
        .zip(cons)
        .map(|(h, t)| h.min(mu(y, t)))
        .fold(0.0, f64::max)
}

/// Every line of every clipped consequent, as (slope, intercept) in y.
fn lines(strengths: &[f64], cons: &[Tri]) -> Vec<(f64, f64)> {
    let mut v = vec![(0.0, 0.0)];
    for (h, t) in strengths.iter().zip(cons) {
        let [a, b, c] = *t;
        v.push((0.0, *h));
        if b > a {
            v.push((1.0 / (b - a), -a / (b - a)));
        }
        if c > b {
            v.push((-1.0 / (c - b), c / (c - b)));
        }
    }
    v
}

fn slow_centroid(x: f64, input: &[Tri], cons: &[Tri], lo: f64, hi: f64) -> f64 {
    let strengths: Vec<f64> = input.iter().map(|t| mu(x, t)).collect();
    // Superset of the breakpoints: term corners and all pairwise line crossings.
    let mut pts = vec![lo, hi];
    for t in cons {
        pts.extend_from_slice(t);
    }
    let ls = lines(&strengths, cons);
    for i in 0..ls.len() {
        for j in i + 1..ls.len() {
            let (m1, q1) = ls[i];
            let (m2, q2) = ls[j];
            if m1 != m2 {
                pts.push((q2 - q1) / (m1 - m2));
            }
        }
    }
    pts.retain(|p| p.is_finite() && *p >= lo && *p <= hi);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    let (mut area, mut moment) = (0.0, 0.0);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let m = 0.5 * (a + b);
        let (fa, fm, fb) = (
            aggregate(a, &strengths, cons),
            aggregate(m, &strengths, cons),
            aggregate(b, &strengths, cons),
        );
        let h = b - a;
        area += h / 6.0 * (fa + 4.0 * fm + fb);
        moment += h / 6.0 * (a * fa + 4.0 * m * fm + b * fb);
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}

fn slow_center_of_average(x: f64, input: &[Tri], peaks: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (t, c) in input.iter().zip(peaks) {
        let m = mu(x, t);
        num += c * m;
        den += m;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

fn tris(u: &fsmc_dsl::model::Universe) -> Vec<Tri> {
    u.terms.iter().map(|t| [t.a, t.b, t.c]).collect()
}

/// Grid over the universe, including every term corner exactly.
fn grid(input: &[Tri], lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let mut g: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    for t in input {
        g.extend(t.iter().copied().filter(|v| *v >= lo && *v <= hi));
    }
    g
}

/// Rule bases to test: the thesis's seven identity rules, a reversed-order
/// odd one is not sector-bounded, so instead: uneven explicit triangles
/// (thirds written exactly), overlapping non-complementary terms, and a
/// rule base whose rules map several inputs onto the same output term.
fn cases() -> Vec<(Vec<Tri>, Vec<Tri>, f64, f64)> {
    let seven = seven();
    let t7 = tris(&seven.input);
    let uneven: Vec<Tri> = vec![
        [-2.0, -1.0, -1.0 / 3.0],
        [-1.0, -1.0 / 3.0, 0.0],
        [-1.0 / 3.0, 0.0, 0.25],
        [0.0, 0.25, 1.0],
        [0.25, 1.0, 2.0],
    ];
    let overlap: Vec<Tri> = vec![
        [-1.0, -1.0, 0.2],
        [-0.9, -0.4, 0.5],
        [-0.5, 0.0, 0.5],
        [-0.5, 0.4, 0.9],
        [-0.2, 1.0, 1.0],
    ];
    let merged_out: Vec<Tri> = vec![t7[0], t7[1], t7[3], t7[3], t7[3], t7[5], t7[6]];
    vec![
        (t7.clone(), t7.clone(), -1.0, 1.0),
        (uneven.clone(), uneven.clone(), -1.0, 1.0),
        (overlap.clone(), overlap.clone(), -1.0, 1.0),
        (t7.clone(), merged_out, -1.0, 1.0),
        (overlap, uneven, -1.0, 1.0),
    ]
}

#[test]
fn centroid_matches_the_definition() {
    let mut worst: f64 = 0.0;
    for (case, (input, cons, lo, hi)) in cases().into_iter().enumerate() {
        for x in grid(&input, -1.0, 1.0, 4000) {
            let fast = fuzzy::centroid(x, &input, &cons, lo, hi);
            let slow = slow_centroid(x, &input, &cons, lo, hi);
            let err = (fast - slow).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-12,
                "case {case}, x = {x}: kernel {fast}, definition {slow}, |Δ| = {err:e}"
            );
        }
    }
    eprintln!("centroid: worst |kernel − definition| = {worst:e}");
}

#[test]
fn centroid_agrees_with_a_dense_sampled_integral() {
    // Independent of any breakpoint logic: midpoint rule with 2·10⁶ cells
    // (error O(h²) at the kinks, so only ~1e-9 is meaningful here).
    let seven = seven();
    let t = tris(&seven.input);
    for &x in &[-1.0, -0.8, -0.5, -0.1, 0.0, 0.123, 0.5, 0.9, 1.0] {
        let strengths: Vec<f64> = t.iter().map(|tr| mu(x, tr)).collect();
        let n = 2_000_000;
        let h = 2.0 / n as f64;
        let (mut a, mut m) = (0.0, 0.0);
        for i in 0..n {
            let y = -1.0 + (i as f64 + 0.5) * h;
            let f = aggregate(y, &strengths, &t);
            a += f * h;
            m += y * f * h;
        }
        let fast = fuzzy::centroid(x, &t, &t, -1.0, 1.0);
        assert!((fast - m / a).abs() < 1e-9, "x = {x}: {fast} vs {}", m / a);
    }
    // End terms: F(±1) = ±8/9 (docs/model.md §3.7).
    assert!((fuzzy::centroid(1.0, &t, &t, -1.0, 1.0) - 8.0 / 9.0).abs() < 1e-15);
    assert!((fuzzy::centroid(-1.0, &t, &t, -1.0, 1.0) + 8.0 / 9.0).abs() < 1e-15);
}

#[test]
fn center_of_average_matches_the_definition() {
    for (input, cons, _, _) in cases() {
        let peaks: Vec<f64> = cons.iter().map(|t| t[1]).collect();
        for x in grid(&input, -1.0, 1.0, 4000) {
            let fast = fuzzy::center_of_average(x, &input, &peaks);
            let slow = slow_center_of_average(x, &input, &peaks);
            assert!((fast - slow).abs() <= 1e-15, "x = {x}: {fast} vs {slow}");
        }
    }
}

#[test]
fn piecewise_table_matches_center_of_average_on_complementary_partitions() {
    let seven = seven();
    let t = tris(&seven.input);
    assert!(fsmc_codegen::lower::complementary(&t, -1.0, 1.0));
    // Non-identity consequents (a monotone odd map), still complementary input.
    let peaks = [-1.0, -0.5, -0.2, 0.0, 0.2, 0.5, 1.0];
    let knots: Vec<f64> = t.iter().map(|x| x[1]).collect();
    let slopes: Vec<f64> = (0..6)
        .map(|i| (peaks[i + 1] - peaks[i]) / (knots[i + 1] - knots[i]))
        .collect();
    for x in grid(&t, -1.0, 1.0, 20000) {
        let table = fuzzy::piecewise_linear(x, &knots, &peaks, &slopes);
        let coa = slow_center_of_average(x, &t, &peaks);
        assert!((table - coa).abs() <= 4e-16, "x = {x}: {table} vs {coa}");
    }
}

#[test]
fn evenly_spaced_identity_center_of_average_is_exactly_the_clamp() {
    // The path the lowering takes for the thesis rule base: the exact table.
    let seven = seven();
    let t = tris(&seven.input);
    let knots: Vec<f64> = t.iter().map(|x| x[1]).collect();
    let slopes: Vec<f64> = (0..6)
        .map(|i| (knots[i + 1] - knots[i]) / (knots[i + 1] - knots[i]))
        .collect();
    let mut xs = grid(&t, -1.5, 1.5, 30000);
    xs.extend([
        1e-300,
        -1e-300,
        1e-17,
        -1e-17,
        0.1,
        -0.1,
        1.0 / 3.0,
        2.0 / 3.0,
        f64::EPSILON,
    ]);
    for x in xs {
        let c = x.clamp(-1.0, 1.0);
        let f = fuzzy::piecewise_linear(c, &knots, &knots, &slopes);
        assert_eq!(f.to_bits(), c.to_bits(), "x = {x}: F = {f}");
    }
}
