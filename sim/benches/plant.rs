//! Full-plant RK4 steps per second (target ≥ 5 M/s on one core).
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use fsmc_sim::{Aircraft, FullPlant, Inputs};

const STEPS: u64 = 10_000;

fn full_plant(c: &mut Criterion) {
    let plant = FullPlant::new(Aircraft::aerosonde());
    let trim = plant.trim(20.0).unwrap();
    let mut x0 = trim.state;
    x0[6] = 0.1; // slightly off-trim so every term is live
    x0[9] = 0.05;
    let u = Inputs {
        delta_a: 0.01,
        delta_r: -0.01,
        ..trim.inputs
    };
    let mut g = c.benchmark_group("full_plant");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("rk4_step_x10000", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = plant.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    let windy = plant.with_wind([3.0, -2.0, 0.0]);
    g.bench_function("rk4_step_x10000_wind", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = windy.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    g.finish();
}

criterion_group!(benches, full_plant);
criterion_main!(benches);
