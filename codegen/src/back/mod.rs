//! Source backends: each spells a lowered [`Program`](crate::Program) in
//! one target language, from the shared [`plan::Plan`] (naming, inlining,
//! statement order, comments, rounded numbers), so backends differ only in
//! spelling. `rust` is the only one today; a C backend goes beside it as
//! `c.rs`.
pub mod plan;
pub mod rust;
