use fsmc_codegen::{fixture, Interpreted};
use fsmc_runtime::{Controller, Reference, State};

fn trim20() -> State {
    State {
        u: 19.706771915626184,
        w: 3.4122046634818144,
        theta: 0.17144894914161504,
        va: 20.0,
        alpha: 0.17144894914161504,
        pd: -100.0,
        ..State::default()
    }
}

#[test]
fn trim_gives_sane_command() {
    let mut c = Interpreted::new(&fixture::aerosonde_fsmc()).unwrap();
    let x = trim20();
    let r = Reference {
        position: [0.0, 0.0, -100.0],
        velocity: [20.0, 0.0, 0.0],
        ..Reference::default()
    };
    for k in 0..3 {
        let cmd = c.step(&x, &r, 0.01);
        println!("{k}: {cmd:?}");
        assert!(!cmd.held);
    }
    println!(
        "{} insts, {} consts",
        c.program().insts.len(),
        c.program().consts.len()
    );
}
