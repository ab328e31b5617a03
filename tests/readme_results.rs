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
    compare_stable_cells(documented, &table, runs.len());
}

/// Width of the row names in [`report::table`] (its `{name:<34}`).
const NAME_WIDTH: usize = 34;

/// The cells of a table row after its name, `columns` of equal width.
fn cells(line: &str, columns: usize) -> (String, Vec<String>) {
    let chars: Vec<char> = line.chars().collect();
    let name: String = chars.iter().take(NAME_WIDTH).collect();
    let rest = &chars[NAME_WIDTH.min(chars.len())..];
    let width = rest.len() / columns.max(1);
    let cells = rest
        .chunks(width.max(1))
        .map(|c| c.iter().collect::<String>().trim().to_string())
        .collect();
    (name.trim_end().to_string(), cells)
}

/// The documented table against the computed one: the same header, rows and
/// labels; every cell of a run that did not diverge number for number (the
/// FSMC and the tanh SMC track, so their numbers are stable); of a diverged
/// run (the sign SMC) only its status. After a divergence the state grows
/// without bound and its digits follow the platform's libm, not the law.
fn compare_stable_cells(documented: &str, table: &str, columns: usize) {
    let want: Vec<&str> = documented.lines().collect();
    let got: Vec<&str> = table.lines().collect();
    let hint = "README results differ from the main command's output; paste the new table";
    assert_eq!(want.len(), got.len(), "{hint}: row count\n{table}");
    assert_eq!(want[0], got[0], "{hint}: header\n{table}");
    let rows: Vec<_> = want[1..]
        .iter()
        .zip(&got[1..])
        .map(|(w, g)| (cells(w, columns), cells(g, columns)))
        .collect();
    let status = rows
        .iter()
        .find(|((name, _), _)| name == "status")
        .map(|(_, (_, cells))| cells.clone())
        .expect("the table has a status row");
    assert!(
        status.iter().any(|s| s != "DIVERGED"),
        "the FSMC must not diverge: {status:?}"
    );
    for ((want_name, want_cells), (got_name, got_cells)) in &rows {
        assert_eq!(want_name, got_name, "{hint}: row names\n{table}");
        assert_eq!(want_cells.len(), got_cells.len(), "{hint}: {got_name}");
        for (k, (w, g)) in want_cells.iter().zip(got_cells).enumerate() {
            let stable = status[k] != "DIVERGED" || got_name.is_empty() || got_name == "status";
            if stable {
                assert_eq!(
                    w, g,
                    "{hint}: row `{got_name}`, column {k} ({})\n{table}",
                    status[k]
                );
            }
        }
    }
}
