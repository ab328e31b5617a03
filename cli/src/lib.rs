//! The `fsmc` command as a library: each module is one subcommand group, so
//! integration tests (the closed-loop bounds, the README's results table)
//! exercise exactly what the binary runs.
pub mod campaign;
pub mod check;
pub mod environment;
pub mod fuzzy;
pub mod gen;
pub mod init;
pub mod pil;
pub mod plant;
pub mod plant_compare;
pub mod plant_import;
pub mod plot;
pub mod precision;
pub mod report;
pub mod sim;
pub mod snapshot;
pub mod tune;

/// `--precision f32|f64` (docs/precision.md): the one parser every
/// subcommand's flag uses.
pub fn parse_precision(s: &str) -> Result<fsmc_codegen::ir::Precision, String> {
    fsmc_codegen::ir::Precision::from_name(s)
        .ok_or_else(|| format!("unknown precision '{s}': expected f32 or f64 (docs/precision.md)"))
}

/// Writes `path` whole: `write` fills a hidden `.<stem>.partial.<ext>` beside
/// it (same extension, for writers that pick a format by it), which is then
/// renamed into place; on any error it is removed, so a failed write leaves
/// neither a partial nor an empty file.
pub(crate) fn write_whole<E: From<std::io::Error>>(
    path: &std::path::Path,
    write: impl FnOnce(&std::path::Path) -> Result<(), E>,
) -> Result<(), E> {
    let stem = path
        .file_stem()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let partial = match path.extension() {
        Some(ext) => format!(".{stem}.partial.{}", ext.to_string_lossy()),
        None => format!(".{stem}.partial"),
    };
    let partial = path.with_file_name(partial);
    let written = write(&partial).and_then(|()| Ok(std::fs::rename(&partial, path)?));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

/// Standard output that never panics: a closed pipe (`fsmc … | head`) ends
/// the process quietly, any other write error exits 2 with a message.
pub mod out {
    use std::io::{ErrorKind, Write};

    /// Writes `text` to stdout and flushes.
    pub fn write(text: &str) {
        let mut stdout = std::io::stdout().lock();
        if let Err(e) = stdout
            .write_all(text.as_bytes())
            .and_then(|()| stdout.flush())
        {
            if e.kind() == ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to standard output: {e}");
            std::process::exit(2);
        }
    }
}

/// `println!` through [`out::write`].
#[macro_export]
macro_rules! outln {
    () => {
        $crate::out::write("\n")
    };
    ($($arg:tt)*) => {
        $crate::out::write(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`out::write`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write(&format!($($arg)*))
    };
}
