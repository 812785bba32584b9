//! [`FitFile`]: the identification's fits as a file, `identify_fit.json`, which
//! `flipflow identify` writes and `flipflow screen --identification FILE` reads back.
//!
//! The file holds what the lumped panel element of a particle count n needs and no
//! more: the coefficients of k_ez(n) (Eq. 14) and D(n) (Eq. 17) in the scaled count
//! n / `n_scale`, and the mass rule of Eq. 16 that `flipflow identify` uses for its
//! rows: m(n) = `connected_mass_kg` if it was fixed (`--connected-mass-kg`), else
//! `panel_mass_kg` + n · `particle_mass_kg` (the rig particles' mean mass by their
//! size-class count fractions). c_dz(n) = 2 D(n) √(k_ez(n) m(n)).
//!
//! ```json
//! { "format": "flipflow-identify-fit-1", "scenario": "panel_identify",
//!   "force": "DrivingPoint", "complete": true, "n_scale": 1000.0,
//!   "stiffness_coefficients": [7100.0, 120.0, -30.0],
//!   "loss_factor_coefficients": [0.12, 0.05, 0.0],
//!   "counts": [0, 100, 400, 600, 800],
//!   "panel_mass_kg": 0.236, "particle_mass_kg": 0.0011, "connected_mass_kg": null,
//!   "mount_stretch": 1.04, "omega_rad_s": 70.0 }
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::fit::{N_SCALE, damping_coefficient};
use super::identify::{EndForce, Identification};
use crate::scenario::ParticlesConfig;

/// The value of [`FitFile::format`].
pub const FIT_FORMAT: &str = "flipflow-identify-fit-1";

/// The file name `flipflow identify` writes the fits to.
pub const FIT_FILE_NAME: &str = "identify_fit.json";

/// The identification's fits and mass rule (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitFile {
    /// Always [`FIT_FORMAT`].
    pub format: String,
    /// The identification's scenario name.
    pub scenario: String,
    /// The end force the fits use.
    pub force: EndForce,
    /// Whether every rig run of the identification completed.
    pub complete: bool,
    /// The count scale of the coefficients (the fits are polynomials in n / n_scale).
    pub n_scale: f64,
    /// k_ez(n) = Σ c_j (n / n_scale)^j, N/m.
    pub stiffness_coefficients: Vec<f64>,
    /// D(n) = Σ c_j (n / n_scale)^j.
    pub loss_factor_coefficients: Vec<f64>,
    /// The particle counts identified (the fits' range).
    pub counts: Vec<usize>,
    /// Panel mass, kg.
    pub panel_mass_kg: f64,
    /// Mean mass of one of the rig's particles, kg.
    pub particle_mass_kg: f64,
    /// The mass m of Eq. 16 if it was fixed, kg (else the rule above).
    pub connected_mass_kg: Option<f64>,
    /// The identified panel's `panel_chain.mount_stretch` (a deck whose panels are
    /// mounted otherwise carries other elements: the summary says so).
    pub mount_stretch: f64,
    /// The rig's drive frequency, rad/s.
    pub omega_rad_s: f64,
}

/// A fit file that cannot be used: its path, what is wrong, and the fix.
#[derive(Debug, thiserror::Error)]
#[error(
    "{file}: {reason}; write one with `flipflow identify WORLD --particles 0,400,800` (it writes {FIT_FILE_NAME})"
)]
pub struct FitFileError {
    /// The file.
    pub file: String,
    /// What is wrong with it.
    pub reason: String,
}

impl FitFile {
    /// The fits of `id`, whose rig particles are `particles`, from scenario `scenario`.
    pub fn of(
        id: &Identification,
        particles: &ParticlesConfig,
        scenario: &str,
        mount_stretch: f64,
        omega_rad_s: f64,
    ) -> Self {
        let fractions = particles.fractions();
        let particle_mass_kg = particles
            .size_classes
            .iter()
            .zip(&fractions)
            .map(|(c, f)| f * particles.density_kg_m3 * crate::dem::sphere_volume(c.radius_m))
            .sum();
        Self {
            format: FIT_FORMAT.into(),
            scenario: scenario.into(),
            force: id.force,
            complete: id.end.is_complete(),
            n_scale: N_SCALE,
            stiffness_coefficients: id.stiffness_fit.coefficients.clone(),
            loss_factor_coefficients: id.loss_factor_fit.coefficients.clone(),
            counts: id.rows.iter().map(|r| r.particles).collect(),
            panel_mass_kg: id.panel_mass_kg,
            particle_mass_kg,
            connected_mass_kg: id.connected_mass_kg,
            mount_stretch,
            omega_rad_s,
        }
    }

    /// Read and check a fit file.
    pub fn read(path: &Path) -> Result<Self, FitFileError> {
        let file = path.display().to_string();
        let bad = |reason: String| FitFileError {
            file: file.clone(),
            reason,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read it ({e})")))?;
        let fit: Self = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not an identification fit ({e})")))?;
        fit.check().map_err(bad)?;
        Ok(fit)
    }

    /// Write the fits to `path` (under a temporary name, renamed when complete).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let json = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        crate::output::write_atomic(path, json.as_bytes())
    }

