//! The `fsmc` command as a library: each module is one subcommand group, so
//! integration tests (the closed-loop bounds, the README's results table)
//! exercise exactly what the binary runs.
pub mod check;
pub mod gen;
pub mod plant;
pub mod plot;
pub mod report;
pub mod sim;
