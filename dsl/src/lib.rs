//! `fsmc-dsl`: the `.fsmc` language — grammar, parser, checker, diagnostics,
//! environment files ([`environment::Environment`], [`load_environment_file`]),
//! and the checked [`Model`](model::Model).
//!
//! ```no_run
//! let loaded = fsmc_dsl::load_file("specs/aerosonde_fsmc.fsmc".as_ref())
//!     .map_err(|report| eprintln!("{}", report.render(false)))
//!     .unwrap();
//! println!("{} surfaces", loaded.model.surfaces.len());
//! ```
pub mod ast;
pub mod check;
pub mod derived;
pub mod describe;
pub mod diagnostics;
pub mod environment;
pub mod format;
pub mod fuzzy;
pub mod import;
pub mod model;
pub mod parser;
pub mod units;

use std::path::Path;

use sha2::{Digest, Sha256};

pub use diagnostics::{Diag, Level, Report};

/// Largest file accepted (a spec is a few KiB). Parsing is linear but pest
/// runs at a few MB/s, so this bound keeps every rejection well under a second.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// `E007` when a file is larger than [`MAX_FILE_BYTES`].
fn check_size(report: &mut Report, name: &str, len: usize) -> bool {
    if len <= MAX_FILE_BYTES {
        return true;
    }
    report.push(
        Diag::error(
            "E007",
            format!("`{name}` is too large: {len} bytes (limit {MAX_FILE_BYTES})"),
        )
        .help("a spec is a few KiB; is this the right file?"),
    );
    false
}

/// The size limit, then the parse: a report holding the file (for later
/// diagnostics), its id and its AST, or the report with the one error.
fn parse_file(name: &str, text: &str) -> Result<(Report, usize, ast::File), Report> {
    let mut report = Report::new();
    if !check_size(&mut report, name, text.len()) {
        return Err(report);
    }
    let fid = report.add_file(name, text);
    match parser::parse(fid, text) {
        Ok(file) => Ok((report, fid, file)),
        Err(d) => {
            report.push(d);
            Err(report)
        }
    }
}

/// Where included plant files come from: the file system ([`FsLoader`]) or
/// memory (tests, fuzzing).
pub trait SourceLoader {
    /// Text of the file at `path` (already resolved against the including
    /// spec's directory), or `None` if it cannot be read.
    fn load(&self, path: &str) -> Option<String>;
}

/// Reads included files from disk (paths relative to the working directory).
#[derive(Clone, Copy, Debug, Default)]
pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&self, path: &str) -> Option<String> {
        std::fs::read_to_string(path).ok()
    }
}

/// A checked spec and the warnings it produced.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub model: model::Model,
    pub warnings: Report,
}

/// Loads and checks a spec file; includes resolve relative to its directory.
/// An unreadable spec is `E000` with [`Report::is_io`] set.
pub fn load_file(path: &Path) -> Result<Loaded, Report> {
    let name = path.to_string_lossy().into_owned();
    let text = read_spec(path, &name)?;
    load_str(&name, &text, &FsLoader)
}

/// Loads and checks spec text named `name` (used in diagnostics and to
/// resolve `plant "…"` includes through `loader`).
pub fn load_str(name: &str, text: &str, loader: &dyn SourceLoader) -> Result<Loaded, Report> {
    let (mut report, fid, file) = parse_file(name, text)?;
    let mut files = vec![name.to_string()];
    let mut contents = vec![text.to_string()];
    let mut checker = check::Checker::new(&mut report);
    let controller = checker.check_single_controller(&file, fid);
    let Some(controller) = controller else {
        return Err(report);
    };
    let mut included: Option<ast::File> = None;
    let mut include_info = None;
    let mut plant_def = None;
    match checker.check_plant_source(controller) {
        Some(ast::Section::Plant(p)) => plant_def = Some(p.clone()),
        Some(ast::Section::PlantInclude(inc)) => {
            let path = resolve(name, &inc.path);
            match loader.load(&path) {
                None => checker.report().push(
                    Diag::error("E002", format!("cannot read plant file `{path}`"))
                        .at(inc.span, "included here")
                        .help(format!(
                            "the path is relative to the directory of `{name}`; check that the file exists and is UTF-8"
                        )),
                ),
                Some(ptext) if !check_size(checker.report(), &path, ptext.len()) => {}
                Some(ptext) => {
                    let r = checker.report();
                    let pid = r.add_file(path.clone(), ptext.clone());
                    match parser::parse(pid, &ptext) {
                        Ok(f) => {
                            included = Some(f);
                            include_info = Some((inc.clone(), pid));
                        }
                        Err(d) => r.push(d),
                    }
                    files.push(path);
                    contents.push(ptext);
                }
            }
        }
        _ => {}
    }
    if let (Some(f), Some((inc, pid))) = (&included, &include_info) {
        plant_def = checker.check_plant_file(f, inc, *pid).cloned();
    }
    let source = model::SourceInfo {
        path: name.to_string(),
        files,
        hash: sha256_hex(&contents),
    };
    let model = checker.controller(check::Input {
        controller,
        plant: plant_def.as_ref(),
        source,
    });
    match model {
        Some(model) if !report.has_errors() => {
            let warnings = report.warnings_only();
            Ok(Loaded { model, warnings })
        }
        _ => Err(report),
    }
}

