//! Errors of reading, overriding and validating a scenario, and of reading any RON
//! input file.

/// What can go wrong with any RON input file (a scenario, a study) before its values
/// are checked: reading, parsing, and `--set` overrides. Every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Read {
        /// File path.
        file: String,
        /// The operating system's reason.
        message: String,
    },
    /// RON syntax error, unknown field or wrong type, at a line and column.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// File path.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A `--set` path that does not exist.
    #[error("{file}: --set {path}: no such field `{missing}`{hint}")]
    UnknownPath {
        /// File path.
        file: String,
        /// The full path given.
        path: String,
        /// The first component that does not exist.
        missing: String,
        /// A hint listing the fields that do exist there.
        hint: String,
    },
    /// A `--set` assignment that is not of the form `PATH=VALUE` or has a bad value.
    #[error("{file}: --set {assignment}: {message}")]
    Override {
        /// File path.
        file: String,
        /// The assignment as given.
        assignment: String,
        /// What is wrong.
        message: String,
    },
}

/// What went wrong with a scenario; every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read or parsed, or a `--set` override does not apply.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A value that is physically impossible or unusable.
    #[error("{file}: {field} = {value}: {reason}")]
    Invalid {
        /// File path.
        file: String,
        /// Dotted field path, e.g. `machine.main_frame.mass_kg`.
        field: String,
        /// The offending value.
        value: String,
        /// Why, and what to do instead.
        reason: String,
    },
}
