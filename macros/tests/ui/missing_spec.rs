fsmc_macros::controller!("no_such_spec.fsmc");

fn main() {}
