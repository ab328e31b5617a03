//! Diagnostics: an error collector that the parser and every check write
//! into, and [`Report`], which renders them with codespan-reporting
//! (`file:line:col`, the source line, a caret label and a `help:` hint).

use std::fmt;

use codespan_reporting::diagnostic::{Diagnostic, Label, Severity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor};

use crate::ast::Span;

/// At most this many diagnostics are kept; a pathological input (a 10 MB
/// file of duplicate settings) would otherwise produce millions.
pub const MAX_DIAGNOSTICS: usize = 50;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Error,
    Warning,
}

/// One diagnostic: a stable code (`E020`), a message, labelled spans, hints.
#[derive(Clone, Debug, PartialEq)]
pub struct Diag {
    pub level: Level,
    pub code: &'static str,
    pub message: String,
    /// `(span, label, primary)`.
    pub labels: Vec<(Span, String, bool)>,
    /// Rendered as `= help: …` / `= note: …`; each string carries its prefix.
    pub notes: Vec<String>,
}

impl Diag {
    pub fn error(code: &'static str, message: impl Into<String>) -> Diag {
        Diag {
            level: Level::Error,
            code,
            message: message.into(),
            labels: vec![],
            notes: vec![],
        }
    }
    pub fn warning(code: &'static str, message: impl Into<String>) -> Diag {
        Diag {
            level: Level::Warning,
            code,
            message: message.into(),
            labels: vec![],
            notes: vec![],
        }
    }
    /// The primary label: where the problem is.
    pub fn at(mut self, span: Span, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), true));
        self
    }
    /// A secondary label: related place.
    pub fn also(mut self, span: Span, label: impl Into<String>) -> Diag {
        self.labels.push((span, label.into(), false));
        self
    }
    pub fn help(mut self, text: impl Into<String>) -> Diag {
        self.notes.push(format!("help: {}", text.into()));
        self
    }
    pub fn note(mut self, text: impl Into<String>) -> Diag {
        self.notes.push(format!("note: {}", text.into()));
        self
    }
}

/// Everything reported while loading one spec, with the sources it points into.
#[derive(Clone, Default, PartialEq)]
pub struct Report {
    /// `(name, text)` of every file a diagnostic may point into.
    files: Vec<(String, String)>,
    diags: Vec<Diag>,
    /// Diagnostics dropped beyond [`MAX_DIAGNOSTICS`].
    dropped: usize,
    io: bool,
}

impl fmt::Debug for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(false))
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(false))
    }
}

impl Report {
    pub fn new() -> Report {
        Report::default()
    }

    /// Registers a source file; returns its index for [`Span::file`].
    pub fn add_file(&mut self, name: impl Into<String>, text: impl Into<String>) -> usize {
        self.files.push((name.into(), text.into()));
        self.files.len() - 1
    }

    pub fn file_name(&self, file: usize) -> &str {
        self.files.get(file).map(|f| f.0.as_str()).unwrap_or("")
    }

