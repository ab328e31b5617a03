//! `fsmc-dsl`: the `.fsmc` language — grammar, parser, checker, diagnostics,
//! and the checked [`Model`](model::Model).
pub mod derived;
pub mod model;
