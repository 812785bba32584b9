//! Test-data CSV files: stress–strain curves and relaxation records.
//!
//! Format (see `assets/materials/README.md`): comma-separated, `#` starts a comment
//! line, blank lines are skipped, the first other line is the header. Column order is
//! free and extra columns are ignored; every row has as many cells as the header.
//!
//! - Stress–strain: `stretch` (λ = L/L0) **or** `strain` (engineering, ε = λ − 1), and
//!   `nominal_stress_mpa` (force per undeformed area, MPa). Compression files hold
//!   negative strains (λ ≤ 1) and negative stresses, as measured.
//! - Relaxation: `time_s` (increasing, ≥ 0) and one of `force_n`, `modulus_pa` (both
//!   normalized by their value at t = 0, Eq. 9, so the first row must be at t = 0) or
//!   `g_r` (already normalized).
//!
//! ## References
//! - The paper, §2.1 (test modes) and Eqs. 8–9.

use std::path::{Path, PathBuf};

use super::error::DataError;
use super::ogden::PA_PER_MPA;
use super::prony::normalize_relaxation;

/// Which side of the origin a stress–strain file must lie on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveKind {
    /// A tension test (uniaxial, equibiaxial or planar).
    Tension,
    /// A uniaxial compression test: λ ≤ 1 and stress ≤ 0.
    Compression,
}

/// A stress–strain curve read from a file, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct StressCurve {
    /// Where it came from.
    pub file: PathBuf,
    /// Stretch λ of each row.
    pub stretch: Vec<f64>,
    /// Nominal stress of each row, Pa.
    pub stress_pa: Vec<f64>,
    /// 1-based line of each row in the file.
    pub lines: Vec<usize>,
}

/// A relaxation record reduced to g_R(t) (Eq. 9).
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxationCurve {
    /// Where it came from.
    pub file: PathBuf,
    /// Time of each row, s.
    pub time_s: Vec<f64>,
    /// g_R of each row.
    pub g_r: Vec<f64>,
    /// 1-based line of each row in the file.
    pub lines: Vec<usize>,
}

/// Header of a stress–strain file, for error messages.
pub const STRESS_HEADER_EXAMPLE: &str = "strain,nominal_stress_mpa";
/// Header of a relaxation file, for error messages.
pub const RELAXATION_HEADER_EXAMPLE: &str = "time_s,force_n";

struct Table {
    header_line: usize,
    names: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    fn parse(text: &str, file: &Path, example: &'static str) -> Result<Self, DataError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| DataError::NoHeader {
            file: file.to_path_buf(),
            example,
        })?;
        let names: Vec<String> = header.split(',').map(|c| c.trim().to_lowercase()).collect();
        if names.iter().all(|n| n.parse::<f64>().is_ok()) {
            return Err(DataError::NoHeader {
                file: file.to_path_buf(),
                example,
            });
        }
        let mut rows = Vec::new();
        for (line, l) in lines {
            let cells: Vec<String> = l.split(',').map(|c| c.trim().to_string()).collect();
            if cells.len() != names.len() {
                return Err(DataError::FieldCount {
                    file: file.to_path_buf(),
                    line,
                    expected: names.len(),
                    found: cells.len(),
                });
            }
            rows.push((line, cells));
        }
        Ok(Self {
            header_line,
            names,
            rows,
        })
    }

    fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Exactly one of `names`; errors name the header line.
    fn one_of(&self, file: &Path, names: &[&str]) -> Result<(usize, String), DataError> {
        let found: Vec<(usize, &str)> = names
            .iter()
            .filter_map(|n| self.find(n).map(|i| (i, *n)))
            .collect();
        match found.as_slice() {
            [(i, n)] => Ok((*i, n.to_string())),
            [] => Err(DataError::MissingColumn {
                file: file.to_path_buf(),
                line: self.header_line,
                wanted: names
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(" or "),
                found: self.names.join(","),
            }),
            [(_, a), (_, b), ..] => Err(DataError::AmbiguousColumns {
                file: file.to_path_buf(),
                line: self.header_line,
                first: a.to_string(),
                second: b.to_string(),
            }),
        }
    }

    fn number(
        &self,
        file: &Path,
        line: usize,
        cells: &[String],
        col: usize,
    ) -> Result<f64, DataError> {
        let cell = &cells[col];
        let name = self.names[col].clone();
        let v: f64 = cell.parse().map_err(|_| DataError::NonNumeric {
            file: file.to_path_buf(),
            line,
            column: col + 1,
            name: name.clone(),
            value: cell.clone(),
        })?;
        if !v.is_finite() {
            return Err(DataError::NotFinite {
                file: file.to_path_buf(),
                line,
                column: col + 1,
                name,
                value: cell.clone(),
            });
        }
        Ok(v)
    }
}

fn read_text(path: &Path) -> Result<String, DataError> {
    std::fs::read_to_string(path).map_err(|source| DataError::Io {
        file: path.to_path_buf(),
        source,
    })
}

fn out_of_range(
    file: &Path,
    line: usize,
    col: usize,
    name: &str,
    value: f64,
    problem: &'static str,
) -> DataError {
    DataError::OutOfRange {
        file: file.to_path_buf(),
        line,
        column: col + 1,
        name: name.to_string(),
        value,
        problem,
    }
}

