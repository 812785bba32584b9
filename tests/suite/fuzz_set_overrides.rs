//! Robustness: `--set PATH=VALUE` never panics. Arbitrary assignment strings, and real
//! field paths of every world file with arbitrary values (any text, numbers of every
//! size, JSON fragments, enum-like names), either change the scenario — which then
//! validates or fails naming an existing field — or fail with a one-line error that
//! names the file and the assignment (`PATH=VALUE` given) or the missing field.

use crate::common;
use crate::common::scenario_check::{ORIGIN, field_exists};
use crate::prop_ron_roundtrip::{leaves, worlds};

use flipflow::scenario::{InputError, Scenario, ScenarioError};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;

/// Cases of arbitrary assignment strings.
const TEXT_CASES: u32 = 3000;
/// Cases of real paths with arbitrary values (1–4 assignments each).
const PATH_CASES: u32 = 3000;

/// Apply `sets` to `s`; `Err` describes a panic-free failure that does not name its
/// place.
fn set_is_located(s: &Scenario, sets: &[String]) -> Result<(), String> {
    let mut t = s.clone();
    match t.apply_overrides(sets) {
        Ok(()) => match t.validate() {
            Ok(()) => Ok(()),
            Err(e @ ScenarioError::Invalid { .. }) => {
                let ScenarioError::Invalid { file, field, .. } = &e else {
                    unreachable!()
                };
                if file == ORIGIN && field_exists(&t, field) {
                    Ok(())
                } else {
                    Err(format!("validation error without an existing field: {e}"))
                }
            }
            Err(e) => Err(format!("validation error of another kind: {e}")),
        },
        Err(e) => {
            let msg = e.to_string();
            if msg.contains('\n') || !msg.starts_with(&format!("{ORIGIN}: --set ")) {
                return Err(format!("not one line naming the file and --set: {msg:?}"));
            }
            match &e {
                ScenarioError::Input(InputError::UnknownPath { path, missing, .. }) => {
                    let given = sets
                        .iter()
                        .any(|a| a.split_once('=').is_some_and(|(p, _)| p.trim() == path));
                    if given && path.split('.').any(|p| p == missing) {
                        Ok(())
                    } else {
                        Err(format!("unknown path not one of the assignments: {msg:?}"))
                    }
                }
                ScenarioError::Input(InputError::Override { assignment, .. }) => {
                    if sets.iter().any(|a| assignment.contains(a.as_str())) {
                        Ok(())
                    } else {
                        Err(format!("override error not naming the assignment: {msg:?}"))
                    }
                }
                _ => Err(format!("override error of another kind: {msg:?}")),
            }
        }
    }
}

fn scenarios() -> Vec<Scenario> {
    let mut v = worlds();
    v.push(Scenario::default());
    for s in &mut v {
        s.source = Some(ORIGIN.into());
    }
    v
}

#[test]
fn arbitrary_assignments_give_a_located_error_or_a_change() {
    let all = scenarios();
    let assignment = prop_oneof![
        any::<String>(),
        // Path-like text: words, dots and an `=`.
        (
            "[a-z_.]{0,40}",
            prop::sample::select(vec!["=", "==", " = ", ""]),
            any::<String>()
        )
            .prop_map(|(p, e, v)| format!("{p}{e}{v}")),
    ];
    common::check(
        "set_text",
        TEXT_CASES,
        (0..all.len(), vec(assignment, 1..3)),
        |(w, sets)| set_is_located(&all[w], &sets).map_err(TestCaseError::fail),
    );
}

#[test]
fn real_paths_with_arbitrary_values_give_a_located_error_or_a_change() {
    let all = scenarios();
    let paths: Vec<Vec<String>> = all
        .iter()
        .map(|s| leaves(s).into_iter().map(|(p, _)| p).collect())
        .collect();
    let value = prop_oneof![
        any::<String>(),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        any::<u128>().prop_map(|x| x.to_string()),
        prop::sample::select(vec![
            "",
            "None",
            "null",
            "true",
            "[]",
            "[1, 2",
            "{}",
            "{\"Fixed\": {}}",
            "{\"Fixed\": {\"x0_mm\": 5}}",
            "{\"A\": 1, \"B\": 2}",
            "\"quoted\"",
            "PeakToPeak",
            "GrunwaldLetnikov",
            "NotAVariant",
            "1e400",
            "-1e400",
            "NaN",
            "inf",
            "[1e400]",
            "18446744073709551616",
            "-0",
            "0x10",
            "1_000",
        ])
        .prop_map(str::to_string),
    ];
    // A real path, sometimes with a component added, dropped or doubled.
    let edit = prop::sample::select(vec!["", ".x", ".0", "..", "[0]", " "]);
    common::check(
        "set_paths",
        PATH_CASES,
        (0..all.len(), vec((any::<Index>(), edit, value), 1..4)),
        |(w, sets)| {
            let sets: Vec<String> = sets
                .iter()
                .map(|(i, e, v)| format!("{}{e}={v}", i.get(&paths[w])))
                .collect();
            set_is_located(&all[w], &sets).map_err(TestCaseError::fail)
        },
    );
}
