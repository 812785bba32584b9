//! The one RON reader for every flipflow input file (scenarios, optimisation studies):
//! the same extensions (`Some(…)` may be omitted), the same error position, and the
//! same `--set` overrides ([`load_ron`]).

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::InputError;

/// Parse RON text into `T` with implicit `Some`; `origin` names the text in errors.
pub fn parse_ron<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, InputError> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str::<T>(text)
        .map_err(|e| InputError::Syntax {
            file: origin.to_string(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
}

/// Read and parse the RON file at `path`.
pub fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| InputError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    parse_ron(&text, &file)
}

/// Read and parse the RON file at `path`, then apply the `PATH=VALUE` `overrides` (see
/// [`super::overrides`]; `example` is an assignment shown when one is malformed).
pub fn load_ron<T: Serialize + DeserializeOwned>(
    path: &Path,
    overrides: &[String],
    example: &str,
) -> Result<T, InputError> {
    let value: T = read_ron(path)?;
    super::overridden(&value, overrides, &path.display().to_string(), example)
}
