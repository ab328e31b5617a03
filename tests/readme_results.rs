//! The README's results block is the main command's output, number for number.
use fsmc::{report, sim::FlightOptions};
use fsmc_tests::repo_root;

/// The specs of the README's main command, in its order.
const MAIN_COMMAND_SPECS: [&str; 3] = [
    "specs/aerosonde_fsmc.fsmc",
    "specs/aerosonde_smc.fsmc",
    "specs/aerosonde_smc_tanh.fsmc",
];
const MARKER: &str = "<!-- main-command-output -->\n```text\n";

#[test]
fn readme_main_command_and_its_output_match() {
    let root = repo_root();
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let command = format!(
        "cargo run --release -p fsmc -- compare {} --scenario tnl --plant full",
        MAIN_COMMAND_SPECS.join(" ")
    );
    assert!(
        readme.contains(&command),
        "README lost its main command: {command}"
    );
    let ci = std::fs::read_to_string(root.join(".ci/run")).expect(".ci/run");
    assert!(
        ci.contains(&MAIN_COMMAND_SPECS.join(" ")),
        ".ci/run must run the main command"
    );

    let start = readme
        .find(MARKER)
        .expect("README has the main-command output block")
        + MARKER.len();
    let len = readme[start..].find("```").expect("block is closed");
    let documented = &readme[start..start + len];

    let options = FlightOptions::new("tnl", fsmc::sim::PlantArg::Full);
    // Run from the repository root so the labels are the command's.
    let runs: Vec<_> = MAIN_COMMAND_SPECS
        .iter()
        .map(|s| match crate::flights::flown(&root.join(s), &options) {
            Some(run) => run,
            None => panic!("{s} could not be flown"),
        })
        .collect();
    let table = report::table(&runs);
    assert_eq!(
        documented, table,
        "README results differ from the main command's output; paste the new table"
    );
}
