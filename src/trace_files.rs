//! A trace's CSV and MCAP written while the run that makes it is still going.
//!
//! A run of the lumped model fills one core; its trace files cost about as much CPU
//! again (shortest round-trip floats for the CSV, two messages per sample for the
//! MCAP). [`TraceFiles`] takes every `every`-th row as the engine records it and
//! hands rows in blocks to two writer threads, one per file, which write them on the
//! other core while the simulation steps. [`TraceFiles::finish`] adds the last row (the
//! files hold every `every`-th sample and the last, as [`Trace::decimated`]) and the
//! MCAP's run-end record, then renames both files into place.
//!
//! The files are byte for byte those [`Trace::write_csv`] and
//! [`crate::record::write_trace_mcap_with_end`] write from the decimated trace. A
//! `TraceFiles` dropped without `finish` (the run failed) removes both temporary
//! files and leaves nothing behind.
//!
//! [`Trace::decimated`]: crate::trace::Trace::decimated
//! [`Trace::write_csv`]: crate::trace::Trace::write_csv

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;

use anyhow::Context;

use crate::record::{Metadata, TraceMcap};
use crate::trace::TraceCsv;

/// Rows per block handed to the writer thread.
const BLOCK_ROWS: usize = 256;

enum Message {
    /// Rows of `1 + channels` values each: the time, then the channels.
    Rows(Arc<Vec<f64>>),
    /// The MCAP's end record (ignored by the CSV writer); then commit the file.
    Finish(Option<(String, BTreeMap<String, String>)>),
}

/// One of the two files, fed by its own thread.
trait RowSink: Send + 'static {
    fn row(&mut self, t_s: f64, values: &[f64]) -> anyhow::Result<()>;
    fn finish(self, end: Option<(String, BTreeMap<String, String>)>) -> anyhow::Result<()>;
}

struct CsvSink(TraceCsv, PathBuf);
struct McapSink(TraceMcap, PathBuf);

impl RowSink for CsvSink {
    fn row(&mut self, t_s: f64, values: &[f64]) -> anyhow::Result<()> {
        let path = &self.1;
        self.0
            .row(t_s, values)
            .with_context(|| format!("writing {}", path.display()))
    }
    fn finish(self, _end: Option<(String, BTreeMap<String, String>)>) -> anyhow::Result<()> {
        let path = self.1;
        self.0
            .commit()
            .with_context(|| format!("writing {}", path.display()))
    }
}

