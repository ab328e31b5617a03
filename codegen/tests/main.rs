//! The integration tests in one binary: each module is what used to be a
//! test target of its own (one link instead of several in a cold build).
mod builder;
mod closed_form;
mod closed_form2;
mod common;
mod emit_sanity;
mod eval;
mod lower_sanity;
