//! Scenarios: the typed, validated contents of a `worlds/*.ron` file.
//!
//! A scenario is read in three steps: RON text → [`Scenario`] (serde, unknown fields
//! rejected, defaults filled from the paper's Table 3), optional `--set PATH=VALUE`
//! overrides ([`Scenario::apply_overrides`]), then [`Scenario::validate`], which turns
//! every physical impossibility into a [`ScenarioError`] naming the file and field.
//!
//! Units are SI and named in the field (`mass_kg`, `stiffness_n_per_m`), except the
//! shear-spring polynomials, which keep the paper's millimetre/newton form (their field
//! names say so) and are converted in [`crate::spring`].

mod error;
mod frames_3d;
mod machine;
mod overrides;
mod panel;
mod particles;
mod ron_text;
mod screen;
mod solver;
mod testbed;

pub use error::{InputError, ScenarioError};
pub use frames_3d::{
    Exciter3d, ExciterKind, FrameName, Frames3d, NamedPoint, ShearRow, SupportMount,
};
pub use machine::{
    Exciter, FractionalMethod, Frame, Friction, Machine, Panel, ShearSprings, Support, Viscous,
    X0Policy,
};
pub use overrides::overridden;
pub use panel::{IdentifyConfig, POLYURETHANE_DENSITY_KG_M3, PanelChainConfig};
pub use particles::{
    DEFAULT_RESTITUTION, FrictionPairs, OwnPairSettings, PAPER_APERTURE_SHORT_M,
    PAPER_DENSITY_KG_M3, PAPER_FRICTION_PARTICLE_BAFFLE, PAPER_FRICTION_PARTICLE_PANEL,
    PAPER_FRICTION_PARTICLE_PARTICLE, PAPER_PANEL_SPAN_M, PAPER_PANEL_WIDTH_M,
    PAPER_PARTICLE_COUNT, PAPER_RADII_M, PairContacts, PairwiseMode, ParticlesConfig, SizeClass,
    SpawnRegion,
};
pub use ron_text::{load_ron, parse_ron, read_ron};
pub use screen::{ScreenConfig, default_feed};
pub use solver::{AmplitudeConvention, Analysis, Solver};
pub use testbed::{DEFAULT_STEPS_PER_PERIOD, MIN_TESTBED_STEPS_PER_PERIOD, TestbedConfig};

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// A complete scenario: the machine, how to solve it, and how to analyse the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name used for output file names.
    #[serde(default = "default_name")]
    pub name: String,
    /// Seed of every random number generator the run uses.
    #[serde(default)]
    pub seed: u64,
    /// The machine of Eq. 18 (frames, springs, exciter, panel element).
    #[serde(default)]
    pub machine: Machine,
    /// Time integration settings.
    #[serde(default)]
    pub solver: Solver,
    /// Steady-state and amplitude analysis settings.
    #[serde(default)]
    pub analysis: Analysis,
    /// Settings of the rapier testbed (`flipflow run`, `flipflow compare`).
    #[serde(default)]
    pub testbed: TestbedConfig,
    /// The material group (DEM particles); `count` 0 (the default) means none.
    #[serde(default)]
    pub particles: ParticlesConfig,
    /// The flexible panel as a segment chain (`crate::panel`), if the world has one.
    #[serde(default)]
    pub panel_chain: Option<PanelChainConfig>,
    /// The panel identification rig (`flipflow identify`), if the world is one.
    #[serde(default)]
    pub identify: Option<IdentifyConfig>,
    /// A bare vibrated tray under the particles (`crate::dem::TraySection`), if the
    /// world is one: `flipflow run` runs it instead of the frames.
    #[serde(default)]
    pub tray: Option<crate::dem::TraySection>,
    /// A deck of panels under a continuous feed (`flipflow screen`), if the world is
    /// one; its panels are copies of `panel_chain`.
    #[serde(default)]
    pub screen: Option<ScreenConfig>,
    /// The file this scenario was read from, for error messages (not serialised).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

fn default_name() -> String {
    "scenario".into()
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: default_name(),
            seed: 0,
            machine: Machine::default(),
            solver: Solver::default(),
            analysis: Analysis::default(),
            testbed: Default::default(),
            particles: Default::default(),
            panel_chain: None,
            identify: None,
            tray: None,
            screen: None,
            source: None,
        }
    }
}

