//! Helpers shared by the integration tests (each test file that needs them declares
//! `mod common;`).

use std::path::PathBuf;

/// A fresh, empty scratch folder for test `name` of test file `file`, unique to this
/// process (removed first if an earlier run left it behind).
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flipflow-{file}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
