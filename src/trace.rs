//! Time series produced by every engine (lumped model, testbed, identification rigs).
//!
//! A [`Trace`] is a time column plus named channels of equal length, each with a unit.
//! Analysis code (`analysis`), recorders (`record`) and plots take a `Trace`, so they do
//! not care which engine produced it.

use std::path::Path;

use crate::output::{commit_csv, csv_writer_quoting};

/// A trace's CSV written row by row (what [`Trace::write_csv`] writes, for a caller
/// that has the rows one at a time): under a temporary name until
/// [`commit`](Self::commit); dropped uncommitted, it leaves no file.
pub struct TraceCsv {
    w: csv::Writer<crate::output::AtomicFile>,
    row: Vec<f64>,
}

impl TraceCsv {
    /// Start the file at `path` with the header `time_s,<names>`.
    pub fn create(path: &Path, names: &[&str]) -> std::io::Result<Self> {
        // Every field after the header is a number, which never needs quotes; so do
        // plain names. Anything else in the header keeps the scan for quotes.
        let plain = |n: &str| n.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
        let quote = if names.iter().all(|n| plain(n)) {
            csv::QuoteStyle::Never
        } else {
            csv::QuoteStyle::Necessary
        };
        let mut w = csv_writer_quoting(path, quote)?;
        w.write_record(std::iter::once("time_s").chain(names.iter().copied()))?;
        Ok(Self {
            w,
            row: Vec::with_capacity(names.len() + 1),
        })
    }

    /// One sample: its time and one value per channel.
    pub fn row(&mut self, t_s: f64, values: &[f64]) -> std::io::Result<()> {
        self.row.clear();
        self.row.push(t_s);
        self.row.extend_from_slice(values);
        Ok(self.w.serialize(self.row.as_slice())?)
    }

    /// Flush and rename the file into place.
    pub fn commit(self) -> std::io::Result<()> {
        commit_csv(self.w)
    }
}

/// One named channel of a [`Trace`].
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Channel name, e.g. `x2_m`. Used as the CSV column and the MCAP topic suffix.
    pub name: String,
    /// Unit of the values, e.g. `m`, `m/s`, `N`.
    pub unit: String,
    /// Samples, one per entry of [`Trace::time_s`].
    pub values: Vec<f64>,
}

/// A sampled time history with named channels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample times in seconds, strictly increasing.
    pub time_s: Vec<f64>,
    /// Channels, each as long as `time_s`.
    pub channels: Vec<Channel>,
}

impl Trace {
    /// An empty trace with the given `(name, unit)` channels.
    pub fn new(channels: &[(&str, &str)]) -> Self {
        Self {
            time_s: Vec::new(),
            channels: channels
                .iter()
                .map(|(n, u)| Channel {
                    name: n.to_string(),
                    unit: u.to_string(),
                    values: Vec::new(),
                })
                .collect(),
        }
    }

    /// Reserve room for `n` more samples in every column.
    pub fn reserve(&mut self, n: usize) {
        self.time_s.reserve(n);
        for c in &mut self.channels {
            c.values.reserve(n);
        }
    }

