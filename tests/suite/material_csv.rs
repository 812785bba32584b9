//! The test-data CSV format: good files parse (units converted, comments skipped,
//! Eq. 9 applied), and every kind of bad input is an error naming file, line and
//! column.

use std::path::Path;

use flipflow::material::DataError;
use flipflow::material::data::{CurveKind, parse_relaxation, parse_stress_curve};

fn stress(text: &str, kind: CurveKind) -> Result<flipflow::material::StressCurve, DataError> {
    parse_stress_curve(text, Path::new("u.csv"), kind)
}

/// The cell error that `text` gives: its kind, line, column (1-based) and message.
fn cell_error(text: &str, kind: CurveKind) -> (&'static str, usize, usize, String) {
    let e = stress(text, kind).unwrap_err();
    let message = e.to_string();
    match e {
        DataError::NonNumeric { line, column, .. } => ("NonNumeric", line, column, message),
        DataError::NotFinite { line, column, .. } => ("NotFinite", line, column, message),
        DataError::OutOfRange { line, column, .. } => ("OutOfRange", line, column, message),
        other => panic!("not a cell error: {other:?}"),
    }
}

#[test]
fn good_stress_file_parses_in_si() {
    let c = stress(
        "# comment\n\nstretch,nominal_stress_mpa,note\n1.5,2.0,x\n2.0,3.5,y\n",
        CurveKind::Tension,
    )
    .unwrap();
    assert_eq!(c.stretch, vec![1.5, 2.0]);
    assert_eq!(c.stress_pa, vec![2.0e6, 3.5e6]);
    assert_eq!(c.lines, vec![4, 5]);
    let s = stress(
        "nominal_stress_mpa,strain\n-1.0,-0.2\n",
        CurveKind::Compression,
    )
    .unwrap();
    assert!((s.stretch[0] - 0.8).abs() < 1e-15);
}

#[test]
fn missing_column_names_file_line_and_column() {
    let e = stress("strain,stress\n0.1,1\n", CurveKind::Tension).unwrap_err();
    assert!(matches!(e, DataError::MissingColumn { line: 1, .. }));
    let m = e.to_string();
    assert!(
        m.starts_with("u.csv:1:") && m.contains("`nominal_stress_mpa`"),
        "{m}"
    );
    let e = stress("lambda,nominal_stress_mpa\n1.1,1\n", CurveKind::Tension).unwrap_err();
    assert!(e.to_string().contains("`stretch` or `strain`"), "{e}");
}

#[test]
fn non_numeric_cell_names_line_and_column() {
    let (kind, line, column, m) = cell_error(
        "strain,nominal_stress_mpa\n0.1,1.0\n0.2,abc\n",
        CurveKind::Tension,
    );
    assert_eq!((kind, line, column), ("NonNumeric", 3, 2), "{m}");
    assert!(m.starts_with("u.csv:3:2:") && m.contains("abc"), "{m}");
}

#[test]
fn nan_is_rejected_with_line_and_column() {
    let (kind, line, column, m) = cell_error(
        "strain,nominal_stress_mpa\n0.1,1.0\n0.2,2.0\nNaN,3.0\n",
        CurveKind::Tension,
    );
    assert_eq!((kind, line, column), ("NotFinite", 4, 1), "{m}");
    assert!(m.starts_with("u.csv:4:1:"), "{m}");
    let (kind, line, column, m) =
        cell_error("strain,nominal_stress_mpa\n0.1,inf\n", CurveKind::Tension);
    assert_eq!((kind, line, column), ("NotFinite", 2, 2), "{m}");
}

#[test]
fn negative_stretch_is_rejected() {
    let (kind, line, column, m) = cell_error(
        "stretch,nominal_stress_mpa\n1.2,1.0\n-0.5,1.0\n",
        CurveKind::Tension,
    );
    assert_eq!((kind, line, column), ("OutOfRange", 3, 1), "{m}");
    assert!(m.starts_with("u.csv:3:1: stretch = -0.5"), "{m}");
    // A strain of −1 or less is a stretch of zero or less.
    let (kind, line, column, m) = cell_error(
        "strain,nominal_stress_mpa\n-1.2,-1.0\n",
        CurveKind::Compression,
    );
    assert_eq!((kind, line, column), ("OutOfRange", 2, 1), "{m}");
}