    /// The first field that makes the fits unusable, as "field …: reason".
    fn check(&self) -> Result<(), String> {
        if self.format != FIT_FORMAT {
            return Err(format!(
                "format = {:?}: expected {FIT_FORMAT:?}",
                self.format
            ));
        }
        let poly = |name: &str, c: &[f64]| {
            if c.is_empty() || c.iter().any(|v| !v.is_finite()) {
                Err(format!(
                    "{name} = {c:?}: needs at least one coefficient, all finite (an identification with no completed count has none)"
                ))
            } else {
                Ok(())
            }
        };
        poly("stiffness_coefficients", &self.stiffness_coefficients)?;
        poly("loss_factor_coefficients", &self.loss_factor_coefficients)?;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v}: must be positive"))
            }
        };
        positive("n_scale", self.n_scale)?;
        positive("mount_stretch", self.mount_stretch)?;
        positive("omega_rad_s", self.omega_rad_s)?;
        positive("panel_mass_kg", self.panel_mass_kg)?;
        if !(self.particle_mass_kg.is_finite() && self.particle_mass_kg >= 0.0) {
            return Err(format!(
                "particle_mass_kg = {}: must be a mass ≥ 0",
                self.particle_mass_kg
            ));
        }
        if let Some(m) = self.connected_mass_kg {
            positive("connected_mass_kg", m)?;
        }
        if self.counts.is_empty() {
            return Err("counts = []: the fit identified no particle count".into());
        }
        Ok(())
    }

    fn eval(&self, c: &[f64], n: f64) -> f64 {
        let x = n / self.n_scale;
        c.iter().rev().fold(0.0, |acc, c| acc * x + c)
    }

    /// k_ez(n), N/m (Eq. 14).
    pub fn stiffness_n_per_m(&self, n: f64) -> f64 {
        self.eval(&self.stiffness_coefficients, n)
    }

    /// D(n) (Eq. 17).
    pub fn loss_factor(&self, n: f64) -> f64 {
        self.eval(&self.loss_factor_coefficients, n)
    }

    /// The mass m of Eq. 16 for n particles, kg.
    pub fn mass_kg(&self, n: f64) -> f64 {
        self.connected_mass_kg
            .unwrap_or(self.panel_mass_kg + n * self.particle_mass_kg)
    }

    /// c_dz(n) = 2 D(n) √(k_ez(n) m(n)), N·s/m (Eq. 16).
    pub fn damping_n_s_per_m(&self, n: f64) -> f64 {
        damping_coefficient(
            self.loss_factor(n),
            self.stiffness_n_per_m(n),
            self.mass_kg(n),
        )
    }

    /// The counts' range, (smallest, largest).
    pub fn count_range(&self) -> (usize, usize) {
        let lo = self.counts.iter().copied().min().unwrap_or(0);
        let hi = self.counts.iter().copied().max().unwrap_or(0);
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> FitFile {
        FitFile {
            format: FIT_FORMAT.into(),
            scenario: "t".into(),
            force: EndForce::DrivingPoint,
            complete: true,
            n_scale: 1000.0,
            stiffness_coefficients: vec![7000.0, 2000.0, -500.0],
            loss_factor_coefficients: vec![0.1, 0.05],
            counts: vec![0, 400, 800],
            panel_mass_kg: 0.25,
            particle_mass_kg: 0.001,
            connected_mass_kg: None,
            mount_stretch: 1.04,
            omega_rad_s: 70.0,
        }
    }

    #[test]
    fn evaluates_the_polynomials_and_the_mass_rule() {
        let f = sample();
        let n = 300.0;
        let k = 7000.0 + 2000.0 * 0.3 - 500.0 * 0.09;
        assert!((f.stiffness_n_per_m(n) - k).abs() < 1e-9);
        let d = 0.1 + 0.05 * 0.3;
        let m = 0.25 + 300.0 * 0.001;
        assert!((f.damping_n_s_per_m(n) - 2.0 * d * (k * m).sqrt()).abs() < 1e-9);
        let fixed = FitFile {
            connected_mass_kg: Some(2.0),
            ..sample()
        };
        assert_eq!(fixed.mass_kg(n), 2.0);
    }

    #[test]
    fn a_bad_field_is_named() {
        let mut f = sample();
        f.stiffness_coefficients = vec![f64::NAN];
        assert!(f.check().unwrap_err().starts_with("stiffness_coefficients"));
        let mut f = sample();
        f.format = "x".into();
        assert!(f.check().unwrap_err().starts_with("format"));
        let mut f = sample();
        f.panel_mass_kg = 0.0;
        assert!(f.check().unwrap_err().starts_with("panel_mass_kg"));
        assert!(sample().check().is_ok());
    }
}
