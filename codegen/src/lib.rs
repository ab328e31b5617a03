//! `fsmc-codegen`: lowering, control-law IR, interpreter, Rust emitter, build-script `Builder`.
