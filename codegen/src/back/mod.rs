//! Source backends: each spells a lowered [`Program`](crate::Program) in
//! one target language, from the shared [`plan::Plan`] (naming, inlining,
//! statement order, comments, rounded numbers), so backends differ only in
//! spelling: `rust` and `c` (docs/c-backend.md).
pub mod c;
pub mod plan;
pub mod rust;
