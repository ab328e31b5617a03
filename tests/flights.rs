//! Flights shared by the modules of this binary: the README's main command
//! (`readme_results`) and the closed-loop bounds (`closed_loop`) fly the same
//! shipped specs on the same scenarios; each such flight is flown once.
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

use fsmc::sim::{fly_spec, FlightOptions, Run};

type Cell = Arc<OnceLock<Option<&'static Run>>>;

/// `fly_spec(spec, options)`, flown at most once per (spec, options) for the
/// whole test binary; `None` when the spec cannot be flown.
pub fn flown(spec: &Path, options: &FlightOptions) -> Option<&'static Run> {
    static FLIGHTS: OnceLock<Mutex<HashMap<String, Cell>>> = OnceLock::new();
    let key = format!("{}|{options:?}", spec.display());
    // The map's lock is held only to find the flight's cell: two tests that
    // want the same flight wait for one of them to fly it, others fly on.
    let cell = FLIGHTS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .entry(key)
        .or_default()
        .clone();
    *cell.get_or_init(|| {
        fly_spec(spec, options)
            .ok()
            .map(|run| &*Box::leak(Box::new(run)))
    })
}
