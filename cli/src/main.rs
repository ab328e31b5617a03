//! `fsmc`: check, format, generate and fly `.fsmc` controller specs.
//!
//! Exit codes: 0 success, 1 invalid spec (diagnostics on stderr) or failed
//! flight, 2 usage or I/O error.
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use fsmc::{campaign, check, fuzzy, gen, init, pil, plant, sim, snapshot, tune};

#[derive(Parser)]
#[command(
    name = "fsmc",
    version,
    about = "Fuzzy sliding-mode controller compiler for fixed-wing UAVs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check specs and print a one-screen summary of each.
    Check(check::CheckArgs),
    /// Print a spec in canonical form.
    Fmt(check::FmtArgs),
    /// Generate the controller of a spec: Rust, or C99 with `--lang c`.
    Gen(gen::GenArgs),
    /// Print a rule base's output at given points (17 significant digits).
    Eval(fuzzy::EvalArgs),
    /// Write a MATLAB .fis or fuzzylite .fll rule base as an fsmc rule-base file.
    Import(fuzzy::ImportArgs),
    /// The reference plant on its own: trim, open-loop replay; a plant file
    /// imported from a JSBSim aircraft, and compared with it.
    #[command(subcommand)]
    Plant(plant::PlantCommand),
    /// Fly one spec on a scenario and print its metrics.
    Sim(sim::SimArgs),
    /// Fly several specs on the same scenario and print them side by side.
    Compare(sim::CompareArgs),
    /// Monte-Carlo flights of specs in an environment (paired, parallel,
    /// shardable); `campaign merge DIR...` combines shards.
    Campaign(campaign::CampaignArgs),
    /// Processor-in-the-loop: fly the generated controller on an emulated
    /// Cortex-M4F and measure it (docs/pil.md).
    Pil(pil::PilArgs),
    /// Snapshot of a spec for review: generated code (version, hash redacted) and behaviour.
    Snapshot(snapshot::SnapshotArgs),
    /// Write a complete FSMC spec for a plant file, every number from the
    /// plant by documented rules (docs/init.md).
    Init(init::InitArgs),
    /// Search a spec's slopes, gains and widths for the best objective (CMA-ES).
    Tune(tune::TuneArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check(a) => check::run_check(a),
        Command::Fmt(a) => check::run_fmt(a),
        Command::Gen(a) => gen::run(a),
        Command::Eval(a) => fuzzy::run_eval(a),
        Command::Import(a) => fuzzy::run_import(a),
        Command::Plant(c) => plant::run(c),
        Command::Sim(a) => sim::run_sim(a),
        Command::Compare(a) => sim::run_compare(a),
        Command::Campaign(a) => campaign::run_cli(a),
        Command::Pil(a) => pil::run(a),
        Command::Snapshot(a) => snapshot::run(a),
        Command::Init(a) => init::run(a),
        Command::Tune(a) => tune::run(a),
    }
}
