//! Where the particles on a screen deck are: the fraction of the fines (and of the
//! coarse particles) touching nothing (in flight), touching a panel segment, and the
//! fines' mean height above the panel, sampled every 25 steps over a window of a run of
//! `worlds/screen_deck.ron` with one panel (docs/screen.md, "Feed rate and recovery").
//!
//! ```sh
//! cargo run --release --example screen_contacts -- RATE_T_H_PER_M INCLINATION_DEG DURATION_S FROM_S
//! cargo run --release --example screen_contacts -- 40 15 2 1
//! ```
//!
//! "Touching" is a contact pair of rapier's narrow phase with an active contact after
//! the step; the height is the centre's above the mean of the panel's segment centres.

use std::collections::HashSet;

use flipflow::scenario::Scenario;
use flipflow::screen_deck::{self, ScreenDeckState};
use flipflow::testbed::Testbed;

/// Counts over the samples.
#[derive(Default)]
struct Tally {
    seen: u64,
    in_flight: u64,
    on_panel: u64,
    height_m: f64,
}

impl Tally {
    fn share(&self, k: u64) -> f64 {
        k as f64 / self.seen.max(1) as f64
    }
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| {
            a.parse()
                .expect("four numbers: rate, inclination, duration, from")
        })
        .collect();
    let [rate, inclination, duration, from] = args[..] else {
        eprintln!("usage: screen_contacts RATE_T_H_PER_M INCLINATION_DEG DURATION_S FROM_S");
        std::process::exit(2);
    };
    let world = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let mut s = Scenario::load(&world).expect("the default screen world");
    s.apply_overrides(&[
        "screen.panels=1".into(),
        format!("screen.inclination_deg={inclination}"),
        format!("screen.feed_rate_t_h_per_m={rate}"),
    ])
    .expect("overrides");
    s.validate().expect("a valid deck");
    let cut = s.particles.cut_size_m;
    let mut tb = Testbed::new(&s).expect("the testbed");
    screen_deck::install(&mut tb, &s).expect("the deck");
    let dt = tb.dt_s();
    let steps = (duration / dt).round() as u64;
    let (mut fines, mut coarse) = (Tally::default(), Tally::default());
    let mut samples = 0u64;
    for k in 1..=steps {
        tb.step().expect("a step");
        if (k as f64) * dt < from || k % 25 != 0 {
            continue;
        }
        samples += 1;
        let deck = tb.world_mut().resource::<ScreenDeckState>();
        let w = &deck.world;
        let segments: HashSet<_> = deck
            .chains
            .iter()
            .flat_map(|c| c.segments.iter().copied())
            .collect();
        let chain = &deck.chains[0].segments;
        let panel_y = chain
            .iter()
            .map(|h| w.bodies[*h].translation().y)
            .sum::<f64>()
            / chain.len() as f64;
        for &i in &deck.live {
            let Some(h) = deck.bodies[i] else { continue };
            let body = &w.bodies[h];
            let (mut touching, mut on_panel) = (false, false);
            for &c in body.colliders() {
                for p in w.narrow_phase.contact_pairs_with(c) {
                    if !p.has_any_active_contact() {
                        continue;
                    }
                    touching = true;
                    let other = if p.collider1 == c {
                        p.collider2
                    } else {
                        p.collider1
                    };
                    if w.colliders
                        .get(other)
                        .and_then(|c| c.parent())
                        .is_some_and(|b| segments.contains(&b))
                    {
                        on_panel = true;
                    }
                }
            }
            let t = if deck.classes[deck.class_of[i]].diameter_m < cut {
                &mut fines
            } else {
                &mut coarse
            };
            t.seen += 1;
            t.in_flight += u64::from(!touching);
            t.on_panel += u64::from(on_panel);
            t.height_m += body.translation().y - panel_y;
        }
    }
    println!(
        "{rate} t/(h·m), {inclination}°, {from}–{duration} s: fines {:.0} per sample, in flight {:.3}, on the panel {:.3}, mean height {:.1} mm; coarse {:.0} per sample, in flight {:.3}, on the panel {:.3}",
        fines.seen as f64 / samples.max(1) as f64,
        fines.share(fines.in_flight),
        fines.share(fines.on_panel),
        1e3 * fines.height_m / fines.seen.max(1) as f64,
        coarse.seen as f64 / samples.max(1) as f64,
        coarse.share(coarse.in_flight),
        coarse.share(coarse.on_panel)
    );
}
