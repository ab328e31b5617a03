//! `fsmc-macros`: thin proc-macro front of `fsmc-codegen`.
