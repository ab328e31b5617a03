//! The workspace replay test (tests/replay.rs), also run from fsmc-sim so the
//! plant is checked even when other workspace crates are mid-edit.
#[path = "../../tests/replay.rs"]
mod replay;
