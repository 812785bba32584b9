//! Fuzz target: `Scenario::from_ron_str` + `validate` on arbitrary bytes never panics
//! and every error names its place (`flipflow_fuzz::scenario_loader`).
//!
//! With libFuzzer (nightly): `cargo +nightly fuzz run scenario_loader`. Without
//! (`--no-default-features`, any toolchain) it replays the files and folders given on
//! the command line, by default `worlds/` and `fuzz/corpus/scenario_loader/`.
#![cfg_attr(feature = "libfuzzer", no_main)]

#[cfg(feature = "libfuzzer")]
libfuzzer_sys::fuzz_target!(|data: &[u8]| flipflow_fuzz::scenario_loader(data));

#[cfg(not(feature = "libfuzzer"))]
fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<std::path::PathBuf> = std::env::args_os().skip(1).map(Into::into).collect();
    if paths.is_empty() {
        paths = vec![root.join("../worlds"), root.join("corpus/scenario_loader")];
    }
    match flipflow_fuzz::replay(&paths, flipflow_fuzz::scenario_loader) {
        Ok(n) => println!("scenario_loader: {n} inputs replayed, none failed"),
        Err(e) => {
            eprintln!("scenario_loader: {e}");
            std::process::exit(1);
        }
    }
}
