fsmc_macros::controller!("ui_invalid.fsmc", precision = f16);

fn main() {}
