//! Output files that never appear half-written.
//!
//! Every output (CSV, PNG, MCAP, JSON) is written to a hidden temporary file beside its
//! final name and renamed into place only when complete. If the writer is dropped
//! without [`AtomicFile::commit`] (an error, a panic), the temporary file is removed.
//!
//! The guarantee is against flipflow's own failures (an error, a panic, a signal,
//! SIGKILL): a reader sees the old file, no file, or the whole new one. Files are not
//! `fsync`ed before the rename: on this project's machines the four syncs of one
//! `flipflow lumped` run cost more than three times its simulation, so after an
//! operating-system crash or a power loss a file written in the last seconds may be
//! empty or missing (never a mix of old and new). Copy results that must survive that
//! with a tool that syncs.
//!
//! CSV files are written through the `csv` crate ([`csv_writer`], [`write_csv`]): rows
//! are serde records (a struct per row gives the header from its field names), fields
//! are quoted where they need it, and floats are written in their shortest form that
//! reads back to the same bits (ryu), e.g. `0.1`, `1.75312e-4`, `-0.0`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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

    /// Flush and rename into place (no `fsync`: see the module docs).
    pub fn commit(mut self) -> io::Result<()> {
        let mut w = self.writer.take().expect("commit once");
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        drop(file);
        move_into_place(&self.tmp, &self.dest)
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

/// Rename the finished temporary file `tmp` to `dest`, removing an older `dest` first.
///
/// Removing first is what keeps replacing an output cheap: ext4 (`auto_da_alloc`, the
/// default) starts writing a file back to disk at once when a rename replaces another
/// file, which cost `flipflow lumped` about as much CPU as drawing a figure. A reader
/// meanwhile sees the old file, no file, or the new one, as the module docs promise.
pub fn move_into_place(tmp: &Path, dest: &Path) -> io::Result<()> {
    match fs::remove_file(dest) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    fs::rename(tmp, dest)
}

/// Run `render` on a temporary path beside `dest` and rename it into place when it
/// succeeds; remove the temporary file when it fails. For writers that insist on
/// opening the path themselves (the PNG encoder, the MCAP writer).
pub fn with_temp_path<T, E>(dest: &Path, render: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, E>
where
    E: From<io::Error>,
{
    create_parent(dest)?;
    let tmp = temp_path_for(dest);
    match render(&tmp) {
        Ok(v) => {
            move_into_place(&tmp, dest)?;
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
    csv_writer_quoting(dest, csv::QuoteStyle::Necessary)
}

/// [`csv_writer`] with the quoting rule `quote` (`Never` for a file of numbers under a
/// header of plain names: no field is scanned for characters that need quotes).
pub fn csv_writer_quoting(
    dest: &Path,
    quote: csv::QuoteStyle,
) -> io::Result<csv::Writer<AtomicFile>> {
    Ok(csv::WriterBuilder::new()
        .buffer_capacity(WRITE_BUFFER_BYTES)
        .quote_style(quote)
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

/// [`write_csv`] that always writes the header, taken from `template`'s field names, so
/// a table with no rows (a run stopped before its first row) is its header alone.
pub fn write_csv_headed<R: Serialize>(
    dest: &Path,
    template: &R,
    rows: impl IntoIterator<Item = R>,
) -> io::Result<()> {
    let mut probe = csv::Writer::from_writer(Vec::new());
    probe.serialize(template)?;
    let bytes = probe.into_inner().map_err(|e| e.into_error())?;
    let header = csv::Reader::from_reader(bytes.as_slice())
        .headers()
        .map_err(io::Error::other)?
        .clone();
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .buffer_capacity(WRITE_BUFFER_BYTES)
        .from_writer(AtomicFile::create(dest)?);
    w.write_record(&header)?;
    for r in rows {
        w.serialize(r)?;
    }
    commit_csv(w)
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

    fn scratch(name: &str) -> PathBuf {
        // One folder per test: the tests run in parallel and look for leftover
        // temporary files in their folder.
        let dir =
            std::env::temp_dir().join(format!("flipflow-output-csv-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[derive(Serialize, Clone, Copy)]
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
        write_csv(&path, rows).unwrap();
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
        assert!(
            temp_files_in(path.parent().unwrap()).is_empty(),
            "temporary file left behind"
        );
    }

    #[test]
    fn a_headed_csv_without_rows_is_its_header() {
        let path = scratch("headed.csv");
        let template = Row {
            label: "",
            value_m: 0.0,
            count: 0,
            note: None,
        };
        write_csv_headed(&path, &template, std::iter::empty::<Row>()).unwrap();
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            "label,value_m,count,note\n"
        );
        write_csv_headed(
            &path,
            &template,
            [Row {
                count: 7,
                ..template
            }],
        )
        .unwrap();
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            "label,value_m,count,note\n,0.0,7,\n"
        );
    }

    #[test]
    fn a_csv_dropped_before_commit_leaves_no_file() {
        let path = scratch("dropped.csv");
        let _ = fs::remove_file(&path);
        {
            let mut w = csv_writer(&path).unwrap();
            w.write_record(["a", "b"]).unwrap();
        }
        assert!(!path.exists() && temp_files_in(path.parent().unwrap()).is_empty());
    }
}
