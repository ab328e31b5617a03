//! `fsmc plant trim` and `fsmc plant replay`.
use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum PlantCommand {
    /// Print the wings-level trim at an airspeed.
    Trim {
        /// Airspeed [m/s].
        #[arg(long, default_value_t = 20.0)]
        airspeed: f64,
    },
}

pub fn run(_cmd: PlantCommand) -> ExitCode {
    eprintln!("fsmc plant: not implemented yet");
    ExitCode::from(2)
}