    /// The 1-based line `span` starts on.
    pub fn line_of(&self, span: Span) -> usize {
        let text = self.files.get(span.file).map_or("", |f| f.1.as_str());
        1 + text.as_bytes()[..span.start.min(text.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    pub fn push(&mut self, diag: Diag) {
        if self.diags.len() < MAX_DIAGNOSTICS {
            self.diags.push(diag);
        } else {
            self.dropped += 1;
        }
    }

    /// An I/O error (exit code 2 in the CLI): the spec itself could not be read.
    pub fn push_io(&mut self, diag: Diag) {
        self.io = true;
        self.push(diag);
    }

    /// True when the spec could not be read at all (as opposed to being invalid).
    pub fn is_io(&self) -> bool {
        self.io
    }

    pub fn has_errors(&self) -> bool {
        self.diags.iter().any(|d| d.level == Level::Error)
    }

    pub fn is_empty(&self) -> bool {
        self.diags.is_empty()
    }

    pub fn len(&self) -> usize {
        self.diags.len()
    }

    /// Codes of the diagnostics, in report order (`["E020", "W001"]`).
    pub fn codes(&self) -> Vec<&'static str> {
        self.diags.iter().map(|d| d.code).collect()
    }

    pub fn diagnostics(&self) -> &[Diag] {
        &self.diags
    }

    /// Splits off the warnings, keeping the files (for [`crate::Loaded::warnings`]).
    pub(crate) fn warnings_only(&self) -> Report {
        Report {
            files: self.files.clone(),
            diags: self
                .diags
                .iter()
                .filter(|d| d.level == Level::Warning)
                .cloned()
                .collect(),
            dropped: 0,
            io: false,
        }
    }

    /// Renders every diagnostic; ANSI colour only when `color`.
    pub fn render(&self, color: bool) -> String {
        let mut files = SimpleFiles::new();
        for (name, text) in &self.files {
            files.add(name.as_str(), text.as_str());
        }
        let mut buf = if color {
            termcolor::Buffer::ansi()
        } else {
            termcolor::Buffer::no_color()
        };
        let config = term::Config::default();
        for d in &self.diags {
            let severity = match d.level {
                Level::Error => Severity::Error,
                Level::Warning => Severity::Warning,
            };
            let labels = d
                .labels
                .iter()
                .filter(|(s, _, _)| s.file < self.files.len())
                .map(|(s, text, primary)| {
                    let label = if *primary {
                        Label::primary(s.file, s.start..s.end)
                    } else {
                        Label::secondary(s.file, s.start..s.end)
                    };
                    label.with_message(text)
                })
                .collect();
            let diag = Diagnostic::new(severity)
                .with_code(d.code)
                .with_message(&d.message)
                .with_labels(labels)
                .with_notes(d.notes.clone());
            if term::emit(&mut buf, &config, &files, &diag).is_err() {
                // A span outside its file is a bug in the checker; fall back
                // to the bare message rather than losing the diagnostic.
                let text = format!("{}[{}]: {}\n", level_name(d.level), d.code, d.message);
                buf_write(&mut buf, &text);
            }
        }
        if self.dropped > 0 {
            buf_write(
                &mut buf,
                &format!("note: {} more diagnostics not shown\n", self.dropped),
            );
        }
        String::from_utf8_lossy(buf.as_slice()).into_owned()
    }
}

fn level_name(level: Level) -> &'static str {
    match level {
        Level::Error => "error",
        Level::Warning => "warning",
    }
}

fn buf_write(buf: &mut termcolor::Buffer, text: &str) {
    use std::io::Write;
    let _ = buf.write_all(text.as_bytes());
}

/// Every diagnostic code and what it means (README table; a test checks
/// that each has a golden test).
pub const CODES: &[(&str, &str)] = &[
    ("E000", "cannot read the spec file (I/O error; the CLI exits 2)"),
    ("E001", "syntax error: expected tokens; a block left without its `}` is reported at its own `{`"),
    ("E002", "included plant file not found or unreadable"),
    ("E003", "file structure: a spec holds exactly one controller, a plant file exactly one plant, an environment file exactly one environment, a rule-base file rule bases only"),
    ("E004", "the controller name is not a type name in every backend's language: not an ASCII identifier, a Rust or C keyword, a Rust primitive type (`f64`), or a name C reserves (`__x`, `_X`)"),
    ("E006", "the spec is not valid UTF-8 (the first bad byte, as file:line:col)"),
    ("E007", "file too large (more than 1 MiB)"),
    ("E010", "unknown name: section, coefficient, plant group, limit, rate limit, surface, setting, option, switching law"),
    ("E011", "duplicate definition: coefficient, group, block, surface, rule base, term, setting, plant"),
    ("E012", "unknown rule base in `fuzzy(…)`"),
    ("E013", "a rule names an unknown term"),
    ("E014", "unknown value of a keyword setting (allocation, defuzzify, compensate, allow, …)"),
    ("E015", "missing plant coefficients"),
    ("E016", "missing surfaces (all six are required)"),
    ("E017", "missing limits (thrust, aileron, elevator, rudder)"),
    ("E018", "missing required item: plant, slope/gain/switch, input/output/rules, surface name, `integral` without `integral_limit` (or the reverse)"),
    ("E019", "wrong kind of value (range vs number vs name) or wrong arguments"),
    ("E020", "unit of the wrong dimension, or unknown unit"),
    ("E021", "number not finite (overflow such as 1e400, or division by zero in a fraction)"),
    ("E030", "triangle not a ≤ b ≤ c (with a < c)"),
    ("E031", "terms not in order of their peaks"),
    ("E032", "gap in an input universe: a point where every membership is 0"),
    ("E033", "generated and explicit terms mixed in one universe"),
    ("E034", "generated terms: an odd count ≥ 3 is required"),
    ("E035", "more than 21 terms in a universe"),
    ("E036", "more than 16 rule bases in a spec"),
    ("E037", "input term (or, with two inputs, pair of terms) without a rule"),
    ("E038", "two rules for one input term (or one pair of terms)"),
    ("E039", "rule base not sector-bounded: x·F(x) ≤ 0 for some x ≠ 0, with two inputs x·F(x, 0) (at the rule to blame)"),
    ("E040", "empty range: min ≥ max (limits, envelope, universe)"),
    ("E041", "surface slope ≤ 0 (not Hurwitz)"),
    ("E042", "reachability: g·k ≤ 0, the switching gain is zero or has the wrong sign"),
    ("E043", "channel not controllable: g = 0 (or changes sign) over the airspeed envelope"),
    ("E050", "inertia not positive definite: Jx, Jy, Jz ≤ 0 or Jx·Jz ≤ Jxz²"),
    ("E051", "non-positive mass, gravity, wing area, span, chord, air density or propeller constant"),
    ("E052", "airspeed envelope includes 0 or is not positive"),
    ("E053", "non-positive sat width, tanh eps, fuzzy scale, filter omega, input_filter, allocation_filter or alpha_protection"),
    ("E054", "conflicting options: roll_reference coordinated_turn ⇔ allocation lift; flight_path air and alpha_protection need allocation lift"),
    ("E055", "surface `integral` or `integral_limit` not positive"),
    ("E056", "a `rate_limits` entry not positive"),
    ("E057", "no airspeed of the envelope flies level on the trimmed lift curve within the α envelope"),
    ("E058", "invalid stall: an onset not beyond α = 0 (alpha_max ≤ 0 or alpha_min ≥ 0), a width or C_N_90 not positive"),
    ("E060", "environment: a standard deviation σ < 0 (sensor noise, bias drift, turbulence)"),
    ("E061", "environment: an actuator rate limit ≤ 0"),
    ("E062", "environment: a lag time constant τ < 0, or a Gauss–Markov correlation time τ ≤ 0"),
    ("E063", "environment: a plant perturbation outside [0, 100) % (the factor 1 + x must stay in (0, 2))"),
    ("E064", "environment: a controller rate that does not divide the 1000 Hz plant rate, exceeds it, or is below 1 Hz"),
    ("E065", "environment: a controller delay that is not 0 or 1 samples (the flight loop delays by at most one sample)"),
    ("E066", "environment: a magnitude beyond the sane bound of its quantity (bounds in § Environment files)"),
    ("E067", "environment: a tracking threshold max_rms ≤ 0"),
    ("E068", "environment: an additive range for an unknown aerodynamic coefficient"),
    ("E069", "environment: a negative wind speed or gust onset, or a Dryden scale length or gust duration ≤ 0"),
    ("E070", "environment: a wind direction out of range (headwind half-width in (0°, 180°], azimuth in [0°, 360°))"),
    ("E071", "environment: a plant perturbation range not symmetric about 0 (the flight loop draws factors from `±x` ranges)"),
    ("E072", "environment: a model the simulator's flight loop does not fly: additive coefficient ranges, a thrust rate limit, drift of anything but the position"),
    ("E080", "a rule of the wrong form: `->` rules with two inputs, a table with one, a bare term, an `if` rule naming an unknown variable, an input twice or not every input"),
    ("E081", "a rule table of the wrong shape: not one row per term of the first input, or a row without one cell per term of the second"),
    ("E083", "a two-input table not monotone: the consequent falls along a row or a column (names the cells)"),
    ("E090", "`fsmc import`: a construct fsmc cannot represent exactly (Gaussian terms, three inputs, OR rules, weights, hedges, product implication with centroid, …), at its line"),
    ("E091", "`fsmc import`: not a well-formed `.fis` / `.fll` file"),
    ("W001", "warning: maximum thrust below the weight m·g with `allocation thesis` (with `lift` the wing carries the weight)"),
    ("W002", "lint: a fuzzy rule base that is exactly `sat` (evenly spaced, identity rules, centre of average); `allow W002` in the rule base acknowledges it"),
    ("W003", "warning: a bare angle beyond ±90° (read as radians; did you mean deg?)"),
    ("W004", "warning: position compensation with `allocation lift`, which ignores it"),
    ("W005", "warning: the envelope's lowest airspeed is below the slowest level flight on the wing alone (reports V_min); `allow W005` in the plant block acknowledges it"),
    ("W006", "warning: a stall onset inside the α envelope (the controller would fly into the stall)"),
    ("W010", "lint: a two-input rule base with symmetric terms whose table is not odd (mirrored cells without mirrored outputs); `allow W010` acknowledges it"),
    ("W011", "lint: a two-input rule base that is exactly a function of s + λ·ṡ (product AND, centre of average, complementary terms, a table linear along its anti-diagonals); `allow W011` acknowledges it"),
];
