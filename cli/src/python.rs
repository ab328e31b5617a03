//! The Python interpreter the CLI's helper scripts run on (the PIL runner,
//! docs/pil.md): `FSMC_PYTHON` when set, else `python3` on PATH.
use std::ffi::OsString;
use std::process::Command;

/// The variable that names the interpreter.
pub const VARIABLE: &str = "FSMC_PYTHON";

/// The interpreter to run: `$FSMC_PYTHON`, or `python3`.
pub fn program() -> OsString {
    std::env::var_os(VARIABLE)
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into())
}

/// A command running the interpreter.
pub fn command() -> Command {
    Command::new(program())
}

/// One line saying the interpreter cannot be started, and how to fix it.
pub fn not_found(error: &std::io::Error) -> String {
    format!(
        "cannot run Python `{}` ({error}): install Python 3 (python3 on PATH) or point {VARIABLE} at one",
        program().to_string_lossy()
    )
}