    /// Append one sample; `values` holds one value per channel, in channel order.
    ///
    /// # Panics
    /// If `values.len()` differs from the number of channels (a programming error).
    pub fn push(&mut self, t_s: f64, values: &[f64]) {
        assert_eq!(values.len(), self.channels.len(), "one value per channel");
        self.time_s.push(t_s);
        for (c, v) in self.channels.iter_mut().zip(values) {
            c.values.push(*v);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when the trace holds no sample.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// The values of channel `name`, if present.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }

    /// A copy holding every `k`-th sample (k ≥ 1) and the last one, for outputs written
    /// at a lower rate than the run's steps: the copy starts and ends where the trace does.
    pub fn decimated(&self, k: usize) -> Trace {
        let pick = |v: &[f64]| Self::decimated_values(v, k);
        Trace {
            time_s: pick(&self.time_s),
            channels: self
                .channels
                .iter()
                .map(|c| Channel {
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    values: pick(&c.values),
                })
                .collect(),
        }
    }

    /// One column as [`Trace::decimated`] keeps it: every `k`-th value and the last.
    pub fn decimated_values(v: &[f64], k: usize) -> Vec<f64> {
        let k = k.max(1);
        let n = v.len();
        let mut out: Vec<f64> = v.iter().step_by(k).copied().collect();
        if n > 0 && !(n - 1).is_multiple_of(k) {
            out.push(v[n - 1]);
        }
        out
    }

    /// How many samples [`Trace::decimated`] keeps of `n` with every `k`-th.
    pub fn decimated_len(n: usize, k: usize) -> usize {
        let k = k.max(1);
        match n {
            0 => 0,
            n => (n - 1) / k + 1 + usize::from(!(n - 1).is_multiple_of(k)),
        }
    }

    /// Write the trace as CSV, atomically: a `time_s,<channel names>` header, then one
    /// row per sample with every float in its shortest round-trip form (see
    /// [`crate::output`]), so [`Trace::read_csv`] gives back the same bits.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let names: Vec<&str> = self.channels.iter().map(|c| c.name.as_str()).collect();
        let mut w = TraceCsv::create(path, &names)?;
        let mut row = vec![0.0; self.channels.len()];
        for (i, &t) in self.time_s.iter().enumerate() {
            for (r, c) in row.iter_mut().zip(&self.channels) {
                *r = c.values[i];
            }
            w.row(t, &row)?;
        }
        w.commit()
    }

    /// Read a CSV written by [`Trace::write_csv`]. The file holds no units (the channel
    /// names carry them, `x1_m`): the channels' units are empty.
    pub fn read_csv(path: &Path) -> Result<Trace, TraceCsvError> {
        let file = path.display().to_string();
        let mut r = csv::Reader::from_path(path).map_err(|e| TraceCsvError {
            file: file.clone(),
            line: 1,
            message: e.to_string(),
        })?;
        let header = r.headers().map_err(|e| TraceCsvError {
            file: file.clone(),
            line: 1,
            message: e.to_string(),
        })?;
        if header.get(0) != Some("time_s") {
            return Err(TraceCsvError {
                file,
                line: 1,
                message: "the first column must be `time_s` (a file written by flipflow)".into(),
            });
        }
        let names: Vec<(String, String)> = header
            .iter()
            .skip(1)
            .map(|n| (n.to_string(), String::new()))
            .collect();
        let pairs: Vec<(&str, &str)> = names
            .iter()
            .map(|(n, u)| (n.as_str(), u.as_str()))
            .collect();
        let mut trace = Trace::new(&pairs);
        for (k, row) in r.deserialize::<Vec<f64>>().enumerate() {
            let line = k + 2;
            let row = row.map_err(|e| TraceCsvError {
                file: file.clone(),
                line,
                message: e.to_string(),
            })?;
            if row.len() != names.len() + 1 {
                return Err(TraceCsvError {
                    file,
                    line,
                    message: format!("{} values, the header has {}", row.len(), names.len() + 1),
                });
            }
            trace.push(row[0], &row[1..]);
        }
        Ok(trace)
    }
}

/// A trace CSV that cannot be read, with the file and line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct TraceCsvError {
    /// File path.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_trace_written_and_read_back_is_bit_equal() {
        let mut trace = Trace::new(&[("x1_m", "m"), ("force_n", "N")]);
        let awkward = [
            0.1 + 0.2,
            -0.0,
            f64::MIN_POSITIVE,
            f64::from_bits(1), // the smallest subnormal
            f64::MAX,
            -1.753_120_9e-4,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for (i, &v) in awkward.iter().enumerate() {
            trace.push(i as f64 * 1.753_120_9e-4, &[v, -v]);
        }
        // And arbitrary bit patterns (NaN payloads excepted: NaN is written as `NaN`).
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        while trace.len() < 2000 {
            let (a, b) = (f64::from_bits(rng.random()), f64::from_bits(rng.random()));
            if !a.is_nan() && !b.is_nan() {
                trace.push(trace.len() as f64, &[a, b]);
            }
        }
        let path = std::env::temp_dir()
            .join(format!("flipflow-trace-{}", std::process::id()))
            .join("trace.csv");
        trace.write_csv(&path).unwrap();
        let back = Trace::read_csv(&path).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.time_s), bits(&trace.time_s));
        for (a, b) in back.channels.iter().zip(&trace.channels) {
            assert_eq!(a.name, b.name);
            assert_eq!(bits(&a.values), bits(&b.values), "{}", a.name);
        }
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_channel_name_that_needs_quotes_is_quoted_and_reads_back() {
        // Plain names switch off the scan for quotes; any other name keeps it.
        let mut trace = Trace::new(&[("x1_m", "m"), ("odd, \"name\"", "N")]);
        trace.push(0.0, &[1.5, -2.0e-7]);
        trace.push(0.5, &[f64::INFINITY, 3.0]);
        let path = std::env::temp_dir()
            .join(format!("flipflow-trace-{}", std::process::id()))
            .join("quoted.csv");
        trace.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("time_s,x1_m,\"odd, \"\"name\"\"\"\n"),
            "{text}"
        );
        let back = Trace::read_csv(&path).unwrap();
        assert_eq!(back.channels[1].name, "odd, \"name\"");
        assert_eq!(back.channels[1].values, [-2.0e-7, 3.0]);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_bad_trace_csv_names_the_line() {
        let path = std::env::temp_dir()
            .join(format!("flipflow-trace-{}", std::process::id()))
            .join("bad.csv");
        crate::output::write_atomic(&path, b"time_s,x_m\n0,1\n0.1,oops\n").unwrap();
        let e = Trace::read_csv(&path).unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert!(e.to_string().contains("bad.csv:3"), "{e}");
    }

    #[test]
    fn a_decimated_trace_keeps_every_kth_sample_and_the_last() {
        for n in [0usize, 1, 2, 7, 8, 9, 17] {
            let mut trace = Trace::new(&[("x_m", "m")]);
            for i in 0..n {
                trace.push(i as f64, &[10.0 * i as f64]);
            }
            for k in [1usize, 2, 3, 8, 20] {
                let d = trace.decimated(k);
                assert_eq!(d.len(), Trace::decimated_len(n, k), "n {n} k {k}");
                let mut want: Vec<f64> = (0..n).step_by(k).map(|i| i as f64).collect();
                if n > 0 && want.last() != Some(&((n - 1) as f64)) {
                    want.push((n - 1) as f64);
                }
                assert_eq!(d.time_s, want, "n {n} k {k}");
                let x: Vec<f64> = want.iter().map(|t| 10.0 * t).collect();
                assert_eq!(d.channel("x_m").unwrap(), x.as_slice());
            }
        }
    }
}
