//! The integration tests in one binary: each module is what used to be a
//! test target of its own (one link instead of several in a cold build).
mod campaign;
mod check;
mod common;
mod fuzzy;
mod init;
mod jsbsim;
mod newcomer;
mod pil;
mod precision;
mod sim;
mod snapshot;
mod tune;
