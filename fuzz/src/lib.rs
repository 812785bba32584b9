//! The checks the fuzz targets run, shared with the test suite: the scenario loader's
//! is `tests/suite/common/scenario_check.rs`, included here by path so that both run
//! the same code.

#[path = "../../tests/suite/common/scenario_check.rs"]
pub mod scenario_check;

/// One input of the scenario-loader target: the loader reads files as UTF-8 (other
/// bytes are a read error before it parses), then parses and validates. Panics — the
/// failure libFuzzer records — if the loader panics or its error does not name its
/// place.
pub fn scenario_loader(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Err(e) = scenario_check::load_is_located(text)
    {
        panic!("{e}");
    }
}

/// Replay every file under `paths` (files or folders, one level deep) through
/// `target`; the number of inputs replayed, or the first failing file.
pub fn replay(paths: &[std::path::PathBuf], target: fn(&[u8])) -> Result<usize, String> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut here: Vec<_> = std::fs::read_dir(p)
                .map_err(|e| format!("{}: {e}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file())
                .collect();
            here.sort();
            files.extend(here);
        } else {
            files.push(p.clone());
        }
    }
    for f in &files {
        let data = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
        std::panic::catch_unwind(|| target(&data))
            .map_err(|_| format!("{}: the target failed (message above)", f.display()))?;
    }
    Ok(files.len())
}