/// Parse a stress–strain CSV (`text` as read from `file`).
pub fn parse_stress_curve(
    text: &str,
    file: &Path,
    kind: CurveKind,
) -> Result<StressCurve, DataError> {
    let t = Table::parse(text, file, STRESS_HEADER_EXAMPLE)?;
    let (xcol, xname) = t.one_of(file, &["stretch", "strain"])?;
    let (scol, _) = t.one_of(file, &["nominal_stress_mpa"])?;
    let mut c = StressCurve {
        file: file.to_path_buf(),
        stretch: Vec::new(),
        stress_pa: Vec::new(),
        lines: Vec::new(),
    };
    for (line, cells) in &t.rows {
        let x = t.number(file, *line, cells, xcol)?;
        let s_mpa = t.number(file, *line, cells, scol)?;
        let stretch = if xname == "strain" { 1.0 + x } else { x };
        if stretch <= 0.0 {
            return Err(out_of_range(
                file,
                *line,
                xcol,
                &xname,
                x,
                "gives a stretch ≤ 0; a stretch (L/L0) must be > 0 and a strain > −1",
            ));
        }
        if kind == CurveKind::Compression {
            if stretch > 1.0 {
                return Err(out_of_range(
                    file,
                    *line,
                    xcol,
                    &xname,
                    x,
                    "is a tension point in a compression file; store compression as negative strain (stretch < 1)",
                ));
            }
            if s_mpa > 0.0 {
                return Err(out_of_range(
                    file,
                    *line,
                    scol,
                    "nominal_stress_mpa",
                    s_mpa,
                    "is tensile in a compression file; store compressive stress as negative",
                ));
            }
        }
        c.stretch.push(stretch);
        c.stress_pa.push(s_mpa * PA_PER_MPA);
        c.lines.push(*line);
    }
    if c.stretch.is_empty() {
        return Err(DataError::TooFewPoints {
            file: file.to_path_buf(),
            points: 0,
            needed: 1,
            reason: "for a stress–strain curve".into(),
        });
    }
    Ok(c)
}

/// Read a stress–strain CSV file.
pub fn read_stress_curve(path: &Path, kind: CurveKind) -> Result<StressCurve, DataError> {
    parse_stress_curve(&read_text(path)?, path, kind)
}

/// Parse a relaxation CSV (`text` as read from `file`) and reduce it to g_R(t).
pub fn parse_relaxation(text: &str, file: &Path) -> Result<RelaxationCurve, DataError> {
    let t = Table::parse(text, file, RELAXATION_HEADER_EXAMPLE)?;
    let (tcol, _) = t.one_of(file, &["time_s"])?;
    let (ycol, yname) = t.one_of(file, &["force_n", "modulus_pa", "g_r"])?;
    let (mut time_s, mut y, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    for (line, cells) in &t.rows {
        let ti = t.number(file, *line, cells, tcol)?;
        let yi = t.number(file, *line, cells, ycol)?;
        if ti < 0.0 {
            return Err(out_of_range(
                file,
                *line,
                tcol,
                "time_s",
                ti,
                "is negative; time starts at 0 s when the strain is applied",
            ));
        }
        if let Some(&prev) = time_s.last()
            && ti <= prev
        {
            return Err(DataError::UnsortedTime {
                file: file.to_path_buf(),
                line: *line,
                column: tcol + 1,
                value: ti,
                previous: prev,
            });
        }
        if time_s.is_empty() && yname != "g_r" {
            if ti != 0.0 {
                return Err(out_of_range(
                    file,
                    *line,
                    tcol,
                    "time_s",
                    ti,
                    "is the first time, but Eq. 9 divides by the value at t = 0; add the t = 0 row or give `g_r`",
                ));
            }
            if yi <= 0.0 {
                return Err(out_of_range(
                    file,
                    *line,
                    ycol,
                    &yname,
                    yi,
                    "at t = 0 must be > 0 to normalize by it (Eq. 9)",
                ));
            }
        }
        time_s.push(ti);
        y.push(yi);
        lines.push(*line);
    }
    if time_s.is_empty() {
        return Err(DataError::TooFewPoints {
            file: file.to_path_buf(),
            points: 0,
            needed: 1,
            reason: "for a relaxation curve".into(),
        });
    }
    let g_r = if yname == "g_r" {
        y
    } else {
        let g_r = normalize_relaxation(&y);
        if let Some(i) = g_r.iter().position(|g| !g.is_finite()) {
            return Err(out_of_range(
                file,
                lines[i],
                ycol,
                &yname,
                y[i],
                "divided by the value at t = 0 (Eq. 9) is not finite; the first value is too small to normalize by",
            ));
        }
        g_r
    };
    Ok(RelaxationCurve {
        file: file.to_path_buf(),
        time_s,
        g_r,
        lines,
    })
}

/// Read a relaxation CSV file.
pub fn read_relaxation(path: &Path) -> Result<RelaxationCurve, DataError> {
    parse_relaxation(&read_text(path)?, path)
}
