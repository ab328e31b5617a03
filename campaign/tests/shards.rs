//! The campaign machinery with a synthetic flight (a pure function of the
//! seed and the job, as a real flight is): determinism, shards ≡ unsharded,
//! and merge refusing what does not belong together.
use fsmc_campaign::{
    merge, report, run, shard::sha256_hex, CampaignError, DrawInfo, FlightRecord, Header, Job,
    Shard, ShardResult, SpecId, Touchdown, Verdict,
};

fn header(seed: u64, flights: u64) -> Header {
    Header {
        format: fsmc_campaign::shard::FORMAT,
        specs: ["fsmc", "smc"]
            .iter()
            .map(|l| SpecId {
                label: l.to_string(),
                sha256: sha256_hex(l.as_bytes()),
            })
            .collect(),
        environment: "test".into(),
        environment_sha256: sha256_hex(b"test"),
        seed,
        flights,
        scenarios: vec!["tnl".into(), "helix-wide".into()],
        duration_s: None,
        threshold_m: 2.0,
        factor_names: vec!["mass".into()],
    }
}

/// SplitMix64: a few pseudo-random numbers in [0, 1) from the job.
fn uniforms(seed: u64, job: Job) -> [f64; 4] {
    let mut z =
        seed ^ (job.draw.wrapping_mul(0x9E37_79B9_7F4A_7C15)) ^ ((job.scenario as u64) << 56);
    [0; 4].map(|_| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((x ^ (x >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    })
}

fn synthetic(seed: u64) -> impl Fn(Job) -> FlightRecord + Sync {
    move |job: Job| {
        // The draw is shared by the specs (paired); the spec changes the outcome.
        let [a, b, c, d] = uniforms(seed, job);
        let rms = a * 4.0 * (1.0 + job.spec as f64);
        let verdict = if b < 0.05 {
            Verdict::Stalled
        } else if b < 0.15 {
            Verdict::Diverged
        } else if b < 0.2 {
            Verdict::Crashed
        } else if rms <= 2.0 {
            Verdict::Tracked
        } else {
            Verdict::Untracked
        };
        let reason = match verdict {
            Verdict::Stalled => Some("beyond stall".to_string()),
            Verdict::Diverged => Some("position error".to_string()),
            Verdict::Crashed => Some("ground".to_string()),
            _ => None,
        };
        FlightRecord {
            spec: 0,
            scenario: 0,
            draw: 0,
            verdict,
            reason,
            detail: None,
            flown_s: 10.0,
            rms_m: Some(rms),
            max_e_tr_m: Some(rms * 3.0),
            chattering_command: [a, b, c, d],
            chattering_position: [a / 2.0, b / 2.0, c / 2.0, d / 2.0],
            saturation_fraction: [c / 10.0; 4],
            rate_limited_fraction: [d / 10.0; 4],
            touchdown: (job.scenario == 0 && verdict.completed()).then_some(Touchdown {
                along_m: c * 10.0 - 5.0,
                cross_m: d - 0.5,
                sink_m_s: a,
            }),
            limit_violations: 0,
            held_steps: (d < 0.01) as u64,
            draw_info: DrawInfo {
                wind_ned: [c, d, 0.0],
                trim_alpha_rad: Some(0.05 + a * 0.01),
                factors: vec![0.9 + 0.2 * c],
            },
            // Labelled on the wing alone, and flown all the same.
            infeasible: (c < 0.1).then(|| "below the stall-limited airspeed".to_string()),
            infeasible_detail: None,
            beyond_stall_s: if verdict == Verdict::Stalled {
                2.5
            } else {
                0.0
            },
        }
    }
}

fn fly_shard(h: &Header, shard: Shard, threads: usize) -> ShardResult {
    let records = run(h, shard, threads, &synthetic(h.seed), &|_, _| {}).unwrap();
    ShardResult {
        campaign: h.clone(),
        shard,
        spec_paths: vec!["a.fsmc".into(), "b.fsmc".into()],
        environment_path: "env.fsmc".into(),
        records,
    }
}

fn json(h: &Header, r: &ShardResult) -> String {
    serde_json::to_string_pretty(&report(h, &r.records)).unwrap()
}

/// Through the shard file format, as `fsmc campaign merge` reads it.
fn round_trip(r: &ShardResult) -> ShardResult {
    serde_json::from_str(&serde_json::to_string(r).unwrap()).unwrap()
}

#[test]
fn same_seed_same_report_any_thread_count() {
    let h = header(11, 57);
    let one = fly_shard(&h, Shard::ALL, 1);
    let two = fly_shard(&h, Shard::ALL, 2);
    assert_eq!(one.records, two.records);
    assert_eq!(json(&h, &one), json(&h, &two));
    assert_eq!(one.records.len(), 57 * 2 * 2);
    let other = fly_shard(&header(12, 57), Shard::ALL, 2);
    assert_ne!(one.records, other.records);
}

#[test]
fn merged_shards_are_the_unsharded_report() {
    let h = header(3, 101);
    let whole = fly_shard(&h, Shard::ALL, 2);
    for n in [1, 2, 7, 101, 150] {
        // Shards listed out of order, read back from their files.
        let shards: Vec<_> = (1..=n)
            .rev()
            .map(|k| {
                (
                    format!("shard-{k}-of-{n}.json"),
                    round_trip(&fly_shard(&h, Shard { k, n }, 2)),
                )
            })
            .collect();
        let merged = merge(shards).unwrap();
        assert_eq!(merged.records, whole.records, "{n} shards");
        assert_eq!(json(&h, &merged), json(&h, &whole), "{n} shards");
    }
    // The report counts what it should.
    let r = report(&h, &whole.records);
    let s = &r.specs[0].scenarios["tnl"];
    assert_eq!(s.flights, 101);
    assert_eq!(
        s.tracked + s.untracked + s.crashed + s.diverged + s.stalled,
        101
    );
    assert_eq!(s.infeasible_reasons.values().sum::<u64>(), s.infeasible);
    assert_eq!(r.specs[0].overall.flights, 202);
    assert!(s.touchdown.is_some() && r.specs[0].scenarios["helix-wide"].touchdown.is_none());
    let v: serde_json::Value = serde_json::from_str(&json(&h, &whole)).unwrap();
    for key in [
        "flights",
        "tracked",
        "tracked_fraction",
        "crashed",
        "diverged",
        "stalled",
        "infeasible",
        "infeasible_tracked",
    ] {
        assert!(
            v["specs"][1]["scenarios"]["helix-wide"][key].is_number(),
            "{key}"
        );
        assert!(v["specs"][1]["overall"][key].is_number(), "{key}");
    }
    for key in ["median", "p95", "max"] {
        assert!(
            v["specs"][0]["overall"]["rms_m"].get(key).is_some(),
            "{key}"
        );
    }
}

#[test]
fn merge_refuses_other_campaigns() {
    let h = header(3, 20);
    let a = fly_shard(&h, Shard { k: 1, n: 2 }, 1);
    let expect = |b: ShardResult, what: &str| {
        let e = merge(vec![("a.json".into(), a.clone()), ("b.json".into(), b)]).unwrap_err();
        assert!(matches!(e, CampaignError::Mismatch(_)), "{e}");
        let msg = e.to_string();
        assert!(
            msg.contains("different campaigns") || msg.contains("shard counts"),
            "{msg}"
        );
        assert!(msg.contains(what), "{what} not in: {msg}");
    };
    let shard2 = |h: &Header| fly_shard(h, Shard { k: 2, n: 2 }, 1);
    expect(shard2(&header(4, 20)), "seed 3 vs 4");
    expect(shard2(&header(3, 21)), "--flights 20 vs 21");
    let mut other = h.clone();
    other.specs[1].sha256 = sha256_hex(b"changed");
    expect(shard2(&other), "spec 2");
    let mut other = h.clone();
    other.environment_sha256 = sha256_hex(b"windier");
    expect(shard2(&other), "environment");
    let mut other = h.clone();
    other.scenarios = vec!["tnl".into()];
    expect(shard2(&other), "scenarios");
    expect(fly_shard(&h, Shard { k: 2, n: 3 }, 1), "shard counts");
}

#[test]
fn merge_reports_missing_duplicate_and_incomplete_shards() {
    let h = header(3, 20);
    let s = |k, n| (format!("s{k}"), fly_shard(&h, Shard { k, n }, 1));
    let e = merge(vec![s(1, 4), s(3, 4)]).unwrap_err().to_string();
    assert!(e.contains("missing shards 2, 4 of 4"), "{e}");
    let e = merge(vec![s(1, 2), s(1, 2), s(2, 2)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("given twice"), "{e}");
    let (name, mut cut) = s(2, 2);
    cut.records.pop();
    let e = merge(vec![s(1, 2), (name, cut)]).unwrap_err().to_string();
    assert!(e.contains("should hold 40 flights"), "{e}");
    assert!(merge(vec![]).is_err());
}

#[test]
fn bad_arguments_are_refused() {
    let fly = synthetic(1);
    let none = |_: usize, _: usize| {};
    let e = run(&header(1, 0), Shard::ALL, 1, &fly, &none).unwrap_err();
    assert!(e.to_string().contains("--flights"), "{e}");
    let e = run(&header(1, 5), Shard::ALL, 0, &fly, &none).unwrap_err();
    assert!(e.to_string().contains("--threads"), "{e}");
    let e = run(&header(1, 5), Shard { k: 3, n: 2 }, 1, &fly, &none).unwrap_err();
    assert!(e.to_string().contains("--shard 3/2"), "{e}");
    let mut h = header(1, 5);
    h.scenarios = vec!["tnl".into(), "tnl".into()];
    assert!(run(&h, Shard::ALL, 1, &fly, &none).is_err());
}
