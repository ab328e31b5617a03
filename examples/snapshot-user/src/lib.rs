//! A user's crate with its own controller spec, compiled by the macro
//! (`specs/my_uav.fsmc`, relative to this crate's `Cargo.toml`).
//!
//! `tests/snapshots.rs` pins what the controller *is* (its generated code)
//! and what it *does* (its behavioural fingerprint) with insta; see the
//! README section "Snapshot testing your controller".
#![no_std]

fsmc_macros::controller!("specs/my_uav.fsmc");
