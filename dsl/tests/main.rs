//! The integration tests in one binary: each module is what used to be a
//! test target of its own (one link instead of several in a cold build).
mod bad_input;
mod derived;
mod environment;
mod format;
mod golden;
mod import;
mod specs;
mod two_input;
