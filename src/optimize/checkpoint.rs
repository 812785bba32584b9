//! Checkpoints of an NSGA-II run: the [`Nsga2State`] after a generation, with the
//! identity of the study it belongs to, as RON (every float in its shortest form that
//! reads back to the same bits; infinite crowding distances as `inf`). Written
//! atomically (`crate::output`), so a run killed while writing leaves the previous
//! checkpoint whole.

use std::path::Path;

use super::nsga2::Nsga2State;

/// The `format` of the checkpoints this version writes.
pub const FORMAT: &str = "flipflow-nsga2-checkpoint/1";

/// A saved run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// [`FORMAT`].
    pub format: String,
    /// The identity of the study (settings, design space and scenario) it continues.
    pub study: String,
    /// The run after its last completed generation.
    pub state: Nsga2State,
}

/// A checkpoint that cannot be written or read.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct CheckpointError {
    /// The checkpoint file.
    pub file: String,
    /// What went wrong, and the fix.
    pub message: String,
}

impl Checkpoint {
    /// Write to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        let err = |message: String| CheckpointError {
            file: path.display().to_string(),
            message,
        };
        let text = ron::ser::to_string(self).map_err(|e| err(e.to_string()))?;
        crate::output::write_atomic(path, format!("{text}\n").as_bytes())
            .map_err(|e| err(format!("cannot write: {e}")))
    }

    /// Read from `path`.
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let err = |message: String| CheckpointError {
            file: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let c: Checkpoint = ron::from_str(&text).map_err(|e| {
            err(format!(
                "not a flipflow NSGA-II checkpoint ({e}); remove it to start the run afresh"
            ))
        })?;
        if c.format != FORMAT {
            return Err(err(format!(
                "checkpoint format {:?}, this flipflow reads {FORMAT:?}; remove it to start the run afresh",
                c.format
            )));
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::{Evaluation, GenerationReport, Individual};

    #[test]
    fn a_checkpoint_reads_back_bit_for_bit() {
        let odd = [
            0.1 + 0.2,
            -0.0,
            f64::MIN_POSITIVE / 3.0,
            1.0e300,
            -1.234_567_890_123_456_7e-7,
        ];
        let ind = |c: f64| Individual {
            x: odd.to_vec(),
            evaluation: Evaluation::constrained(vec![odd[0], odd[4]], vec![odd[2]]),
            violation: odd[2],
            rank: 1,
            crowding: c,
        };
        let state = Nsga2State {
            generation: 3,
            population: vec![ind(f64::INFINITY), ind(0.731_234_5)],
            rng_word_pos: (u128::MAX - 5).to_string(),
            step: Some(odd[4].abs()),
            spreads: odd.to_vec(),
            previous_extremes: vec![odd.to_vec()],
            history: vec![GenerationReport {
                generation: 3,
                max_generations: 300,
                evaluations: 40,
                front_size: 2,
                feasible: 1,
                spread: odd[0],
                mean_spread_change: None,
                mutation_step: Some(odd[3]),
            }],
            evaluations: 40,
            stop: None,
        };
        let c = Checkpoint {
            format: FORMAT.into(),
            study: "0123456789abcdef".into(),
            state,
        };
        let dir = std::env::temp_dir().join(format!("flipflow-checkpoint-{}", std::process::id()));
        let path = dir.join("optimize.checkpoint.ron");
        c.save(&path).unwrap();
        let back = Checkpoint::load(&path).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.state.spreads), bits(&c.state.spreads));
        assert_eq!(bits(&back.state.population[0].x), bits(&odd));
        assert_eq!(back.state.population[0].crowding, f64::INFINITY);
        assert_eq!(back, c);
        std::fs::write(&path, "(format: \"x\")").unwrap();
        let e = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(
            e.contains("optimize.checkpoint.ron") && e.contains("remove it"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
