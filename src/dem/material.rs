//! Material tags of colliders and the pairwise friction/restitution table.
//!
//! Rapier gives each contact one friction and one restitution coefficient, combined from
//! the two colliders' coefficients by a rule (`CoefficientCombineRule`; when the two
//! rules differ the higher-ranked wins). The paper's values are *pairwise*: 0.45
//! particle–particle, 0.48 particle–panel, 0.63 particle–baffle. Two ways reproduce
//! them:
//!
//! - **Max rule** (default when exact): each tag gets its particle-pair value as its own
//!   coefficient (particle 0.45, panel 0.48, baffle 0.63) and every collider uses
//!   `CoefficientCombineRule::Max`. Then particle–X gives `max(0.45, μ_X) = μ_X` exactly
//!   as long as every μ_X ≥ μ_particle, which holds for the paper's values.
//!   [`MaterialTable::max_rule_coefficients`] checks this and returns `None` otherwise.
//! - **Hooks**: colliders carry `ActiveHooks::MODIFY_SOLVER_CONTACTS` and
//!   [`PairwiseMaterials`] sets each manifold's friction and restitution from the pair
//!   of tags, any table. Rapier never recycles the contacts of pairs with active hooks
//!   (`contact_recycling`), so this path costs more; see docs/dem.md for the figure.
//!
//! The tag lives in the collider's `user_data`: bits 64–71 hold the tag number plus one
//! (0: untagged, read as `Other`), bits 0–63 a caller's index (particle number, panel
//! segment number).

use rapier3d_f64::prelude::{
    ActiveHooks, CoefficientCombineRule, ColliderBuilder, ContactModificationContext, PhysicsHooks,
};
use serde::{Deserialize, Serialize};

use super::ParticlesConfig;
pub use crate::scenario::PairwiseMode;

/// What a collider is made of, for the pairwise contact coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MaterialTag {
    /// A DEM particle (mineral).
    Particle = 0,
    /// The screen panel (polyurethane): segments and apertured plates.
    Panel = 1,
    /// A side baffle (steel).
    Baffle = 2,
    /// Anything else (tray floor, frames, ground).
    Other = 3,
}

/// Number of [`MaterialTag`] variants.
pub const TAG_COUNT: usize = 4;
const TAG_SHIFT: u32 = 64;

impl MaterialTag {
    /// Every tag, in index order.
    pub const ALL: [MaterialTag; TAG_COUNT] = [
        MaterialTag::Particle,
        MaterialTag::Panel,
        MaterialTag::Baffle,
        MaterialTag::Other,
    ];

    /// The collider `user_data` carrying this tag and a caller's `index`. The tag is
    /// stored as its number plus one, so an untagged collider (`user_data` 0) reads as
    /// [`MaterialTag::Other`], never as a particle.
    pub fn user_data(self, index: u64) -> u128 {
        ((self as u128 + 1) << TAG_SHIFT) | index as u128
    }

    /// The tag stored in a collider's `user_data` (untagged and unknown values read as
    /// `Other`).
    pub fn from_user_data(data: u128) -> Self {
        match (data >> TAG_SHIFT) & 0xff {
            1 => MaterialTag::Particle,
            2 => MaterialTag::Panel,
            3 => MaterialTag::Baffle,
            _ => MaterialTag::Other,
        }
    }

    /// The caller's index stored in a collider's `user_data`.
    pub fn index_of(data: u128) -> u64 {
        data as u64
    }
}

impl ParticlesConfig {
    /// The pairwise material table of these particles (the `particles` section's
    /// friction pairs and restitution).
    pub fn material_table(&self) -> MaterialTable {
        MaterialTable::from_config(self)
    }
}

/// Friction and restitution for every unordered pair of tags.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTable {
    /// `friction[a][b]`, symmetric.
    pub friction: [[f64; TAG_COUNT]; TAG_COUNT],
    /// `restitution[a][b]`, symmetric.
    pub restitution: [[f64; TAG_COUNT]; TAG_COUNT],
    /// How colliders built with [`collider`](Self::collider) enforce the table.
    pub mode: PairwiseMode,
}

impl MaterialTable {
    /// The table of a particles configuration. Pairs without a particle (panel–baffle,
    /// …) take the larger of the two tags' particle-pair values, as the Max rule would.
    pub fn from_config(c: &ParticlesConfig) -> Self {
        let f = &c.friction;
        let own = [
            f.particle_particle,
            f.particle_panel,
            f.particle_baffle,
            f.particle_other,
        ];
        let mut friction = [[0.0; TAG_COUNT]; TAG_COUNT];
        for a in 0..TAG_COUNT {
            for b in 0..TAG_COUNT {
                friction[a][b] = if a == 0 {
                    own[b]
                } else if b == 0 {
                    own[a]
                } else {
                    own[a].max(own[b])
                };
            }
        }
        Self {
            friction,
            restitution: [[c.restitution; TAG_COUNT]; TAG_COUNT],
            mode: c.pairwise,
        }
    }

    /// Friction of the pair `(a, b)`.
    pub fn friction_of(&self, a: MaterialTag, b: MaterialTag) -> f64 {
        self.friction[a as usize][b as usize]
    }