/// A checked plant file (`plant name { … }` alone, as included by specs).
#[derive(Clone, Debug)]
pub struct LoadedPlant {
    pub plant: model::Plant,
    pub warnings: Report,
}

/// True when `text` parses as a plant file: one `plant name { … }` and no controller.
pub fn is_plant_file(text: &str) -> bool {
    text.len() <= MAX_FILE_BYTES
        && parser::parse(0, text).is_ok_and(|f| matches!(f.items.as_slice(), [ast::Item::Plant(_)]))
}

/// Loads and checks a plant file on its own (`fsmc check aerosonde_plant.fsmc`).
pub fn load_plant_file(path: &Path) -> Result<LoadedPlant, Report> {
    let name = path.to_string_lossy().into_owned();
    let text = read_spec(path, &name)?;
    load_plant_str(&name, &text)
}

/// [`load_plant_file`] for text in memory.
pub fn load_plant_str(name: &str, text: &str) -> Result<LoadedPlant, Report> {
    let (mut report, fid, file) = parse_file(name, text)?;
    let mut checker = check::Checker::new(&mut report);
    let plant = match file.items.as_slice() {
        [ast::Item::Plant(p)] => checker.plant(p),
        _ => {
            checker.report().push(
                Diag::error(
                    "E003",
                    "a plant file holds exactly one plant block and no controller",
                )
                .at(
                    ast::Span {
                        file: fid,
                        start: 0,
                        end: 0,
                    },
                    "expected `plant name { … }`",
                )
                .help("check the controller spec instead; it includes its plant file"),
            );
            None
        }
    };
    match plant {
        Some(plant) if !report.has_errors() => Ok(LoadedPlant {
            plant,
            warnings: report.warnings_only(),
        }),
        _ => Err(report),
    }
}

/// A checked environment file (`environment name { … }`).
#[derive(Clone, Debug)]
pub struct LoadedEnvironment {
    pub environment: environment::Environment,
    pub warnings: Report,
}

/// A checked rule-base file: rule bases alone (what `fsmc import` writes,
/// what `fsmc eval` reads; docs/fuzzy.md).
#[derive(Clone, Debug)]
pub struct LoadedRuleBases {
    pub rule_bases: Vec<model::RuleBase>,
    pub warnings: Report,
}

/// True when `text` parses and holds rule bases and nothing else.
pub fn is_rule_base_file(text: &str) -> bool {
    text.len() <= MAX_FILE_BYTES
        && parser::parse(0, text).is_ok_and(|f| {
            !f.items.is_empty() && f.items.iter().all(|i| matches!(i, ast::Item::RuleBase(_)))
        })
}

/// Loads and checks a rule-base file. An unreadable file is `E000` with
/// [`Report::is_io`] set.
pub fn load_rule_base_file(path: &Path) -> Result<LoadedRuleBases, Report> {
    let name = path.to_string_lossy().into_owned();
    let text = read_spec(path, &name)?;
    load_rule_base_str(&name, &text)
}

/// [`load_rule_base_file`] for text in memory; `name` is used in diagnostics.
pub fn load_rule_base_str(name: &str, text: &str) -> Result<LoadedRuleBases, Report> {
    let (mut report, fid, file) = parse_file(name, text)?;
    let rule_bases = check::Checker::new(&mut report).rule_base_file(&file, fid);
    match rule_bases {
        Some(rule_bases) if !report.has_errors() => Ok(LoadedRuleBases {
            rule_bases,
            warnings: report.warnings_only(),
        }),
        _ => Err(report),
    }
}

/// True when `text` parses and declares an environment and no controller
/// (so `fsmc check` reports a malformed environment file as one, E003).
pub fn is_environment_file(text: &str) -> bool {
    text.len() <= MAX_FILE_BYTES
        && parser::parse(0, text).is_ok_and(|f| {
            f.items
                .iter()
                .any(|i| matches!(i, ast::Item::Environment(_)))
                && !f
                    .items
                    .iter()
                    .any(|i| matches!(i, ast::Item::Controller(_)))
        })
}

