//! Robustness: the test-data CSV readers (`material::data`) never panic. Arbitrary
//! text, CSV-shaped text built from the real column names and every kind of bad cell,
//! and arbitrary bytes in a file (not UTF-8, truncated) either give a curve whose
//! values are finite and whose rows come from the file, or an error whose message
//! starts with the file and, where it names a line and column, names ones that exist.

use crate::common;

use flipflow::material::DataError;
use flipflow::material::data::{
    CurveKind, parse_relaxation, parse_stress_curve, read_relaxation, read_stress_curve,
};
use proptest::collection::vec;
use proptest::prelude::*;
use std::path::Path;

/// Cases of arbitrary text (each fed to all three readers).
const TEXT_CASES: u32 = 3000;
/// Cases of CSV-shaped text.
const TABLE_CASES: u32 = 3000;
/// Cases of arbitrary bytes written to a file.
const BYTES_CASES: u32 = 300;

const FILE: &str = "fuzz/data.csv";

/// (line, column) an error points at, where it names them.
fn place(e: &DataError) -> (Option<usize>, Option<usize>) {
    match e {
        DataError::MissingColumn { line, .. }
        | DataError::AmbiguousColumns { line, .. }
        | DataError::FieldCount { line, .. } => (Some(*line), None),
        DataError::NonNumeric { line, column, .. }
        | DataError::NotFinite { line, column, .. }
        | DataError::OutOfRange { line, column, .. }
        | DataError::UnsortedTime { line, column, .. } => (Some(*line), Some(*column)),
        _ => (None, None),
    }
}

/// Check one reader's result on `text` read from `file`.
fn located<T>(
    text: &str,
    file: &Path,
    r: Result<T, DataError>,
    rows: impl Fn(&T) -> (Vec<usize>, Vec<f64>),
) -> Result<(), String> {
    let lines: Vec<&str> = text.lines().collect();
    match r {
        Ok(c) => {
            let (at, values) = rows(&c);
            if at.is_empty()
                || at.windows(2).any(|w| w[0] >= w[1])
                || at[at.len() - 1] > lines.len()
            {
                return Err(format!("rows at lines {at:?} of {} lines", lines.len()));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(format!("non-finite values accepted: {values:?}"));
            }
            Ok(())
        }
        Err(e) => {
            let msg = e.to_string();
            let file = file.display().to_string();
            if !msg.starts_with(&file) || msg.contains('\n') {
                return Err(format!("not one line starting with the file: {msg:?}"));
            }
            let (line, column) = place(&e);
            if let Some(l) = line {
                let Some(row) = l.checked_sub(1).and_then(|i| lines.get(i)) else {
                    return Err(format!("line {l} of {} lines: {msg}", lines.len()));
                };
                if !msg.starts_with(&format!("{file}:{l}")) {
                    return Err(format!("line not after the file: {msg}"));
                }
                if let Some(c) = column
                    && (c == 0 || c > row.split(',').count())
                {
                    return Err(format!("column {c} not in line {l} {row:?}: {msg}"));
                }
            }
            Ok(())
        }
    }
}

/// All three readers on `text`.
fn readers_are_located(text: &str) -> Result<(), String> {
    let file = Path::new(FILE);
    let stress = |c: &flipflow::material::StressCurve| {
        let mut v = c.stretch.clone();
        v.extend(&c.stress_pa);
        if c.stretch.iter().any(|l| *l <= 0.0) {
            v.push(f64::NAN);
        }
        (c.lines.clone(), v)
    };
    located(
        text,
        file,
        parse_stress_curve(text, file, CurveKind::Tension),
        stress,
    )?;
    located(
        text,
        file,
        parse_stress_curve(text, file, CurveKind::Compression),
        stress,
    )?;
    located(text, file, parse_relaxation(text, file), |c| {
        let mut v = c.time_s.clone();
        v.extend(&c.g_r);
        (c.lines.clone(), v)
    })
}

#[test]
fn arbitrary_text_gives_a_located_error_or_a_curve() {
    common::check("csv_text", TEXT_CASES, any::<String>(), |t| {
        readers_are_located(&t).map_err(TestCaseError::fail)
    });
}

#[test]
fn csv_shaped_text_gives_a_located_error_or_a_curve() {
    let name = prop::sample::select(vec![
        "stretch",
        "strain",
        "nominal_stress_mpa",
        "time_s",
        "force_n",
        "modulus_pa",
        "g_r",
        "STRAIN",
        " time_s ",
        "junk",
        "",
        "1.0",
    ]);
    let cell = prop_oneof![
        4 => -2.0..5.0f64,
        1 => any::<f64>(),
        2 => Just(0.0),
    ]
    .prop_map(|x| format!("{x}"))
    .boxed();
    let bad_cell = prop::sample::select(vec![
        "", "nan", "NaN", "inf", "-inf", "1e400", "x", "1,2", " 3 ", "#", "0x1", "1e", "-",
        "1e-310", "1e308", "-1e308", "5e-324",
    ])
    .prop_map(str::to_string);
    let cell = prop_oneof![8 => cell, 1 => bad_cell];
    let line = prop_oneof![
        8 => vec(cell, 1..5).prop_map(|c| c.join(",")),
        1 => prop::sample::select(vec!["", "# comment", "   ", ",,,"]).prop_map(str::to_string),
    ];
    common::check(
        "csv_table",
        TABLE_CASES,
        (
            prop_oneof![
                vec(name, 0..5).prop_map(|h| h.join(",")),
                // Valid headers, so that the rows are read.
                prop::sample::select(vec![
                    "strain,nominal_stress_mpa",
                    "nominal_stress_mpa,stretch",
                    "time_s,force_n",
                    "time_s,modulus_pa,junk",
                    "g_r,time_s",
                ])
                .prop_map(str::to_string),
            ],
            vec(line, 0..12),
            any::<bool>(),
        ),
        |(header, rows, crlf)| {
            let mut t = header;
            for r in rows {
                t.push_str(if crlf { "\r\n" } else { "\n" });
                t.push_str(&r);
            }
            readers_are_located(&t).map_err(TestCaseError::fail)
        },
    );
}

#[test]
fn arbitrary_bytes_in_a_file_give_a_located_error_or_a_curve() {
    let dir = common::scratch("fuzzcsv", "bytes");
    let path = dir.join("data.csv");
    common::check(
        "csv_bytes",
        BYTES_CASES,
        vec(any::<u8>(), 0..300),
        |bytes| {
            std::fs::write(&path, &bytes).unwrap();
            let text = String::from_utf8_lossy(&bytes);
            let stress = |c: &flipflow::material::StressCurve| {
                let mut v = c.stretch.clone();
                v.extend(&c.stress_pa);
                (c.lines.clone(), v)
            };
            located(
                &text,
                &path,
                read_stress_curve(&path, CurveKind::Tension),
                stress,
            )
            .map_err(TestCaseError::fail)?;
            located(&text, &path, read_relaxation(&path), |c| {
                (c.lines.clone(), c.g_r.clone())
            })
            .map_err(TestCaseError::fail)
        },
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_subnormal_first_force_is_refused_not_normalized_to_infinity() {
    // Eq. 9 divides by the first value: 1 N over 1e-310 N is not finite (the reader
    // used to return g_R = inf).
    let text = "time_s,force_n\n0,1e-310\n1,1\n";
    readers_are_located(text).unwrap();
    let e = parse_relaxation(text, Path::new(FILE))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("fuzz/data.csv:3:2: force_n = 1 "), "{e}");
}
