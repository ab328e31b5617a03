fsmc_macros::controller!("ui_invalid.fsmc");

fn main() {}