impl Scenario {
    /// Parse RON text; `origin` names the text in errors (a file path or `<string>`).
    pub fn from_ron_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Ok(parse_ron(text, origin)?)
    }

    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with(path, &[])
    }

    /// Read and parse a scenario file, apply `PATH=VALUE` overrides, then validate.
    pub fn load_with(path: &Path, overrides: &[String]) -> Result<Self, ScenarioError> {
        let mut s: Scenario = read_ron(path)?;
        s.source = Some(path.to_path_buf());
        s.apply_overrides(overrides)?;
        s.validate()?;
        Ok(s)
    }

    /// The name of the source used in error messages.
    pub fn origin(&self) -> String {
        self.source
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "<scenario>".into())
    }

    /// Apply `PATH=VALUE` overrides whose paths are the RON field names, e.g.
    /// `machine.floating_frame.mass_kg=1505.35`. Values are numbers, booleans, lists
    /// (`[1, 2, 3]`) or names (enum variants such as `PeakToPeak`).
    pub fn apply_overrides(&mut self, overrides: &[String]) -> Result<(), ScenarioError> {
        if overrides.is_empty() {
            return Ok(());
        }
        let source = self.source.clone();
        let origin = self.origin();
        let example = "machine.floating_frame.mass_kg=1505.35";
        let mut s = overridden(&*self, overrides, &origin, example)?;
        s.source = source;
        *self = s;
        Ok(())
    }

    /// The resolved scenario, every default filled in, as pretty RON.
    pub fn to_ron(&self) -> String {
        let cfg = ron::ser::PrettyConfig::new()
            .depth_limit(8)
            .struct_names(false)
            .separate_tuple_members(false);
        ron::ser::to_string_pretty(self, cfg).expect("a scenario always serialises")
    }

    /// Check every physical constraint; the first violation is returned.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let v = |field: &str, value: f64, reason: &str| ScenarioError::Invalid {
            file: self.origin(),
            field: field.to_string(),
            value: format!("{value}"),
            reason: reason.to_string(),
        };
        self.machine.validate(&v)?;
        self.solver.validate(self.machine.exciter.omega_rad_s, &v)?;
        self.analysis.validate(&v)?;
        self.testbed
            .validate(self.machine.exciter.omega_rad_s, &v)?;
        self.particles.validate(&v)?;
        if let Some(p) = &self.panel_chain {
            p.validate(&v)?;
        }
        if let Some(i) = &self.identify {
            i.validate(&v)?;
        }
        if let Some(t) = &self.tray {
            t.validate(&v)?;
        }
        for (field, value) in [
            (
                "particles.own_pairs.substeps",
                self.particles.own_pairs.substeps,
            ),
            (
                "particles.own_pairs.iterations",
                self.particles.own_pairs.iterations,
            ),
        ] {
            if value == 0 {
                return Err(ScenarioError::Invalid {
                    file: self.origin(),
                    field: field.to_string(),
                    value: "0".to_string(),
                    reason: "must be at least 1".to_string(),
                });
            }
        }
        if self.particles.pair_contacts == PairContacts::Own && self.particles.count > 0 {
            let one_f64_tray = self
                .tray
                .as_ref()
                .is_some_and(|t| t.slabs == 1 && t.precision == crate::dem::Precision::F64);
            // The loaded machine: one panel chain between the frames.
            let loaded_machine =
                self.tray.is_none() && self.panel_chain.is_some() && self.screen.is_none();
            if !(one_f64_tray || loaded_machine) {
                return Err(ScenarioError::Invalid {
                    file: self.origin(),
                    field: "particles.pair_contacts".to_string(),
                    value: "Own".to_string(),
                    reason: "Own is stepped by the tray world (a `tray` section with slabs: 1 \
                             and precision: F64) and the loaded machine (one `panel_chain`, no \
                             `screen`) only; use Rapier"
                        .to_string(),
                });
            }
        }
        if let Some(sc) = &self.screen {
            sc.validate(&v)?;
            let Some(p) = &self.panel_chain else {
                return Err(v(
                    "panel_chain",
                    0.0,
                    "a screen section needs a panel_chain section (each panel is a copy of it)",
                ));
            };
            sc.validate_with_panel(p, &v)?;
        }
        Ok(())
    }

    /// Excitation period `2π/ω` in seconds.
    pub fn period_s(&self) -> f64 {
        std::f64::consts::TAU / self.machine.exciter.omega_rad_s
    }

    /// The integration time step in seconds (see [`Solver`]).
    pub fn dt_s(&self) -> f64 {
        self.solver.dt_s(self.machine.exciter.omega_rad_s)
    }
}