/// Loads and checks an environment file (`fsmc sim --env FILE`). An
/// unreadable file is `E000` with [`Report::is_io`] set.
pub fn load_environment_file(path: &Path) -> Result<LoadedEnvironment, Report> {
    let name = path.to_string_lossy().into_owned();
    let text = read_spec(path, &name)?;
    load_environment_str(&name, &text)
}

/// [`load_environment_file`] for raw bytes (checks UTF-8 first, `E006`).
pub fn load_environment_bytes(name: &str, bytes: &[u8]) -> Result<LoadedEnvironment, Report> {
    let text = utf8(name, bytes.to_vec())?;
    load_environment_str(name, &text)
}

/// [`load_environment_file`] for text in memory; `name` is used in
/// diagnostics and as [`environment::Environment::source`]'s path.
pub fn load_environment_str(name: &str, text: &str) -> Result<LoadedEnvironment, Report> {
    let (mut report, fid, file) = parse_file(name, text)?;
    let source = model::SourceInfo {
        path: name.to_string(),
        files: vec![name.to_string()],
        hash: sha256_hex(&[text.to_string()]),
    };
    let mut checker = check::Checker::new(&mut report);
    let env = match file.items.as_slice() {
        [ast::Item::Environment(e)] => checker.environment(e, source),
        items => {
            let at = items
                .iter()
                .find_map(|i| match i {
                    ast::Item::Controller(c) => Some(c.name.span),
                    ast::Item::Plant(p) => Some(p.name.span),
                    ast::Item::RuleBase(rb) => Some(rb.name.span),
                    ast::Item::Environment(_) => None,
                })
                .or_else(|| {
                    items.iter().skip(1).find_map(|i| match i {
                        ast::Item::Environment(e) => Some(e.name.span),
                        _ => None,
                    })
                })
                .unwrap_or(ast::Span {
                    file: fid,
                    start: 0,
                    end: 0,
                });
            checker.report().push(
                Diag::error(
                    "E003",
                    "an environment file holds exactly one environment block and nothing else",
                )
                .at(at, "expected a single `environment name { … }`")
                .help("put controllers, plants and each environment in files of their own"),
            );
            None
        }
    };
    match env {
        Some(environment) if !report.has_errors() => Ok(LoadedEnvironment {
            environment,
            warnings: report.warnings_only(),
        }),
        _ => Err(report),
    }
}

/// Canonical text of a spec file (its plant include stays an include).
pub fn format_file(path: &Path) -> Result<String, Report> {
    let name = path.to_string_lossy().into_owned();
    let text = read_spec(path, &name)?;
    format_str(&name, &text)
}

/// Canonical text of spec, plant-file or environment text; only syntax errors fail.
pub fn format_str(name: &str, text: &str) -> Result<String, Report> {
    let (_, _, file) = parse_file(name, text)?;
    Ok(format::format(&file, text))
}

/// Reads a spec: `E000` (I/O) when unreadable, then [`utf8`].
fn read_spec(path: &Path, name: &str) -> Result<String, Report> {
    let bytes = std::fs::read(path).map_err(|e| {
        let mut r = Report::new();
        r.push_io(
            Diag::error("E000", format!("cannot read `{name}`: {e}"))
                .help("check the path and the file's permissions"),
        );
        r
    })?;
    utf8(name, bytes)
}

/// `E006` when the bytes are not UTF-8, naming the first bad byte by
/// line:col (columns count characters, as in every other diagnostic).
fn utf8(name: &str, bytes: Vec<u8>) -> Result<String, Report> {
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        // The prefix up to the bad byte is valid UTF-8 by definition.
        let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
        let line = valid.matches('\n').count() + 1;
        let col = valid.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        let mut r = Report::new();
        r.push(
            Diag::error(
                "E006",
                format!(
                    "`{name}` is not valid UTF-8: byte 0x{:02X} at {name}:{line}:{col}",
                    bytes[at]
                ),
            )
            .help("save the spec as UTF-8 text"),
        );
        r
    })
}

/// [`load_str`] for raw bytes (checks UTF-8 first, `E006`), as [`load_file`]
/// does after reading; for tests and fuzzing with arbitrary input.
pub fn load_bytes(name: &str, bytes: &[u8], loader: &dyn SourceLoader) -> Result<Loaded, Report> {
    let text = utf8(name, bytes.to_vec())?;
    load_str(name, &text, loader)
}

/// Include path relative to the including file's directory.
fn resolve(including: &str, include: &str) -> String {
    let dir = Path::new(including).parent().unwrap_or(Path::new(""));
    dir.join(include).to_string_lossy().into_owned()
}

fn sha256_hex(contents: &[String]) -> String {
    let mut h = Sha256::new();
    for c in contents {
        h.update(c.as_bytes());
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}
