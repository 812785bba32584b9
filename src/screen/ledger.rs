//! The fate of every particle fed to a screen: on the deck, in the oversize product
//! (over the discharge end) or in the undersize product (through a panel), with its
//! size class, mass and times. The screen's mass balance, products, residence times and
//! steady state are read from it.
//!
//! Each particle is in exactly one place at every time: it is on the deck from its
//! feed time until its product time, and in its product from then on. Moving a
//! particle that is already in a product, or one that was never fed, is an error.

use serde::Serialize;

use super::partition::ClassProducts;

/// Where a fed particle is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Fate {
    /// Still on the deck.
    OnDeck,
    /// Left over the discharge end at `t_s`.
    Oversize {
        /// Time it left, s.
        t_s: f64,
    },
    /// Passed panel `panel` (0 at the feed end) at `t_s`.
    Undersize {
        /// Time it passed, s.
        t_s: f64,
        /// The panel it passed.
        panel: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
struct Entry {
    class: usize,
    mass_kg: f64,
    fed_s: f64,
    fate: Fate,
}

/// Per class, where its particles are at one time (counts and masses).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ClassBalance {
    /// Particles fed so far.
    pub fed: usize,
    /// On the deck.
    pub deck: usize,
    /// In the oversize product.
    pub oversize: usize,
    /// In the undersize product.
    pub undersize: usize,
    /// Mass fed so far, kg.
    pub fed_kg: f64,
    /// Mass on the deck, kg.
    pub deck_kg: f64,
    /// Mass in the oversize product, kg.
    pub oversize_kg: f64,
    /// Mass in the undersize product, kg.
    pub undersize_kg: f64,
}

/// A ledger misuse: the particle is unknown or already in a product.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LedgerError {
    /// No particle has this id.
    #[error("particle {0} was never fed")]
    Unknown(usize),
    /// The particle already left the deck.
    #[error("particle {id} is already in a product ({fate:?})")]
    AlreadyOut {
        /// The particle.
        id: usize,
        /// Where it is.
        fate: Fate,
    },
}

/// Every fed particle's class, mass, feed time and fate.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Ledger {
    entries: Vec<Entry>,
    classes: usize,
}

impl Ledger {
    /// An empty ledger for `classes` size classes.
    pub fn new(classes: usize) -> Self {
        Self {
            entries: Vec::new(),
            classes,
        }
    }

    /// Record a particle of `class` and `mass_kg` fed at `t_s`; gives its id.
    pub fn feed(&mut self, class: usize, mass_kg: f64, t_s: f64) -> usize {
        self.classes = self.classes.max(class + 1);
        self.entries.push(Entry {
            class,
            mass_kg,
            fed_s: t_s,
            fate: Fate::OnDeck,
        });
        self.entries.len() - 1
    }

    fn leave(&mut self, id: usize, fate: Fate) -> Result<(), LedgerError> {
        let e = self.entries.get_mut(id).ok_or(LedgerError::Unknown(id))?;
        if e.fate != Fate::OnDeck {
            return Err(LedgerError::AlreadyOut { id, fate: e.fate });
        }
        e.fate = fate;
        Ok(())
    }

    /// Particle `id` left over the discharge end at `t_s`.
    pub fn discharge(&mut self, id: usize, t_s: f64) -> Result<(), LedgerError> {
        self.leave(id, Fate::Oversize { t_s })
    }

    /// Particle `id` passed panel `panel` at `t_s`.
    pub fn pass(&mut self, id: usize, panel: usize, t_s: f64) -> Result<(), LedgerError> {
        self.leave(id, Fate::Undersize { t_s, panel })
    }

    /// Particles fed so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing was fed.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Where particle `id` is now.
    pub fn fate(&self, id: usize) -> Option<Fate> {
        self.entries.get(id).map(|e| e.fate)
    }

    /// Per class, where the particles were at time `t_s` (fed at or before it).
    pub fn balance(&self, t_s: f64) -> Vec<ClassBalance> {
        let mut out = vec![ClassBalance::default(); self.classes];
        for e in self.entries.iter().filter(|e| e.fed_s <= t_s) {
            let b = &mut out[e.class];
            b.fed += 1;
            b.fed_kg += e.mass_kg;
            match e.fate {
                Fate::Oversize { t_s: out_s } if out_s <= t_s => {
                    b.oversize += 1;
                    b.oversize_kg += e.mass_kg;
                }
                Fate::Undersize { t_s: out_s, .. } if out_s <= t_s => {
                    b.undersize += 1;
                    b.undersize_kg += e.mass_kg;
                }
                _ => {
                    b.deck += 1;
                    b.deck_kg += e.mass_kg;
                }
            }
        }
        out
    }

