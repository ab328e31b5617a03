fsmc_macros::controller!(specs::aerosonde_fsmc);

fn main() {}
