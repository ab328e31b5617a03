//! The integration tests in one binary.
mod import;
mod tables_fresh;
mod two_input;