    /// Per class, the product masses of the particles that left the deck within
    /// `[from_s, to_s)`, with each class's representative diameter from `diameters_m`.
    pub fn products(&self, diameters_m: &[f64], from_s: f64, to_s: f64) -> Vec<ClassProducts> {
        let mut out: Vec<ClassProducts> = diameters_m
            .iter()
            .map(|&d| ClassProducts {
                diameter_m: d,
                oversize_kg: 0.0,
                undersize_kg: 0.0,
            })
            .collect();
        for e in &self.entries {
            match e.fate {
                Fate::Oversize { t_s } if t_s >= from_s && t_s < to_s => {
                    out[e.class].oversize_kg += e.mass_kg
                }
                Fate::Undersize { t_s, .. } if t_s >= from_s && t_s < to_s => {
                    out[e.class].undersize_kg += e.mass_kg
                }
                _ => {}
            }
        }
        out
    }

    /// Mass of undersize product per panel (index 0 at the feed end) and class, for the
    /// particles that passed within `[from_s, to_s)`; `panels` panels.
    pub fn passing_along_deck(&self, panels: usize, from_s: f64, to_s: f64) -> Vec<Vec<f64>> {
        let mut out = vec![vec![0.0; self.classes]; panels];
        for e in &self.entries {
            if let Fate::Undersize { t_s, panel } = e.fate
                && t_s >= from_s
                && t_s < to_s
                && panel < panels
            {
                out[panel][e.class] += e.mass_kg;
            }
        }
        out
    }

    /// Mean time on the deck of the particles that left it within `[from_s, to_s)`, s.
    pub fn mean_residence_s(&self, from_s: f64, to_s: f64) -> Option<f64> {
        let (mut sum, mut n) = (0.0, 0usize);
        for e in &self.entries {
            let out = match e.fate {
                Fate::Oversize { t_s } | Fate::Undersize { t_s, .. } => t_s,
                Fate::OnDeck => continue,
            };
            if out >= from_s && out < to_s {
                sum += out - e.fed_s;
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    }
}

/// Whether every series of `series` (e.g. hold-up, oversize and undersize rates, one
/// value per time bin) stays within `tolerance` (a fraction of its mean) of its mean
/// over the last `window` bins: the screen's steady state. `None` when there are fewer
/// bins than the window; otherwise the first bin of the window when steady.
pub fn steady_from(series: &[&[f64]], window: usize, tolerance: f64) -> Option<Option<usize>> {
    let n = series.iter().map(|s| s.len()).min()?;
    if window == 0 || n < window {
        return None;
    }
    let start = n - window;
    let steady = series.iter().all(|s| {
        let w = &s[start..n];
        let mean = w.iter().sum::<f64>() / window as f64;
        let scale = mean.abs().max(f64::MIN_POSITIVE);
        w.iter().all(|v| (v - mean).abs() <= tolerance * scale)
    });
    Some(steady.then_some(start))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_particle_is_in_exactly_one_place_at_every_time() {
        let mut l = Ledger::new(2);
        let a = l.feed(0, 1.0, 0.0);
        let b = l.feed(1, 8.0, 0.5);
        let c = l.feed(0, 1.0, 1.0);
        l.pass(a, 2, 1.5).unwrap();
        l.discharge(b, 2.0).unwrap();
        for t in [0.0, 0.7, 1.2, 1.6, 2.5] {
            let bal = l.balance(t);
            for k in &bal {
                assert_eq!(k.fed, k.deck + k.oversize + k.undersize, "t {t}");
                assert!((k.fed_kg - k.deck_kg - k.oversize_kg - k.undersize_kg).abs() < 1e-12);
            }
        }
        let end = l.balance(2.5);
        assert_eq!((end[0].undersize, end[0].deck), (1, 1));
        assert_eq!(end[1].oversize, 1);
        assert_eq!(l.balance(1.2)[1].deck, 1, "b is on the deck until 2.0 s");
        assert!(matches!(
            l.pass(a, 0, 3.0),
            Err(LedgerError::AlreadyOut { id: 0, .. })
        ));
        assert_eq!(l.discharge(9, 3.0), Err(LedgerError::Unknown(9)));
        assert_eq!(l.fate(c), Some(Fate::OnDeck));
        // Products and residence over a window.
        let p = l.products(&[0.003, 0.012], 1.0, 3.0);
        assert_eq!((p[0].undersize_kg, p[1].oversize_kg), (1.0, 8.0));
        assert_eq!(l.mean_residence_s(0.0, 3.0), Some((1.5 + 1.5) / 2.0));
        assert_eq!(l.passing_along_deck(3, 0.0, 3.0)[2][0], 1.0);
    }

    #[test]
    fn steady_state_needs_every_series_flat_over_the_window() {
        let holdup = [10.0, 20.0, 30.0, 31.0, 30.0, 30.5];
        let rate = [0.0, 0.0, 1.0, 2.0, 2.05, 1.98];
        assert_eq!(steady_from(&[&holdup, &rate], 3, 0.05), Some(Some(3)));
        assert_eq!(steady_from(&[&holdup, &rate], 4, 0.05), Some(None));
        assert_eq!(steady_from(&[&holdup], 7, 0.05), None);
    }
}
