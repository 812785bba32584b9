//! The scenario loader's robustness check, shared by the property tests
//! (`fuzz_scenario_loader`) and the `cargo fuzz` target (`fuzz/`, which includes this
//! file by path): parse and validate a text as `Scenario::load_with` does, and say
//! whether the outcome names its place. Uses only `flipflow` and `serde_json`.

use flipflow::scenario::{InputError, Scenario, ScenarioError};
use serde_json::Value;

/// The origin the checked texts are given in errors.
pub const ORIGIN: &str = "fuzz/world.ron";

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

/// How a text that passed the check fared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// A located syntax (or type) error.
    Syntax,
    /// Parsed, then a validation error naming an existing field.
    Invalid,
    /// A valid scenario (which writes out and reads back the same).
    Valid,
}

/// Parse and validate `text`; `Err` describes a panic-free failure that does not name
/// its place.
pub fn load_is_located(text: &str) -> Result<Outcome, String> {
    let mut s = match Scenario::from_ron_str(text, ORIGIN) {
        Ok(s) => s,
        Err(e) => {
            let msg = e.to_string();
            let ScenarioError::Input(InputError::Syntax {
                file, line, column, ..
            }) = &e
            else {
                return Err(format!("parse error of another kind: {msg}"));
            };
            let lines = text.split('\n').count();
            if file != ORIGIN || *line == 0 || *line > lines || *column == 0 {
                return Err(format!("badly located ({lines} lines): {msg}"));
            }
            if !msg.starts_with(&format!("{ORIGIN}:{line}:{column}: ")) || msg.contains('\n') {
                return Err(format!(
                    "message not `file:line:column: …` on one line: {msg:?}"
                ));
            }
            return Ok(Outcome::Syntax);
        }
    };
    // As `Scenario::load_with` does after parsing.
    s.source = Some(ORIGIN.into());
    match s.validate() {
        Ok(()) => {
            // What loads must also write out (`flipflow show`) and read back the same.
            let text = s.to_ron();
            match Scenario::from_ron_str(&text, ORIGIN) {
                Ok(back) if back.to_ron() == text => Ok(Outcome::Valid),
                Ok(_) => Err(format!("to_ron does not read back the same:\n{text}")),
                Err(e) => Err(format!("to_ron does not parse: {e}\n{text}")),
            }
        }
        Err(e) => {
            let msg = e.to_string();
            match &e {
                ScenarioError::Invalid { file, field, .. }
                    if file == ORIGIN && field_exists(&s, field) && !msg.contains('\n') =>
                {
                    Ok(Outcome::Invalid)
                }
                _ => Err(format!(
                    "validation error without an existing field: {msg:?}"
                )),
            }
        }
    }
}
