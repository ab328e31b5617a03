//! A campaign's identity ([`Header`]), its slices ([`Shard`]), flying a slice
//! in parallel ([`run`]) and combining slices ([`merge`]).
use std::{
    collections::BTreeMap,
    fmt,
    ops::Range,
    sync::atomic::{AtomicUsize, Ordering},
};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::record::FlightRecord;

/// Version of the shard file layout; shards of another version do not merge.
pub const FORMAT: u32 = 1;

/// A spec as the campaign knows it: a short label and the hash of what is
/// flown (the loaded model, included plant file and all).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SpecId {
    pub label: String,
    pub sha256: String,
}

/// Everything that makes two runs the same campaign. Two shards merge only
/// when their headers are equal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: u32,
    pub specs: Vec<SpecId>,
    /// Environment name and the hash of its definition.
    pub environment: String,
    pub environment_sha256: String,
    pub seed: u64,
    /// Flights per (spec, scenario): draw indices `0..flights`.
    pub flights: u64,
    pub scenarios: Vec<String>,
    /// Flights stop after this many seconds of each scenario (quick checks);
    /// `None`: the whole scenario.
    pub duration_s: Option<f64>,
    /// A completed flight is tracked when its RMS e_tr ≤ this [m].
    pub threshold_m: f64,
    /// Names of [`crate::DrawInfo::factors`].
    pub factor_names: Vec<String>,
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why a campaign cannot run or shards cannot merge.
#[derive(Clone, Debug, PartialEq)]
pub enum CampaignError {
    /// A bad argument (`--flights 0`, `--shard 3/2`, …).
    BadArgument(String),
    /// Shards of different campaigns.
    Mismatch(String),
    /// Missing, duplicate or incomplete shards.
    Incomplete(String),
    /// The thread pool could not be built.
    Threads(String),
}

