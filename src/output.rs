//! Output files that never appear half-written.
//!
//! Every output (CSV, PNG, MCAP, JSON) is written to a hidden temporary file beside its
//! final name and renamed into place only when complete. If the writer is dropped
//! without [`AtomicFile::commit`] (an error, a panic), the temporary file is removed.
//!
//! CSV files are written through the `csv` crate ([`csv_writer`], [`write_csv`]): rows
//! are serde records (a struct per row gives the header from its field names), fields
//! are quoted where they need it, and floats are written in their shortest form that
//! reads back to the same bits (ryu), e.g. `0.1`, `1.75312e-4`, `-0.0`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

/// Buffer of an [`AtomicFile`]: large outputs (traces of 10⁵ samples) go to the kernel in
/// few system calls.
const WRITE_BUFFER_BYTES: usize = 256 * 1024;

/// A file written under a temporary name and renamed on [`commit`](Self::commit).
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// The temporary path used for `dest`: `.<name>.tmp<.ext>` in the same folder, so the
/// rename is atomic and tools that look at the extension (PNG encoders) still work.
pub fn temp_path_for(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = dest
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    dest.with_file_name(format!(".{name}.tmp{ext}"))
}

/// Create the folder `dest` goes into, if it has one and it is missing.
fn create_parent(dest: &Path) -> io::Result<()> {
    match dest.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => fs::create_dir_all(dir),
        _ => Ok(()),
    }
}

impl AtomicFile {
    /// Start writing `dest`; its folder is created if missing.
    pub fn create(dest: &Path) -> io::Result<Self> {
        create_parent(dest)?;
        let tmp = temp_path_for(dest);
        let file = File::create(&tmp)?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            writer: Some(BufWriter::with_capacity(WRITE_BUFFER_BYTES, file)),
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

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer().write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer().write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer().flush()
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
    create_parent(dest)?;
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

/// A CSV writer on an [`AtomicFile`] at `dest`; finish it with [`commit_csv`].
pub fn csv_writer(dest: &Path) -> io::Result<csv::Writer<AtomicFile>> {
    Ok(csv::WriterBuilder::new()
        .buffer_capacity(WRITE_BUFFER_BYTES)
        .from_writer(AtomicFile::create(dest)?))
}

/// Flush a [`csv_writer`] and rename its file into place.
pub fn commit_csv(w: csv::Writer<AtomicFile>) -> io::Result<()> {
    w.into_inner().map_err(|e| e.into_error())?.commit()
}

/// Write `rows` as a CSV file at `dest`, atomically: one record per row, the header
/// from the row type's field names (a file with no rows is empty).
pub fn write_csv<R: Serialize>(dest: &Path, rows: impl IntoIterator<Item = R>) -> io::Result<()> {
    let mut w = csv_writer(dest)?;
    for r in rows {
        w.serialize(r)?;
    }
    commit_csv(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("flipflow-output-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[derive(Serialize)]
    struct Row<'a> {
        label: &'a str,
        value_m: f64,
        count: usize,
        note: Option<f64>,
    }

    #[test]
    fn csv_rows_are_quoted_where_needed_and_floats_round_trip() {
        let path = scratch("rows.csv");
        let rows = [
            Row {
                label: "plain",
                value_m: 0.1 + 0.2,
                count: 3,
                note: None,
            },
            Row {
                label: "with, comma \"and quote\"",
                value_m: -1.753_120_9e-4,
                count: 0,
                note: Some(2.5),
            },
        ];
        write_csv(&path, &rows).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "label,value_m,count,note");
        assert_eq!(lines[1], "plain,0.30000000000000004,3,");
        assert_eq!(
            lines[2],
            "\"with, comma \"\"and quote\"\"\",-0.00017531209,0,2.5"
        );
        let mut r = csv::Reader::from_path(&path).unwrap();
        let back: Vec<(String, f64, usize, Option<f64>)> =
            r.deserialize().collect::<Result<_, _>>().unwrap();
        assert_eq!(back[1].0, rows[1].label);
        assert_eq!(back[0].1.to_bits(), rows[0].value_m.to_bits());
        assert_eq!(back[1].1.to_bits(), rows[1].value_m.to_bits());
        assert_eq!((back[0].3, back[1].3), (None, Some(2.5)));
        assert!(!temp_path_for(&path).exists(), "temporary file left behind");
    }

    #[test]
    fn a_csv_dropped_before_commit_leaves_no_file() {
        let path = scratch("dropped.csv");
        let _ = fs::remove_file(&path);
        {
            let mut w = csv_writer(&path).unwrap();
            w.write_record(["a", "b"]).unwrap();
        }
        assert!(!path.exists() && !temp_path_for(&path).exists());
    }
}
