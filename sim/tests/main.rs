//! The integration tests in one binary: each module is what used to be a
//! test target of its own (one link instead of several in a cold build).
mod env_specs;
mod jsbsim;
mod replay_reference;
