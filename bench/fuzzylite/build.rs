//! Compiles the fuzzylite shim when fuzzylite is installed (Debian:
//! `apt-get install -y libfuzzylite-dev`) and sets `cfg(has_fuzzylite)`;
//! without it the crate still builds and the bench says it skipped.
use std::path::Path;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(has_fuzzylite)");
    println!("cargo:rerun-if-changed=src/shim.cpp");
    println!("cargo:rerun-if-env-changed=FSMC_NO_FUZZYLITE");
    let header = [
        "/usr/include/fl/Headers.h",
        "/usr/local/include/fl/Headers.h",
    ]
    .into_iter()
    .find(|h| Path::new(h).exists());
    if std::env::var_os("FSMC_NO_FUZZYLITE").is_some() || header.is_none() {
        return;
    }
    let ok = cc::Build::new()
        .cpp(true)
        .file("src/shim.cpp")
        .flag_if_supported("-std=c++11")
        .flag_if_supported("-w")
        .opt_level(2)
        .try_compile("fsmc_fuzzylite_shim");
    if ok.is_err() {
        println!("cargo:warning=fuzzylite headers found but the shim did not compile; skipped");
        return;
    }
    println!("cargo:rustc-link-lib=fuzzylite");
    println!("cargo:rustc-cfg=has_fuzzylite");
}