impl fmt::Display for CampaignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CampaignError::BadArgument(m)
            | CampaignError::Mismatch(m)
            | CampaignError::Incomplete(m)
            | CampaignError::Threads(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CampaignError {}

/// Shard `k` of `n` (1 ≤ k ≤ n): the k-th contiguous slice of the draw
/// indices `0..flights`, the same slice for every spec and scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(text: &str) -> Result<Shard, CampaignError> {
        let bad = |why: &str| {
            CampaignError::BadArgument(format!(
                "--shard {text}: {why} (expected K/N with 1 ≤ K ≤ N, e.g. 1/4 … 4/4)"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(|| bad("no '/'"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k == 0 {
            return Err(bad("shards count from 1"));
        }
        if k > n {
            return Err(bad("K is larger than N"));
        }
        Ok(Shard { k, n })
    }

    /// Draw indices of this shard out of `0..flights`.
    pub fn range(self, flights: u64) -> Range<u64> {
        let at = |k: u64| (k as u128 * flights as u128 / self.n as u128) as u64;
        at(self.k - 1)..at(self.k)
    }

    /// File stem of this shard's outputs, `shard-K-of-N`.
    pub fn stem(self) -> String {
        format!("shard-{}-of-{}", self.k, self.n)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// One flight to fly: spec and scenario by index, and the draw index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    pub spec: usize,
    pub scenario: usize,
    pub draw: u64,
}

/// What a shard run leaves behind for `merge`: its campaign, its slice and
/// one record per flight, sorted by (spec, scenario, draw).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardResult {
    pub campaign: Header,
    pub shard: Shard,
    /// Spec and environment paths as given on this machine's command line
    /// (for the "fly it again" commands; not part of the campaign identity).
    pub spec_paths: Vec<String>,
    pub environment_path: String,
    pub records: Vec<FlightRecord>,
}

fn check_header(h: &Header) -> Result<(), CampaignError> {
    let bad = |m: &str| Err(CampaignError::BadArgument(m.into()));
    if h.flights == 0 {
        return bad("--flights must be at least 1");
    }
    if h.specs.is_empty() {
        return bad("a campaign needs at least one spec");
    }
    if h.scenarios.is_empty() {
        return bad("a campaign needs at least one scenario");
    }
    let mut seen = std::collections::BTreeSet::new();
    for s in &h.scenarios {
        if !seen.insert(s) {
            return Err(CampaignError::BadArgument(format!(
                "scenario '{s}' is listed twice"
            )));
        }
    }
    if !(h.threshold_m.is_finite() && h.threshold_m > 0.0) {
        return Err(CampaignError::BadArgument(format!(
            "the tracking threshold must be a positive number of metres, not {}",
            h.threshold_m
        )));
    }
    Ok(())
}

/// Flies `shard` of the campaign on `threads` threads. `fly` flies one job
/// (the record's indices are set from the job); `progress(done, total)` is
/// called after each flight, from whichever thread flew it.
pub fn run(
    header: &Header,
    shard: Shard,
    threads: usize,
    fly: &(dyn Fn(Job) -> FlightRecord + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<FlightRecord>, CampaignError> {
    check_header(header)?;
    if shard.k == 0 || shard.k > shard.n {
        return Err(CampaignError::BadArgument(format!(
            "--shard {shard}: expected K/N with 1 ≤ K ≤ N"
        )));
    }
    if threads == 0 {
        return Err(CampaignError::BadArgument(
            "--threads must be at least 1".into(),
        ));
    }
    let (n_spec, n_scen) = (header.specs.len(), header.scenarios.len());
    // Draw-major, so that the progress and its ETA see every spec and scenario early.
    let jobs: Vec<Job> = shard
        .range(header.flights)
        .flat_map(|draw| {
            (0..n_spec).flat_map(move |spec| {
                (0..n_scen).map(move |scenario| Job {
                    spec,
                    scenario,
                    draw,
                })
            })
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CampaignError::Threads(format!("cannot start {threads} threads: {e}")))?;
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let mut records: Vec<FlightRecord> = pool.install(|| {
        jobs.par_iter()
            .with_max_len(1)
            .map(|&job| {
                let mut r = fly(job);
                r.spec = job.spec as u32;
                r.scenario = job.scenario as u32;
                r.draw = job.draw;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                r
            })
            .collect()
    });
    sort(&mut records);
    Ok(records)
}

fn sort(records: &mut [FlightRecord]) {
    records.sort_by_key(|r| (r.spec, r.scenario, r.draw));
}

/// The first field in which two campaigns differ, said plainly.
fn difference(a: &Header, b: &Header) -> Option<String> {
    if a.format != b.format {
        return Some(format!("shard file format {} vs {}", a.format, b.format));
    }
    let labels = |h: &Header| {
        h.specs
            .iter()
            .map(|s| s.label.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if a.specs.len() != b.specs.len() {
        return Some(format!("specs [{}] vs [{}]", labels(a), labels(b)));
    }
    for (i, (x, y)) in a.specs.iter().zip(&b.specs).enumerate() {
        if x.sha256 != y.sha256 {
            return Some(format!(
                "spec {} ({} vs {}) has hash {}… vs {}…",
                i + 1,
                x.label,
                y.label,
                &x.sha256[..x.sha256.len().min(12)],
                &y.sha256[..y.sha256.len().min(12)]
            ));
        }
        if x.label != y.label {
            return Some(format!(
                "spec {} is labelled {} vs {}",
                i + 1,
                x.label,
                y.label
            ));
        }
    }
    if a.environment_sha256 != b.environment_sha256 || a.environment != b.environment {
        return Some(format!(
            "environment {} ({}…) vs {} ({}…)",
            a.environment,
            &a.environment_sha256[..a.environment_sha256.len().min(12)],
            b.environment,
            &b.environment_sha256[..b.environment_sha256.len().min(12)]
        ));
    }
    if a.seed != b.seed {
        return Some(format!("seed {} vs {}", a.seed, b.seed));
    }
    if a.flights != b.flights {
        return Some(format!("--flights {} vs {}", a.flights, b.flights));
    }
    if a.scenarios != b.scenarios {
        return Some(format!(
            "scenarios {} vs {}",
            a.scenarios.join(","),
            b.scenarios.join(",")
        ));
    }
    if a.duration_s.map(f64::to_bits) != b.duration_s.map(f64::to_bits) {
        return Some(format!(
            "flight duration {:?} s vs {:?} s",
            a.duration_s, b.duration_s
        ));
    }
    if a.threshold_m.to_bits() != b.threshold_m.to_bits() {
        return Some(format!(
            "tracking threshold {} m vs {} m",
            a.threshold_m, b.threshold_m
        ));
    }
    if a.factor_names != b.factor_names {
        return Some(format!(
            "draw factors [{}] vs [{}]",
            a.factor_names.join(", "),
            b.factor_names.join(", ")
        ));
    }
    None
}

/// Combines the shards of one campaign (each with the name it was read
/// from, for messages) into the result of the unsharded run: refuses shards
/// of different campaigns, and reports missing, duplicate and incomplete
/// shards.
pub fn merge(shards: Vec<(String, ShardResult)>) -> Result<ShardResult, CampaignError> {
    let Some((first_name, first)) = shards.first() else {
        return Err(CampaignError::Incomplete("no shard files to merge".into()));
    };
    let (first_name, header, n) = (first_name.clone(), first.campaign.clone(), first.shard.n);
    let spec_paths = first.spec_paths.clone();
    let environment_path = first.environment_path.clone();
    let mut by_k: BTreeMap<u64, String> = BTreeMap::new();
    for (name, s) in &shards {
        if let Some(d) = difference(&header, &s.campaign) {
            return Err(CampaignError::Mismatch(format!(
                "{name} and {first_name} are shards of different campaigns: {d}"
            )));
        }
        if s.shard.n != n {
            return Err(CampaignError::Mismatch(format!(
                "{name} is shard {} but {first_name} is shard {}: different shard counts",
                s.shard, first.shard
            )));
        }
        if s.shard.k == 0 || s.shard.k > n {
            return Err(CampaignError::Mismatch(format!(
                "{name}: shard {} is not a valid K/N",
                s.shard
            )));
        }
        if let Some(other) = by_k.insert(s.shard.k, name.clone()) {
            return Err(CampaignError::Incomplete(format!(
                "shard {} is given twice: {other} and {name}",
                s.shard
            )));
        }
        let range = s.shard.range(header.flights);
        let expected =
            (range.end - range.start) as usize * header.specs.len() * header.scenarios.len();
        let inside = s.records.iter().all(|r| {
            range.contains(&r.draw)
                && (r.spec as usize) < header.specs.len()
                && (r.scenario as usize) < header.scenarios.len()
        });
        let mut keys: Vec<_> = s
            .records
            .iter()
            .map(|r| (r.spec, r.scenario, r.draw))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        if !inside || keys.len() != expected || s.records.len() != expected {
            return Err(CampaignError::Incomplete(format!(
                "{name}: shard {} should hold {expected} flights (draws {}..{} × {} specs × {} \
                 scenarios) but holds {} ({} distinct, {})",
                s.shard,
                range.start,
                range.end,
                header.specs.len(),
                header.scenarios.len(),
                s.records.len(),
                keys.len(),
                if inside {
                    "all in range"
                } else {
                    "some out of range"
                }
            )));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        let shown = if missing.len() > 20 {
            format!("{}, … ({} in all)", missing[..20].join(", "), missing.len())
        } else {
            missing.join(", ")
        };
        return Err(CampaignError::Incomplete(format!(
            "missing shard{} {shown} of {n}",
            if missing.len() == 1 { "" } else { "s" }
        )));
    }
    let mut records: Vec<FlightRecord> = shards.into_iter().flat_map(|(_, s)| s.records).collect();
    sort(&mut records);
    Ok(ShardResult {
        campaign: header,
        shard: Shard::ALL,
        spec_paths,
        environment_path,
        records,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing_and_slices() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { k: 2, n: 4 });
        for bad in ["3/2", "0/2", "1/0", "x/2", "2", "-1/2", "1/2/3"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
        // The slices of 10 draws in 3 shards cover 0..10 exactly once.
        let r: Vec<_> = (1..=3).map(|k| Shard { k, n: 3 }.range(10)).collect();
        assert_eq!(r, vec![0..3, 3..6, 6..10]);
        assert_eq!(Shard { k: 5, n: 100 }.range(3), 0..0);
        assert_eq!(Shard { k: 1, n: 1 }.range(u64::MAX), 0..u64::MAX);
        assert_eq!(Shard { k: 7, n: 100 }.stem(), "shard-7-of-100");
    }
}
