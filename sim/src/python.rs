//! The one place that finds the Python interpreter (for the JSBSim bridge,
//! docs/jsbsim.md, and the PIL runner, docs/pil.md) and writes the scripts
//! it runs: `FSMC_PYTHON` when set (and not empty), `python3` on `PATH`
//! otherwise. A script shipped inside the binary (`include_str!`) is written
//! once to a cache file named after its content, so an installed `fsmc`
//! needs no source tree.
use std::ffi::OsString;
use std::io;
use std::path::PathBuf;

/// The environment variable that overrides the interpreter.
pub const PYTHON_VAR: &str = "FSMC_PYTHON";

/// The Python interpreter to run: `$FSMC_PYTHON`, else `python3`.
pub fn interpreter() -> OsString {
    std::env::var_os(PYTHON_VAR)
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into())
}

/// A command running the interpreter.
pub fn command() -> std::process::Command {
    std::process::Command::new(interpreter())
}

/// One line saying the interpreter cannot be started, and how to fix it.
pub fn not_found(error: &io::Error) -> String {
    format!(
        "cannot run Python `{}` ({error}): install Python 3 (python3 on PATH) or point {PYTHON_VAR} at one",
        interpreter().to_string_lossy()
    )
}

/// Where the shipped scripts are written: `$XDG_CACHE_HOME/fsmc`,
/// `$HOME/.cache/fsmc`, or the temporary directory's `fsmc-cache`.
fn cache_dir() -> PathBuf {
    let var = |k| std::env::var_os(k).filter(|v: &OsString| !v.is_empty());
    if let Some(d) = var("XDG_CACHE_HOME") {
        PathBuf::from(d).join("fsmc")
    } else if let Some(h) = var("HOME") {
        PathBuf::from(h).join(".cache").join("fsmc")
    } else {
        std::env::temp_dir().join("fsmc-cache")
    }
}

/// 64-bit FNV-1a: names a script's cache file after its content.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The path of `text` written as `<stem>-<hash>.py` in the cache; written
/// (whole, through a temporary file) only when it is not there yet.
pub fn script(stem: &str, text: &str) -> io::Result<PathBuf> {
    let dir = cache_dir();
    let path = dir.join(format!("{stem}-{:016x}.py", fnv1a(text)));
    if std::fs::read_to_string(&path).is_ok_and(|t| t == text) {
        return Ok(path);
    }
    std::fs::create_dir_all(&dir)?;
    // One partial file per writer (processes and threads may race to write
    // the same script); the last rename wins, with the same content.
    static WRITERS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITERS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let partial = dir.join(format!(".{stem}.{}.{n}.partial", std::process::id()));
    let written = std::fs::write(&partial, text).and_then(|()| std::fs::rename(&partial, &path));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written.map(|()| path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Threads writing the same new script at once all get it.
    #[test]
    fn racing_writers_all_get_the_script() {
        let text = format!("# {}\n", std::process::id());
        let paths: Vec<PathBuf> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| s.spawn(|| script("fsmc-test-race", &text).unwrap()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for p in &paths {
            assert_eq!(std::fs::read_to_string(p).unwrap(), text);
        }
    }

    #[test]
    fn script_is_cached_by_content() {
        let a = script("fsmc-test", "print('a')\n").unwrap();
        let b = script("fsmc-test", "print('b')\n").unwrap();
        assert_ne!(a, b);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "print('a')\n");
        assert_eq!(script("fsmc-test", "print('a')\n").unwrap(), a);
    }
}
