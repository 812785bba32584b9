//! Output files that never appear half-written.
//!
//! Every output (CSV, PNG, MCAP, JSON) is written to a hidden temporary file beside its
//! final name and renamed into place only when complete. If the writer is dropped
//! without [`AtomicFile::commit`] (an error, a panic), the temporary file is removed.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file written under a temporary name and renamed on [`commit`](Self::commit).
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// Temporary files made by this process so far (the counter of [`temp_path_for`]).
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary path for `dest`: `.<name>.<pid>-<n>.tmp<.ext>` in the same folder,
/// so the rename is atomic, tools that look at the extension (PNG encoders) still work,
/// and two processes (or two writers in one) writing to the same folder never share
/// one. Each call gives a new path.
pub fn temp_path_for(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = dest
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    dest.with_file_name(format!(".{name}.{}-{n}.tmp{ext}", std::process::id()))
}

/// Whether `file_name` is one of [`temp_path_for`]'s temporary names (any process).
pub fn is_temp_name(file_name: &str) -> bool {
    file_name.starts_with('.') && file_name.contains(".tmp")
}

/// The temporary files left in `dir` (not recursive): none after a command that
/// ended, however it ended (except a second signal or SIGKILL).
pub fn temp_files_in(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| is_temp_name(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect()
}

impl AtomicFile {
    /// Start writing `dest`; its folder is created if missing.
    pub fn create(dest: &Path) -> io::Result<Self> {
        if let Some(dir) = dest.parent()
            && !dir.as_os_str().is_empty()
        {
            fs::create_dir_all(dir)?;
        }
        let tmp = temp_path_for(dest);
        let file = File::create(&tmp)?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Flush, sync and rename into place.
    pub fn commit(mut self) -> io::Result<()> {
        let mut w = self.writer.take().expect("commit once");
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&self.tmp, &self.dest)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `dest` atomically.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = AtomicFile::create(dest)?;
    f.writer().write_all(bytes)?;
    f.commit()
}

/// Run `render` on a temporary path beside `dest` and rename it into place when it
/// succeeds; remove the temporary file when it fails. For writers that insist on
/// opening the path themselves (plotters' bitmap backend, the MCAP writer).
pub fn with_temp_path<T, E>(dest: &Path, render: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, E>
where
    E: From<io::Error>,
{
    if let Some(dir) = dest.parent()
        && !dir.as_os_str().is_empty()
    {
        fs::create_dir_all(dir)?;
    }
    let tmp = temp_path_for(dest);
    match render(&tmp) {
        Ok(v) => {
            fs::rename(&tmp, dest)?;
            Ok(v)
        }
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_unique_hidden_and_keep_the_extension() {
        let dest = Path::new("/some/dir/lumped.csv");
        let a = temp_path_for(dest);
        let b = temp_path_for(dest);
        assert_ne!(a, b);
        for p in [&a, &b] {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            assert!(is_temp_name(&name), "{name}");
            assert!(name.contains(&std::process::id().to_string()), "{name}");
            assert_eq!(p.extension().unwrap(), "csv");
            assert_eq!(p.parent(), dest.parent());
        }
        assert!(!is_temp_name("lumped.csv"));
    }

    #[test]
    fn a_dropped_writer_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("flipflow-output-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let dest = dir.join("x.csv");
        {
            let mut f = AtomicFile::create(&dest).unwrap();
            f.writer().write_all(b"a,b\n").unwrap();
            assert_eq!(temp_files_in(&dir).len(), 1);
        }
        assert!(temp_files_in(&dir).is_empty() && !dest.exists());
        write_atomic(&dest, b"a,b\n").unwrap();
        assert!(temp_files_in(&dir).is_empty() && dest.exists());
        fs::remove_dir_all(&dir).unwrap();
    }
}