#[test]
fn compression_file_must_hold_compression() {
    let (kind, line, column, m) = cell_error(
        "strain,nominal_stress_mpa\n0.1,-1.0\n",
        CurveKind::Compression,
    );
    assert_eq!((kind, line, column), ("OutOfRange", 2, 1), "{m}");
    let (kind, line, column, m) = cell_error(
        "strain,nominal_stress_mpa\n-0.1,1.0\n",
        CurveKind::Compression,
    );
    assert_eq!((kind, line, column), ("OutOfRange", 2, 2), "{m}");
}

#[test]
fn header_and_row_shape_are_checked() {
    let e = stress("0.1,1.0\n0.2,2.0\n", CurveKind::Tension).unwrap_err();
    assert!(matches!(e, DataError::NoHeader { .. }));
    let e = stress("", CurveKind::Tension).unwrap_err();
    assert!(matches!(e, DataError::NoHeader { .. }));
    let e = stress("strain,nominal_stress_mpa\n0.1\n", CurveKind::Tension).unwrap_err();
    assert!(matches!(
        e,
        DataError::FieldCount {
            line: 2,
            expected: 2,
            found: 1,
            ..
        }
    ));
    let e = stress(
        "strain,stretch,nominal_stress_mpa\n0.1,1.1,1\n",
        CurveKind::Tension,
    )
    .unwrap_err();
    assert!(matches!(e, DataError::AmbiguousColumns { .. }));
    let e = stress("strain,nominal_stress_mpa\n", CurveKind::Tension).unwrap_err();
    assert!(matches!(e, DataError::TooFewPoints { points: 0, .. }));
}

#[test]
fn relaxation_is_normalized_by_the_t0_value() {
    let r = parse_relaxation(
        "time_s,force_n\n0,200\n10,180\n100,150\n",
        Path::new("r.csv"),
    )
    .unwrap();
    assert_eq!(r.g_r, vec![1.0, 0.9, 0.75]);
    let r = parse_relaxation("g_r,time_s\n0.95,5\n0.9,10\n", Path::new("r.csv")).unwrap();
    assert_eq!(r.g_r, vec![0.95, 0.9]);
    assert_eq!(r.time_s, vec![5.0, 10.0]);
}

#[test]
fn unsorted_relaxation_times_name_line_and_column() {
    let e =
        parse_relaxation("force_n,time_s\n200,0\n190,10\n185,5\n", Path::new("r.csv")).unwrap_err();
    assert!(
        matches!(
            e,
            DataError::UnsortedTime {
                line: 4,
                column: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("r.csv:4:2:"), "{e}");
    // Repeated times are unsorted too.
    let e = parse_relaxation("time_s,g_r\n1,1\n1,0.9\n", Path::new("r.csv")).unwrap_err();
    assert!(matches!(e, DataError::UnsortedTime { line: 3, .. }));
}

#[test]
fn relaxation_force_needs_a_t0_row_and_a_positive_start() {
    let e = parse_relaxation("time_s,force_n\n1,200\n2,190\n", Path::new("r.csv")).unwrap_err();
    assert!(matches!(
        e,
        DataError::OutOfRange {
            line: 2,
            column: 1,
            ..
        }
    ));
    let e = parse_relaxation("time_s,modulus_pa\n0,0\n2,190\n", Path::new("r.csv")).unwrap_err();
    assert!(matches!(
        e,
        DataError::OutOfRange {
            line: 2,
            column: 2,
            ..
        }
    ));
    let e = parse_relaxation("time_s,force_n\n-1,200\n", Path::new("r.csv")).unwrap_err();
    assert!(matches!(
        e,
        DataError::OutOfRange {
            line: 2,
            column: 1,
            ..
        }
    ));
    let e = parse_relaxation("time_s\n0\n", Path::new("r.csv")).unwrap_err();
    assert!(
        e.to_string().contains("`force_n` or `modulus_pa` or `g_r`"),
        "{e}"
    );
}