impl RowSink for McapSink {
    fn row(&mut self, t_s: f64, values: &[f64]) -> anyhow::Result<()> {
        let path = &self.1;
        self.0
            .row(t_s, values)
            .with_context(|| format!("writing {}", path.display()))
    }
    fn finish(self, end: Option<(String, BTreeMap<String, String>)>) -> anyhow::Result<()> {
        let path = self.1;
        let end = end.as_ref().map(|(n, m)| (n.as_str(), m.clone()));
        self.0
            .finish(end)
            .map(|_| ())
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// A writer thread: rows into `sink` until Finish; the rows written.
struct Writer {
    tx: Option<mpsc::Sender<Message>>,
    thread: Option<JoinHandle<anyhow::Result<usize>>>,
}

impl Writer {
    fn spawn(name: &str, mut sink: impl RowSink, width: usize) -> anyhow::Result<Self> {
        let (tx, rx) = mpsc::channel::<Message>();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || -> anyhow::Result<usize> {
                let mut rows = 0;
                for msg in rx {
                    match msg {
                        Message::Rows(block) => {
                            for r in block.chunks_exact(width) {
                                sink.row(r[0], &r[1..])?;
                                rows += 1;
                            }
                        }
                        Message::Finish(end) => {
                            sink.finish(end)?;
                            return Ok(rows);
                        }
                    }
                }
                // The sender went away without Finish: the run failed. Dropping the
                // sink removes its temporary file.
                anyhow::bail!("the trace files were abandoned")
            })
            .context("starting a trace-file writer thread")?;
        Ok(Self {
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    fn send(&self, msg: Message) {
        if let Some(tx) = &self.tx {
            // A send fails only when the writer stopped on an error: `join` reports it.
            let _ = tx.send(msg);
        }
    }

    fn join(&mut self) -> anyhow::Result<usize> {
        self.tx.take();
        match self.thread.take() {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("a trace-file writer thread panicked"))),
            None => Ok(0),
        }
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        // Not finished: close the channel so the thread drops (and removes) its file,
        // and wait for it, so no temporary file outlives the command.
        let _ = self.join();
    }
}

/// The CSV and MCAP of one trace, each written on its own thread as rows arrive.
pub struct TraceFiles {
    csv: Writer,
    mcap: Writer,
    every: usize,
    width: usize,
    block: Vec<f64>,
    /// Rows to skip before the next one kept.
    skip: usize,
    /// Rows seen, and whether the last of them was kept.
    seen: usize,
    last_kept: bool,
}

impl TraceFiles {
    /// Start writing `csv` and `mcap` (temporary names until [`finish`](Self::finish))
    /// for a trace of the `(name, unit)` `channels`, keeping rows `0, every, 2·every…`.
    pub fn start(
        csv: &Path,
        mcap: &Path,
        meta: &Metadata,
        channels: &[(&str, &str)],
        every: usize,
    ) -> anyhow::Result<Self> {
        let names: Vec<&str> = channels.iter().map(|c| c.0).collect();
        let csv_w =
            TraceCsv::create(csv, &names).with_context(|| format!("writing {}", csv.display()))?;
        let mcap_w = TraceMcap::create(mcap, meta, channels)
            .with_context(|| format!("writing {}", mcap.display()))?;
        let width = channels.len() + 1;
        Ok(Self {
            csv: Writer::spawn("trace-csv", CsvSink(csv_w, csv.into()), width)?,
            mcap: Writer::spawn("trace-mcap", McapSink(mcap_w, mcap.into()), width)?,
            every: every.max(1),
            width,
            block: Vec::with_capacity(BLOCK_ROWS * width),
            skip: 0,
            seen: 0,
            last_kept: false,
        })
    }

    /// The next row of the trace: its time and one value per channel. Cheap for the
    /// rows not kept (a counter), since the engine calls it every step.
    #[inline]
    pub fn row(&mut self, t_s: f64, values: &[f64]) {
        self.seen += 1;
        if self.skip > 0 {
            self.skip -= 1;
            self.last_kept = false;
            return;
        }
        self.skip = self.every - 1;
        self.last_kept = true;
        debug_assert_eq!(values.len() + 1, self.width, "one value per channel");
        self.block.push(t_s);
        self.block.extend_from_slice(values);
        if self.block.len() >= BLOCK_ROWS * self.width {
            self.send_block();
        }
    }

    fn send_block(&mut self) {
        if self.block.is_empty() {
            return;
        }
        let fresh = Vec::with_capacity(BLOCK_ROWS * self.width);
        let block = Arc::new(std::mem::replace(&mut self.block, fresh));
        self.csv.send(Message::Rows(Arc::clone(&block)));
        self.mcap.send(Message::Rows(block));
    }

    /// Write the last row if it was not kept (`last`: the trace's last row, time and
    /// one value per channel, as given to [`row`](Self::row)), the MCAP's `end`
    /// record, and rename both files into place; returns the samples written.
    pub fn finish(
        mut self,
        last: Option<(f64, &[f64])>,
        end: Option<(&str, BTreeMap<String, String>)>,
    ) -> anyhow::Result<usize> {
        if !self.last_kept
            && self.seen > 0
            && let Some((t, values)) = last
        {
            self.block.push(t);
            self.block.extend_from_slice(values);
        }
        self.send_block();
        self.csv.send(Message::Finish(None));
        self.mcap
            .send(Message::Finish(end.map(|(n, m)| (n.to_string(), m))));
        let csv_rows = self.csv.join();
        let mcap_rows = self.mcap.join();
        let (csv_rows, mcap_rows) = (csv_rows?, mcap_rows?);
        debug_assert_eq!(csv_rows, mcap_rows, "both files have every row");
        Ok(csv_rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::Trace;

    fn trace(n: usize) -> Trace {
        let mut t = Trace::new(&[("x_m", "m"), ("f_n", "N")]);
        for i in 0..n {
            let x = i as f64;
            t.push(x * 1e-3, &[(0.37 * x).sin() * 1e-3, 1.0 / (x + 0.3)]);
        }
        t
    }

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("flipflow-tracefiles-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn streamed_files_are_those_of_the_decimated_trace() {
        let meta = Metadata::new("test", "()", 1, 1e-3);
        let end = BTreeMap::from([("complete".to_string(), "true".to_string())]);
        for (n, every) in [(1000, 8), (1001, 8), (993, 1), (1, 5), (0, 3), (600, 256)] {
            let d = scratch(&format!("{n}-{every}"));
            let t = trace(n);
            let dec = t.decimated(every);
            dec.write_csv(&d.join("a.csv")).unwrap();
            crate::record::write_trace_mcap_with_end(
                &dec,
                &d.join("a.mcap"),
                &meta,
                Some(("end", end.clone())),
            )
            .unwrap();
            let chans = [("x_m", "m"), ("f_n", "N")];
            let mut s =
                TraceFiles::start(&d.join("b.csv"), &d.join("b.mcap"), &meta, &chans, every)
                    .unwrap();
            let mut row = [0.0; 2];
            for i in 0..n {
                row[0] = t.channels[0].values[i];
                row[1] = t.channels[1].values[i];
                s.row(t.time_s[i], &row);
            }
            let last = n.checked_sub(1).map(|i| {
                row[0] = t.channels[0].values[i];
                row[1] = t.channels[1].values[i];
                (t.time_s[i], row)
            });
            let rows = s
                .finish(
                    last.as_ref().map(|(t, r)| (*t, &r[..])),
                    Some(("end", end.clone())),
                )
                .unwrap();
            assert_eq!(rows, Trace::decimated_len(n, every), "n {n} every {every}");
            for f in ["csv", "mcap"] {
                let a = std::fs::read(d.join(format!("a.{f}"))).unwrap();
                let b = std::fs::read(d.join(format!("b.{f}"))).unwrap();
                assert!(a == b, "{f} differs for n {n}, every {every}");
            }
            let _ = std::fs::remove_dir_all(&d);
        }
    }

    #[test]
    fn abandoned_files_leave_nothing_behind() {
        let d = scratch("abandoned");
        let meta = Metadata::new("test", "()", 1, 1e-3);
        let mut s = TraceFiles::start(
            &d.join("b.csv"),
            &d.join("b.mcap"),
            &meta,
            &[("x_m", "m")],
            2,
        )
        .unwrap();
        for i in 0..2000 {
            s.row(i as f64, &[1.0]);
        }
        drop(s);
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
