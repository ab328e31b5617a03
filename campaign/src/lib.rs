//! Monte-Carlo campaigns: N flights per (spec, scenario), **paired** (flight
//! `i` flies draw `i` for every spec), in parallel (rayon), sharded over
//! machines (`K/N` flies the K-th slice of the same draw indices), and
//! aggregated exactly from one small [`FlightRecord`] per flight.
//!
//! This is a crate of its own rather than a module of `fsmc-sim` because it
//! needs serde and rayon, which the plant crate does not, and because it knows
//! nothing of how a flight is flown: the caller passes a closure from a
//! [`Job`] to a [`FlightRecord`] (the `fsmc` CLI flies interpreted specs;
//! `fsmc tune` can fly candidate gains the same way). [`record_of`] turns a
//! [`fsmc_sim::FlightSummary`] of `fsmc_sim::fly_in` into a record.
//!
//! Determinism: a record depends only on the job (the runner must make its
//! draw a pure function of the seed and the draw index), records are sorted
//! by (spec, scenario, draw) before aggregation, and the aggregation is a
//! pure function of the sorted records — so the report of a merged set of
//! shards is, byte for byte, the report of the unsharded run.
pub mod aggregate;
pub mod record;
pub mod shard;

pub use aggregate::{report, PerActuator, Percentiles, Report, SpecReport, Stats, TouchdownStats};
pub use record::{factor_names, record_of, DrawInfo, FlightRecord, Touchdown, Verdict};
pub use shard::{merge, run, CampaignError, Header, Job, Shard, ShardResult, SpecId};
