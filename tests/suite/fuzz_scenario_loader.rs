//! Robustness: the scenario loader never panics. On arbitrary text, on deeply nested
//! brackets and on world files mutated at random (bytes deleted, tokens inserted,
//! spans duplicated, numbers replaced by extremes), `Scenario::from_ron_str` and then
//! `validate` either accept the text or return an error that names the place: a syntax
//! error the origin with a line inside the text and a column ≥ 1, a validation error
//! the origin and a field path that exists in the scenario; an accepted scenario writes
//! out with `to_ron` and reads back the same. The seed corpus of the `cargo fuzz`
//! target (`fuzz/corpus/scenario_loader/`) is replayed through the same check.

use crate::common;
use crate::common::scenario_check::{Outcome, load_is_located};
use crate::prop_ron_roundtrip::WORLDS;

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;

/// Cases of arbitrary text.
const TEXT_CASES: u32 = 3000;
/// Cases of mutated world files.
const MUTATION_CASES: u32 = 3000;
/// Cases of nested brackets (up to 20 000 deep).
const NESTING_CASES: u32 = 64;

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
            "(",
            ")",
            "[",
            "]",
            "{",
            "}",
            ",",
            ":",
            "\"",
            "'",
            "Some(",
            "None",
            "machine",
            "solver",
            "name",
            "seed",
            "1",
            "-1",
            "1e400",
            "NaN",
            "inf",
            "0x10",
            "true",
            "\n",
            " ",
            "//",
            "/*",
            "*/",
            "r#\"",
            "é",
            "\u{0}",
            "x0_policy",
            "Fixed",
            "PeakToPeak",
        ]),
        0..60,
    )
    .prop_map(|v| v.concat());
    common::check(
        "scenario_loader_text",
        TEXT_CASES,
        prop_oneof![any::<String>(), ron_ish],
        |text| {
            load_is_located(&text)
                .map(drop)
                .map_err(TestCaseError::fail)
        },
    );
}

#[test]
fn deep_nesting_is_refused_without_overflowing_the_stack() {
    common::check(
        "scenario_loader_nesting",
        NESTING_CASES,
        (
            prop::sample::select(vec!["(", "[", "{", "Some(", "machine: ("]),
            1usize..20_000,
        ),
        |(open, depth)| {
            load_is_located(&open.repeat(depth))
                .map(drop)
                .map_err(TestCaseError::fail)
        },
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
        "(",
        ")",
        "[",
        "]",
        ",",
        ":",
        "\"",
        "Some(",
        "None",
        "-",
        "0",
        "1e309",
        "-1e309",
        "NaN",
        "inf",
        "1e-320",
        "18446744073709551616",
        "4294967296",
        "-0",
        "true",
        "\n",
        "//",
        "é",
        "x0_mm: 5,",
        "unknown_field: 1,",
        "Fixed(x0_mm: 1)",
        "PreviousPeriod",
        "count: 0,",
    ]);
    let number = prop::sample::select(vec![
        "0",
        "-1",
        "1e309",
        "NaN",
        "inf",
        "-inf",
        "1e-320",
        "4294967296",
        "1e18",
        "0.0",
        "-0.0",
        "5e-324",
        "1.7976931348623157e308",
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
    let outcomes = std::sync::Mutex::new([0usize; 3]);
    common::check(
        "scenario_loader_mutations",
        MUTATION_CASES,
        (0..texts.len(), vec(mutation(), 1..6)),
        |(w, ms)| {
            let mut t = texts[w].clone();
            for m in &ms {
                t = mutate(&t, m);
            }
            let o = load_is_located(&t)
                .map_err(|e| TestCaseError::fail(format!("{e}\n--- text:\n{t}")))?;
            let k = match o {
                Outcome::Syntax => 0,
                Outcome::Invalid => 1,
                Outcome::Valid => 2,
            };
            outcomes.lock().unwrap()[k] += 1;
            Ok(())
        },
    );
    let [syntax, invalid, valid] = outcomes.into_inner().unwrap();
    eprintln!("mutated worlds: {syntax} syntax errors, {invalid} validation errors, {valid} valid");
    // The mutations reach every stage: parse errors, validation, valid scenarios.
    assert!(syntax > 0 && invalid > 0 && valid > 0);
}

#[test]
fn the_fuzz_corpus_replays_without_a_failure() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/scenario_loader");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        // The loader reads files as UTF-8 text; other bytes are a read error before it.
        if let Ok(text) = std::str::from_utf8(&bytes) {
            load_is_located(text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
        n += 1;
    }
    assert!(n >= 5, "seed corpus of {n} files in {}", dir.display());
}
