//! Robustness: the scenario loader never panics. On arbitrary text, on deeply nested
//! brackets and on world files mutated at random (bytes deleted, tokens inserted,
//! spans duplicated, numbers replaced by extremes), `Scenario::from_ron_str` and then
//! `validate` either accept the text or return an error that names the place: a syntax
//! error the origin with a line inside the text and a column ≥ 1, a validation error
//! the origin and a field path that exists in the scenario.

use crate::common;
use crate::prop_ron_roundtrip::WORLDS;

use flipflow::scenario::{Scenario, ScenarioError};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;
use serde_json::Value;

/// Cases of arbitrary text.
const TEXT_CASES: u32 = 3000;
/// Cases of mutated world files.
const MUTATION_CASES: u32 = 3000;
/// Cases of nested brackets (up to 20 000 deep).
const NESTING_CASES: u32 = 64;

const ORIGIN: &str = "fuzz/world.ron";

/// Whether `path` (dotted, with `[i]` indices) names a value in the serialised
/// scenario, walking through enum variants as `--set` does.
pub fn field_exists(s: &Scenario, path: &str) -> bool {
    let mut node = serde_json::to_value(s).unwrap();
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        if let Value::Object(m) = &node
            && !m.contains_key(name)
            && m.len() == 1
            && m.keys().all(|k| k.starts_with(char::is_uppercase))
        {
            node = m.values().next().unwrap().clone();
        }
        let Some(next) = node.get(name) else {
            return false;
        };
        node = match index {
            Some(i) => match next.get(i) {
                Some(v) => v.clone(),
                None => return false,
            },
            None => next.clone(),
        };
    }
    true
}

/// Parse and validate `text`; `Err` describes a panic-free failure that does not name
/// its place.
pub fn load_is_located(text: &str) -> Result<(), String> {
    let mut s = match Scenario::from_ron_str(text, ORIGIN) {
        Ok(s) => s,
        Err(e) => {
            let msg = e.to_string();
            let ScenarioError::Syntax {
                file, line, column, ..
            } = &e
            else {
                return Err(format!("parse error of another kind: {msg}"));
            };
            let lines = text.split('\n').count();
            if file != ORIGIN || *line == 0 || *line > lines || *column == 0 {
                return Err(format!("badly located ({lines} lines): {msg}"));
            }
            if !msg.starts_with(&format!("{ORIGIN}:{line}:{column}: ")) || msg.contains('\n') {
                return Err(format!("message not `file:line:column: …` on one line: {msg:?}"));
            }
            return Ok(());
        }
    };
    // As `Scenario::load_with` does after parsing.
    s.source = Some(ORIGIN.into());
    match s.validate() {
        Ok(()) => {
            // What loads must also write out (`flipflow show`).
            let _ = s.to_ron();
            Ok(())
        }
        Err(e) => {
            let msg = e.to_string();
            match &e {
                ScenarioError::Invalid { file, field, .. }
                    if file == ORIGIN && field_exists(&s, field) && !msg.contains('\n') =>
                {
                    Ok(())
                }
                _ => Err(format!("validation error without an existing field: {msg:?}")),
            }
        }
    }
}

fn world_texts() -> Vec<String> {
    WORLDS
        .iter()
        .map(|w| {
            std::fs::read_to_string(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("worlds")
                    .join(w),
            )
            .unwrap()
        })
        .collect()
}

#[test]
fn arbitrary_text_gives_a_located_error_or_a_scenario() {
    // Any string, and strings made of RON's own punctuation and words, which get
    // further into the parser.
    let ron_ish = vec(
        prop::sample::select(vec![
            "(", ")", "[", "]", "{", "}", ",", ":", "\"", "'", "Some(", "None", "machine", "solver",
            "name", "seed", "1", "-1", "1e400", "NaN", "inf", "0x10", "true", "\n", " ", "//",
            "/*", "*/", "r#\"", "é", "\u{0}", "x0_policy", "Fixed", "PeakToPeak",
        ]),
        0..60,
    )
    .prop_map(|v| v.concat());
    common::check(
        "scenario_loader_text",
        TEXT_CASES,
        prop_oneof![any::<String>(), ron_ish],
        |text| load_is_located(&text).map_err(TestCaseError::fail),
    );
}

#[test]
fn deep_nesting_is_refused_without_overflowing_the_stack() {
    common::check(
        "scenario_loader_nesting",
        NESTING_CASES,
        (prop::sample::select(vec!["(", "[", "{", "Some(", "machine: ("]), 1usize..20_000),
        |(open, depth)| load_is_located(&open.repeat(depth)).map_err(TestCaseError::fail),
    );
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(Index, usize),
    Insert(Index, &'static str),
    Duplicate(Index, usize),
    Number(Index, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop::sample::select(vec![
        "(", ")", "[", "]", ",", ":", "\"", "Some(", "None", "-", "0", "1e309", "-1e309", "NaN",
        "inf", "1e-320", "18446744073709551616", "4294967296", "-0", "true", "\n", "//", "é",
        "x0_mm: 5,", "unknown_field: 1,", "Fixed(x0_mm: 1)", "PreviousPeriod", "count: 0,",
    ]);
    let number = prop::sample::select(vec![
        "0", "-1", "1e309", "NaN", "inf", "-inf", "1e-320", "4294967296", "1e18", "0.0", "-0.0",
        "5e-324", "1.7976931348623157e308",
    ]);
    prop_oneof![
        (any::<Index>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<Index>(), token).prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<Index>(), 1usize..200).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        (any::<Index>(), number).prop_map(|(i, t)| Mutation::Number(i, t)),
    ]
}

/// Apply `m` to `text` on char boundaries.
fn mutate(text: &str, m: &Mutation) -> String {
    let mut c: Vec<char> = text.chars().collect();
    let n = c.len().max(1);
    match m {
        Mutation::Delete(i, len) => {
            let a = i.index(n).min(c.len());
            let b = (a + len).min(c.len());
            c.drain(a..b);
        }
        Mutation::Insert(i, t) => {
            let a = i.index(n).min(c.len());
            c.splice(a..a, t.chars());
        }
        Mutation::Duplicate(i, len) => {
            let a = i.index(n).min(c.len());
            let b = (a + len).min(c.len());
            let span: Vec<char> = c[a..b].to_vec();
            c.splice(b..b, span);
        }
        Mutation::Number(i, t) => {
            // Replace the number nearest after the position.
            let a = i.index(n).min(c.len());
            if let Some(start) = (a..c.len()).find(|&k| c[k].is_ascii_digit()) {
                let mut end = start;
                while end < c.len() && (c[end].is_ascii_alphanumeric() || "._-+".contains(c[end])) {
                    end += 1;
                }
                c.splice(start..end, t.chars());
            }
        }
    }
    c.into_iter().collect()
}

#[test]
fn mutated_world_files_give_a_located_error_or_a_scenario() {
    let texts = world_texts();
    common::check(
        "scenario_loader_mutations",
        MUTATION_CASES,
        (0..texts.len(), vec(mutation(), 1..6)),
        |(w, ms)| {
            let mut t = texts[w].clone();
            for m in &ms {
                t = mutate(&t, m);
            }
            load_is_located(&t).map_err(|e| TestCaseError::fail(format!("{e}\n--- text:\n{t}")))
        },
    );
}
