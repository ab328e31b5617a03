//! Full-plant RK4 steps per CPU second, measured with the process's own CPU
//! clock (robust on a loaded machine, unlike wall-clock benches):
//! `cargo run --release -p fsmc-sim --example plant_speed -- 20000000`.
use fsmc_sim::{Aircraft, FullPlant, Inputs};
use std::hint::black_box;

fn cpu_seconds() -> f64 {
    // /proc/self/stat fields 14, 15: utime, stime in clock ticks (100 Hz).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let tail = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = tail.split_whitespace().collect();
    let field = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // The tail starts at field 3 (state).
    (field(14 - 3) + field(15 - 3)) / 100.0
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20_000_000);
    let plant = FullPlant::new(Aircraft::aerosonde());
    let trim = plant.trim(20.0).expect("trim");
    let mut x = trim.state;
    x[6] = 0.1;
    x[9] = 0.05;
    let u = Inputs {
        delta_a: 0.01,
        delta_r: -0.01,
        ..trim.inputs
    };
    let c0 = cpu_seconds();
    let w0 = std::time::Instant::now();
    for _ in 0..n {
        x = plant.step(black_box(&x), black_box(&u), &[0.0; 3], 0.001);
    }
    let (cpu, wall) = (cpu_seconds() - c0, w0.elapsed().as_secs_f64());
    black_box(x);
    println!(
        "{n} steps: {:.2} M steps/s per CPU second ({:.0} ns/step); wall {:.2} M/s",
        n as f64 / cpu / 1e6,
        cpu / n as f64 * 1e9,
        n as f64 / wall / 1e6
    );
}
