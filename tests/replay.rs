//! The full plant against the independent open-loop reference run
//! (tests/data, docs/model.md §1): replaying the recorded inputs from the
//! first row's state at dt = 0.01 s reproduces every state to 1e-6.
use fsmc_sim::csv::Table;
use fsmc_sim::replay::{parse_inputs, replay};
use fsmc_sim::{Aircraft, FullPlant};

const DATA: &str = include_str!("data/open_loop_elevator.csv");
const STATES: [&str; 12] = [
    "pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r",
];

#[test]
fn elevator_kick_matches_reference_run() {
    let table = Table::parse(DATA).unwrap();
    let columns: Vec<Vec<f64>> = STATES.iter().map(|c| table.column(c).unwrap()).collect();
    let trace = parse_inputs(DATA).unwrap();
    assert_eq!(trace.t.len(), 1001);
    let initial: [f64; 12] = std::array::from_fn(|i| columns[i][0]);
    let plant = FullPlant::new(Aircraft::aerosonde());
    let states = replay(&plant, initial, &trace, 0.01);
    let mut worst = (0.0_f64, 0, "");
    for (k, x) in states.iter().enumerate() {
        for (i, name) in STATES.iter().enumerate() {
            let err = (x[i] - columns[i][k]).abs();
            if err > worst.0 {
                worst = (err, k, name);
            }
        }
    }
    eprintln!(
        "largest deviation {:.3e} at row {} ({})",
        worst.0, worst.1, worst.2
    );
    assert!(
        worst.0 < 1e-6,
        "row {} state {}: deviation {:e}",
        worst.1,
        worst.2,
        worst.0
    );
    // The air data columns agree too.
    let va = table.column("Va").unwrap();
    let alpha = table.column("alpha").unwrap();
    for (k, x) in states.iter().enumerate() {
        let (v, a, _) = plant.air_data(x);
        assert!(
            (v - va[k]).abs() < 1e-6 && (a - alpha[k]).abs() < 1e-6,
            "row {k}"
        );
    }
}