    /// Restitution of the pair `(a, b)`.
    pub fn restitution_of(&self, a: MaterialTag, b: MaterialTag) -> f64 {
        self.restitution[a as usize][b as usize]
    }

    /// Per-tag `(friction, restitution)` such that the Max combine rule gives every
    /// pair of the table exactly, or `None` when no such coefficients exist.
    ///
    /// If any coefficients `c` work, `c_a ≤ m[a][b]` for every `b` (the max of two is at
    /// least each), so `c'_a = min_b m[a][b]` is at least `c_a` and at most every
    /// `m[a][b]`; then `m[a][b] = max(c_a, c_b) ≤ max(c'_a, c'_b) ≤ m[a][b]`: the row
    /// minima work too. Checking them decides existence.
    pub fn max_rule_coefficients(&self) -> Option<[(f64, f64); TAG_COUNT]> {
        let pick = |m: &[[f64; TAG_COUNT]; TAG_COUNT]| {
            let c: Vec<f64> = (0..TAG_COUNT)
                .map(|a| m[a].iter().copied().fold(f64::INFINITY, f64::min))
                .collect();
            let exact = (0..TAG_COUNT).all(|a| (0..TAG_COUNT).all(|b| c[a].max(c[b]) == m[a][b]));
            exact.then_some(c)
        };
        let f = pick(&self.friction)?;
        let r = pick(&self.restitution)?;
        let mut out = [(0.0, 0.0); TAG_COUNT];
        for t in 0..TAG_COUNT {
            out[t] = (f[t], r[t]);
        }
        Some(out)
    }

    /// True when colliders of this table need [`PairwiseMaterials`] passed as the
    /// physics hooks of every step.
    pub fn needs_hooks(&self) -> bool {
        self.mode == PairwiseMode::Hooks || self.max_rule_coefficients().is_none()
    }

    /// Give `builder` the tag (with `index`) in its `user_data` and the coefficients
    /// that enforce the table: Max-rule coefficients, plus the modification hook flag
    /// when [`needs_hooks`](Self::needs_hooks).
    pub fn collider(
        &self,
        builder: ColliderBuilder,
        tag: MaterialTag,
        index: u64,
    ) -> ColliderBuilder {
        let t = tag as usize;
        let (friction, restitution) = match self.max_rule_coefficients() {
            Some(c) => c[t],
            // The hook overwrites both; these are only what a hook-less step would use.
            None => (self.friction[t][t], self.restitution[t][t]),
        };
        let b = builder
            .user_data(tag.user_data(index))
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .restitution(restitution)
            .restitution_combine_rule(CoefficientCombineRule::Max);
        if self.needs_hooks() {
            b.active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
        } else {
            b
        }
    }
}

/// Physics hooks setting each contact manifold's friction and restitution from the
/// two colliders' [`MaterialTag`]s. Pass it to `PhysicsWorld::step_with_events` when
/// [`MaterialTable::needs_hooks`]; it acts only on colliders flagged
/// `ActiveHooks::MODIFY_SOLVER_CONTACTS`.
#[derive(Debug, Clone)]
pub struct PairwiseMaterials {
    /// The table applied.
    pub table: MaterialTable,
}

impl PhysicsHooks for PairwiseMaterials {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let tag = |h| {
            context.colliders.get(h).map_or(MaterialTag::Other, |c| {
                MaterialTag::from_user_data(c.user_data)
            })
        };
        let (a, b) = (tag(context.collider1), tag(context.collider2));
        if let Some(m) = context.rigid_mut() {
            *m.friction = self.table.friction_of(a, b);
            *m.restitution = self.table.restitution_of(a, b);
        }
    }
}

/// Step `world` once, with the pairwise materials' contact hooks when the world needs
/// them (`hooks` is `Some`; see [`PairwiseMode`]), else the plain step.
pub fn step_world(
    world: &mut rapier3d_f64::prelude::PhysicsWorld,
    hooks: Option<&PairwiseMaterials>,
) {
    match hooks {
        Some(h) => world.step_with_events(h, &()),
        None => world.step(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_data_round_trips_tag_and_index() {
        for tag in MaterialTag::ALL {
            for index in [0u64, 1, 17, u64::MAX] {
                let d = tag.user_data(index);
                assert_eq!(MaterialTag::from_user_data(d), tag);
                assert_eq!(MaterialTag::index_of(d), index);
            }
        }
        // Untagged colliders and unknown tags read as Other, never as particles.
        assert_eq!(MaterialTag::from_user_data(0), MaterialTag::Other);
        assert_eq!(MaterialTag::from_user_data(42), MaterialTag::Other);
        assert_eq!(MaterialTag::from_user_data(9u128 << 64), MaterialTag::Other);
    }

    #[test]
    fn table_is_symmetric() {
        let t = ParticlesConfig::paper().material_table();
        for a in MaterialTag::ALL {
            for b in MaterialTag::ALL {
                assert_eq!(t.friction_of(a, b), t.friction_of(b, a));
                assert_eq!(t.restitution_of(a, b), t.restitution_of(b, a));
            }
        }
    }
}
