//! A trace's CSV and MCAP written while the run that makes it is still going.
//!
//! A run of the lumped model fills one core; its trace files cost about as much CPU
//! again (shortest round-trip floats for the CSV, two messages per sample for the
//! MCAP). [`TraceFiles`] takes every `every`-th row as the engine records it and
//! hands rows in blocks to one writer thread, which writes both files on the other
//! core while the simulation steps. [`TraceFiles::finish`] adds the last row (the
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
use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::Context;

use crate::record::{Metadata, TraceMcap};
use crate::trace::TraceCsv;

/// Rows per block handed to the writer thread.
const BLOCK_ROWS: usize = 256;

enum Message {
    /// Rows of `1 + channels` values each: the time, then the channels.
    Rows(Vec<f64>),
    /// The MCAP's end record; then commit both files.
    Finish(Option<(String, BTreeMap<String, String>)>),
}

/// The CSV and MCAP of one trace, written on a background thread as rows arrive.
pub struct TraceFiles {
    tx: Option<mpsc::Sender<Message>>,
    thread: Option<JoinHandle<anyhow::Result<usize>>>,
    every: usize,
    width: usize,
    block: Vec<f64>,
    /// The last row seen and whether it was kept.
    last: Vec<f64>,
    last_kept: bool,
    seen: usize,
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
        let mut csv_w =
            TraceCsv::create(csv, &names).with_context(|| format!("writing {}", csv.display()))?;
        let mut mcap_w = TraceMcap::create(mcap, meta, channels)
            .with_context(|| format!("writing {}", mcap.display()))?;
        let (csv_path, mcap_path): (PathBuf, PathBuf) = (csv.into(), mcap.into());
        let width = channels.len() + 1;
        let (tx, rx) = mpsc::channel::<Message>();
        let thread = std::thread::Builder::new()
            .name("trace-files".into())
            .spawn(move || -> anyhow::Result<usize> {
                let mut rows = 0;
                for msg in rx {
                    match msg {
                        Message::Rows(block) => {
                            for r in block.chunks_exact(width) {
                                csv_w
                                    .row(r[0], &r[1..])
                                    .with_context(|| format!("writing {}", csv_path.display()))?;
                                mcap_w
                                    .row(r[0], &r[1..])
                                    .with_context(|| format!("writing {}", mcap_path.display()))?;
                                rows += 1;
                            }
                        }
                        Message::Finish(end) => {
                            csv_w
                                .commit()
                                .with_context(|| format!("writing {}", csv_path.display()))?;
                            let end = end.as_ref().map(|(n, m)| (n.as_str(), m.clone()));
                            mcap_w
                                .finish(end)
                                .with_context(|| format!("writing {}", mcap_path.display()))?;
                            return Ok(rows);
                        }
                    }
                }
                // The sender went away without Finish: the run failed. Dropping the
                // writers removes their temporary files.
                anyhow::bail!("the trace files were abandoned")
            })
            .context("starting the trace-file writer thread")?;
        Ok(Self {
            tx: Some(tx),
            thread: Some(thread),
            every: every.max(1),
            width,
            block: Vec::with_capacity(BLOCK_ROWS * width),
            last: Vec::with_capacity(width),
            last_kept: false,
            seen: 0,
        })
    }

    /// The next row of the trace (row `k` of the run, counting from 0): its time and
    /// one value per channel.
    pub fn row(&mut self, t_s: f64, values: &[f64]) {
        debug_assert_eq!(values.len() + 1, self.width, "one value per channel");
        let keep = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        self.last.clear();
        self.last.push(t_s);
        self.last.extend_from_slice(values);
        self.last_kept = keep;
        if keep {
            self.block.extend_from_slice(&self.last);
            if self.block.len() >= BLOCK_ROWS * self.width {
                self.send_block();
            }
        }
    }

    fn send_block(&mut self) {
        if self.block.is_empty() {
            return;
        }
        let block = std::mem::replace(&mut self.block, Vec::with_capacity(BLOCK_ROWS * self.width));
        if let Some(tx) = &self.tx {
            // A send fails only when the writer stopped on an error: `finish` reports it.
            let _ = tx.send(Message::Rows(block));
        }
    }

    /// Write the last row if it was not kept, the MCAP's `end` record, and rename both
    /// files into place; returns the number of samples written.
    pub fn finish(
        mut self,
        end: Option<(&str, BTreeMap<String, String>)>,
    ) -> anyhow::Result<usize> {
        if !self.last_kept && !self.last.is_empty() {
            let last = std::mem::take(&mut self.last);
            self.block.extend_from_slice(&last);
        }
        self.send_block();
        if let Some(tx) = self.tx.take() {
            let _ = tx.send(Message::Finish(end.map(|(n, m)| (n.to_string(), m))));
        }
        let thread = self.thread.take().expect("joined once");
        thread
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("the trace-file writer thread panicked")))
    }
}

impl Drop for TraceFiles {
    fn drop(&mut self) {
        // Not finished: close the channel so the writer drops (and removes) its files,
        // and wait for it, so no temporary file outlives the command.
        self.tx.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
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
            let rows = s.finish(Some(("end", end.clone()))).unwrap();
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
