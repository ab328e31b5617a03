//! Every workspace integration test in one binary: each module is what used
//! to be a test target of its own (one link instead of ten in a cold build).
//! Run one with `cargo test -p fsmc-tests --test integration <module>`.
mod closed_loop;
mod codegen_alloc;
mod codegen_c;
mod codegen_equivalence;
mod codegen_fresh;
mod codegen_fuzzy;
mod flights;
mod law_reference;
mod readme_results;
mod replay;
mod snapshot_api;
mod test_layout;
