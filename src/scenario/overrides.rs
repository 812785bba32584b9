//! `--set PATH=VALUE` on the serialised tree of any input file (scenario, study).
//!
//! The value is serialised to a JSON tree, each path is walked by field name, the
//! value replaced, and the tree deserialised again, so types and unknown fields are
//! checked by the same serde code that reads RON files.

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::InputError;

/// `value` with every `PATH=VALUE` assignment of `overrides` applied, in order; paths
/// are the RON field names (`machine.floating_frame.mass_kg=1505.35`), values numbers,
/// booleans, lists (`[1, 2, 3]`), `None` or names (enum variants such as
/// `PeakToPeak`). `origin` names the file in errors, `example` is a valid assignment
/// shown when one is not of the form `PATH=VALUE`.
pub fn overridden<T: Serialize + DeserializeOwned>(
    value: &T,
    overrides: &[String],
    origin: &str,
    example: &str,
) -> Result<T, InputError> {
    let mut tree = serde_json::to_value(value).map_err(|e| InputError::Override {
        file: origin.into(),
        assignment: overrides.join(" "),
        message: e.to_string(),
    })?;
    for o in overrides {
        apply(&mut tree, o, origin, example)?;
    }
    serde_json::from_value(tree).map_err(|e| InputError::Override {
        file: origin.into(),
        assignment: overrides.join(" "),
        message: e.to_string(),
    })
}

/// Apply one `PATH=VALUE` assignment to `tree`.
fn apply(
    tree: &mut Value,
    assignment: &str,
    origin: &str,
    example: &str,
) -> Result<(), InputError> {
    let Some((path, raw)) = assignment.split_once('=') else {
        return Err(InputError::Override {
            file: origin.into(),
            assignment: assignment.into(),
            message: format!("expected PATH=VALUE, e.g. {example}"),
        });
    };
    let path = path.trim();
    let value = parse_value(raw.trim());
    let mut node = tree;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        // Externally tagged enum variants with data ({"Variant": {...}}) are walked
        // through transparently, so `machine.shear_springs.x0_policy.min_mm` works.
        let variant = match &*node {
            Value::Object(map) if !map.contains_key(*part) && map.len() == 1 => map
                .keys()
                .next()
                .filter(|k| k.chars().next().is_some_and(char::is_uppercase))
                .cloned(),
            _ => None,
        };
        if let Some(v) = variant {
            node = node.get_mut(&v).expect("present");
        }
        let Value::Object(map) = node else {
            return Err(unknown(origin, path, part, "this value has no fields"));
        };
        if !map.contains_key(*part) {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            let hint = format!(
                "; fields here: {}",
                keys.iter()
                    .map(|k| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            return Err(unknown(origin, path, part, &hint));
        }
        if last {
            map.insert((*part).to_string(), value);
            return Ok(());
        }
        node = map.get_mut(*part).expect("checked");
    }
    Ok(())
}

fn unknown(origin: &str, path: &str, part: &str, hint: &str) -> InputError {
    InputError::UnknownPath {
        file: origin.into(),
        path: path.into(),
        missing: part.into(),
        hint: hint.into(),
    }
}

/// Numbers, booleans, lists and quoted strings parse as JSON; anything else is a bare
/// name (an enum variant such as `PeakToPeak`).
fn parse_value(raw: &str) -> Value {
    if raw == "None" {
        return Value::Null;
    }
    serde_json::from_str(raw).unwrap_or_else(|_| Value::String(raw.to_string()))
}
