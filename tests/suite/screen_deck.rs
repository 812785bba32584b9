//! Contracts of the deck of panels under a feed (`flipflow::screen_deck`):
//! - mass balance: at every sample of the deck's trace, every particle fed is in
//!   exactly one of deck, oversize, undersize, per class, by count and by mass, and the
//!   ledger's deck is the world's live particles;
//! - the staggered coupling with gravity along the inclined deck: frames and deck
//!   contents change x momentum by the exciter's and supports' impulses plus gravity's
//!   along-deck impulse on the contents, nothing else (gravity is no frame force);
//! - determinism: the same scenario and seed give the same products, another seed
//!   other ones;
//! - sense, on short runs: a larger aperture passes coarser particles (a larger cut
//!   size); a finer feed gives a higher recovery; on a bed a coarse layer deep, a
//!   higher feed rate a deeper bed and a lower recovery (see the test for why there).

use flipflow::engine::RunOptions;
use flipflow::scenario::{PanelChainConfig, Scenario, ScreenConfig};
use flipflow::screen::Fate;
use flipflow::screen_deck::{self, ScreenDeckState};
use flipflow::testbed::Testbed;

/// Two slack panels inclined 15°, fed 20 t/(h·m): both products within a second.
fn small(seed: u64) -> Scenario {
    let mut s = Scenario {
        name: "screen_test".into(),
        seed,
        ..Default::default()
    };
    s.machine.exciter.omega_rad_s = 70.0;
    s.testbed.dt_s = Some(4e-4);
    s.panel_chain = Some(PanelChainConfig {
        mount_stretch: 0.98,
        ..Default::default()
    });
    s.screen = Some(ScreenConfig {
        panels: 2,
        inclination_deg: 15.0,
        feed_rate_t_h_per_m: 20.0,
        ..Default::default()
    });
    s.validate().unwrap();
    s
}

#[test]
fn every_fed_particle_is_in_exactly_one_place_at_every_sample() {
    let s = small(1);
    let mut tb = Testbed::new(&s).unwrap();
    screen_deck::install(&mut tb, &s).unwrap();
    let steps = (1.4 / 4e-4) as usize;
    let mut checked = 0;
    let mut seen = 0;
    for _ in 0..steps {
        tb.step().unwrap();
        let d = tb.world().resource::<ScreenDeckState>();
        if d.trace.len() == seen {
            continue;
        }
        seen = d.trace.len();
        let t = *d.trace.time_s.last().unwrap();
        let bal = d.ledger.balance(t);
        let mut live = vec![(0usize, 0.0f64); d.classes.len()];
        for &i in &d.live {
            live[d.class_of[i]].0 += 1;
            live[d.class_of[i]].1 += d.mass_of[i];
        }
        let fed_kg = d.feeder.fed_kg();
        for (k, b) in bal.iter().enumerate() {
            assert_eq!(b.fed, b.deck + b.oversize + b.undersize, "t {t}, class {k}");
            let sum = b.deck_kg + b.oversize_kg + b.undersize_kg;
            assert!(
                (b.fed_kg - sum).abs() <= 1e-12 * b.fed_kg.max(1e-9),
                "t {t}, class {k}"
            );
            assert_eq!(
                b.deck, live[k].0,
                "t {t}, class {k}: the ledger's deck is the world's"
            );
            assert!((b.deck_kg - live[k].1).abs() <= 1e-12 * b.fed_kg.max(1e-9));
            assert!((b.fed_kg - fed_kg[k]).abs() <= 1e-12 * b.fed_kg.max(1e-9));
        }
        checked += 1;
    }
    let d = tb.world().resource::<ScreenDeckState>();
    assert!(checked > 50, "{checked} samples checked");
    assert_eq!(d.lost, 0, "nothing left the deck other than as a product");
    let end = d.ledger.balance(1.4);
    let over: usize = end.iter().map(|b| b.oversize).sum();
    let under: usize = end.iter().map(|b| b.undersize).sum();
    assert!(
        over > 0 && under > 0,
        "both products: {over} oversize, {under} undersize"
    );
    // Nothing coarser than the apertures' short side (8 mm) passes.
    for (k, c) in d.classes.iter().enumerate() {
        if c.diameter_m > 0.008 {
            assert_eq!(end[k].undersize, 0, "{} mm passed", c.diameter_m * 1e3);
        }
    }
    // Every undersize particle names one of the two panels.
    for i in 0..d.ledger.len() {
        if let Some(Fate::Undersize { panel, .. }) = d.ledger.fate(i) {
            assert!(panel < 2);
        }
    }
}

#[test]
fn frames_and_contents_change_momentum_by_the_external_impulses_and_gravity_only() {
    let mut s = small(2);
    s.testbed.trace_samples_per_period = 1_000_000; // every step
    s.screen.as_mut().unwrap().inclination_deg = 20.0;
    let mut tb = Testbed::new(&s).unwrap();
    screen_deck::install(&mut tb, &s).unwrap();
    let dt = 4e-4;
    let steps = 750; // 0.3 s: particles fed, landing and conveyed
    let mut contents = 0.0; // Σ of the contents' momentum change over each step
    let mut gravity = 0.0; // Σ M g_x dt
    let mut last_deck_force = 0.0;
    let gx = flipflow::constants::GRAVITY_M_S2 * 20f64.to_radians().sin();
    // One step more than analysed: the trace holds the state at the start of each step.
    for n in 0..=steps {
        tb.step().unwrap();
        let d = tb.world().resource::<ScreenDeckState>();
        assert!((d.gravity_x_m_s2 - gx).abs() < 1e-12);
        if n < steps {
            contents += d.last_step.after - d.last_step.before;
            gravity += d.last_step.mass_kg * gx * dt;
            last_deck_force = d.force_main_n + d.force_floating_n;
        }
    }
    let d = tb.world().resource::<ScreenDeckState>();
    assert!(d.on_deck() > 100, "{} particles on the deck", d.on_deck());
    let tr = tb.take_trace();
    assert_eq!(tr.len(), steps + 1);
    let (m1, m2) = (
        s.machine.main_frame.mass_kg,
        s.machine.floating_frame.mass_kg,
    );
    let ch = |n| tr.channel(n).unwrap();
    let (v1, v2, fex, fsup) = (
        ch("v1_m_s"),
        ch("v2_m_s"),
        ch("exciter_force_n"),
        ch("support_force_n"),
    );
    let (v1e, v2e) = (v1[steps], v2[steps]);
    let frames0 = m1 * v1[0] + m2 * (v1[0] + v2[0]);
    let frames1 = m1 * v1e + m2 * (v1e + v2e);
    let impulse: f64 = (0..steps).map(|n| dt * (fex[n] - fsup[n])).sum();
    let scale: f64 = (0..steps)
        .map(|n| dt * (fex[n].abs() + fsup[n].abs()))
        .sum();
    // The deck's force measured in the last step is not yet applied to the frames.
    let residual = frames1 - frames0 + contents - impulse - gravity + dt * last_deck_force;
    eprintln!(
        "gravity's impulse along the deck {gravity:.4} kg·m/s; residual {residual:.3e} against impulses of {scale:.3e}"
    );
    assert!(
        gravity > 1e-2,
        "gravity's impulse along the deck {gravity:e} is seen"
    );
    assert!(
        residual.abs() < 1e-9 * scale,
        "momentum residual {residual:e} kg·m/s against impulses of {scale:e} (gravity {gravity:e})"
    );
}

#[test]
fn the_same_seed_gives_the_same_products() {
    let run = |seed| {
        screen_deck::simulate(&small(seed), RunOptions::for_duration(0.8))
            .unwrap()
            .completed()
            .unwrap()
    };
    let (a, b, c) = (run(5), run(5), run(6));
    assert!(a.ledger.len() > 200);
    assert_eq!(a.ledger, b.ledger, "same seed, same ledger");
    crate::common::assert_bit_equal(&a.deck_trace, &b.deck_trace, "deck trace");
    assert_eq!(a.report, b.report);
    assert_ne!(a.ledger, c.ledger, "another seed, another feed");
}

#[test]
fn a_larger_aperture_gives_a_larger_cut_size() {
    let run = |aperture_m: f64| {
        let mut s = small(3);
        s.panel_chain.as_mut().unwrap().aperture_length_m = aperture_m;
        let r = screen_deck::simulate(&s, RunOptions::for_duration(1.5))
            .unwrap()
            .completed()
            .unwrap();
        let sep = r.report.separation;
        eprintln!(
            "aperture {:.1} mm: d50 {:?}, recovery {:?}",
            aperture_m * 1e3,
            sep.d50_m,
            sep.undersize_recovery
        );
        sep
    };
    let (narrow, wide) = (run(0.007), run(0.0095));
    let t_at = |s: &flipflow::screen::Separation, d_mm: f64| {
        s.curve
            .iter()
            .find(|(d, _)| (d * 1e3 - d_mm).abs() < 1e-9)
            .map(|(_, t)| *t)
            .unwrap()
    };
    // 9 mm spheres cannot pass a 7 mm slot but do pass a 9.5 mm one; the near-size
    // 7 mm class passes the wide slot far more easily.
    assert_eq!(t_at(&narrow, 9.0), 1.0);
    assert!(t_at(&wide, 9.0) < 1.0);
    assert!(t_at(&wide, 7.0) < t_at(&narrow, 7.0));
    if let (Some(dn), Some(dw)) = (narrow.d50_m, wide.d50_m) {
        assert!(
            dw > dn,
            "d50 {dw} with 9.5 mm apertures against {dn} with 7 mm"
        );
    } else {
        assert!(wide.d50_m.is_some(), "the wide slot's curve crosses 0.5");
    }
}

fn short_run(s: &Scenario) -> flipflow::screen_deck::ScreenReport {
    screen_deck::simulate(s, RunOptions::for_duration(1.5))
        .unwrap()
        .completed()
        .unwrap()
        .report
}

#[test]
fn a_finer_feed_gives_a_higher_recovery() {
    use flipflow::screen::{FeedDistribution, SizeClass};
    let feed = |f5: f64, f7: f64| {
        let c = |d_mm: f64, f: f64| SizeClass {
            diameter_m: d_mm * 1e-3,
            mass_fraction: f,
        };
        FeedDistribution::Classes(vec![c(5.0, f5), c(7.0, f7), c(10.0, 0.5)])
    };
    let recovery = |f5, f7| {
        let mut s = small(4);
        s.screen.as_mut().unwrap().feed = feed(f5, f7);
        let r = short_run(&s);
        eprintln!(
            "feed 5 mm {f5}, 7 mm {f7}: recovery {:?}",
            r.separation.undersize_recovery
        );
        r.separation.undersize_recovery.unwrap()
    };
    let (fine, coarse) = (recovery(0.4, 0.1), recovery(0.1, 0.4));
    assert!(
        fine > coarse,
        "recovery {fine} of the finer feed against {coarse}"
    );
}

/// On a bed already as deep as one layer of the coarse particles, a higher feed rate
/// gives a deeper bed and a lower recovery (overload).
///
/// Conditions, and why: one panel of the default world at 15°, 1.5 s of feed and a
/// 1 s steady window (0.5 s bins; the particles cross the panel in about 0.5 s), fed at
/// 40 and 80 t/(h·m). At 40 the panel carries about 11 mm of bed, one layer of the
/// 9–12 mm oversize; at 80 about 22 mm, two layers: the fines must percolate through
/// the coarse particles to reach the apertures in the half second they spend on the
/// panel, and fewer of them make it — the overload of a real screen. Below one layer
/// the trend is the other way (0.24 at 20 t/(h·m), 0.28 at 40 on this panel; 0.24, 0.31,
/// 0.35 at 10, 20, 40 on two panels): a thin bed on a panel that snaps from slack is
/// thrown, and fines in flight do not pass; the bed's own mass damps the throw
/// (docs/screen.md, "Feed rate and recovery").
#[test]
fn a_higher_feed_rate_on_a_layer_deep_bed_gives_a_deeper_bed_and_a_lower_recovery() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let run = |rate: f64| {
        let mut s = Scenario::load(&path).unwrap();
        s.apply_overrides(&[
            "screen.panels=1".into(),
            "screen.inclination_deg=15".into(),
            "screen.bin_s=0.5".into(),
            "screen.steady_window_s=1".into(),
            format!("screen.feed_rate_t_h_per_m={rate}"),
        ])
        .unwrap();
        s.validate().unwrap();
        let r = screen_deck::simulate(&s, RunOptions::for_duration(2.5))
            .unwrap()
            .completed()
            .unwrap()
            .report;
        let depth = r.panels[0].mean_depth_m;
        let rec = r.separation.undersize_recovery.unwrap();
        eprintln!(
            "{rate} t/(h·m): bed {:.2} mm, recovery {rec:.3}, window {:.1}–{:.1} s, settled {}",
            depth * 1e3,
            r.window.from_s,
            r.window.to_s,
            r.window.settled
        );
        assert!(r.window.settled, "{rate} t/(h·m): the figures are steady");
        (depth, rec)
    };
    let (d40, r40) = run(40.0);
    let (d80, r80) = run(80.0);
    assert!(
        d80 > 1.5 * d40,
        "bed depth {d80} at 80 t/(h·m) against {d40} at 40"
    );
    assert!(
        r80 < r40,
        "recovery {r80} at 80 t/(h·m) against {r40} at 40"
    );
}

/// The feed the deck got: at a rate the feed box holds, the rate set with the set
/// fine fraction; at one it cannot hold, less mass, finer (the box finds room for
/// small spheres where large ones find none), and the time the box was full.
#[test]
fn a_feed_box_that_runs_out_of_room_is_reported_short_and_finer() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let run = |rate: f64| {
        let mut s = Scenario::load(&path).unwrap();
        s.apply_overrides(&[
            "screen.panels=1".into(),
            "screen.inclination_deg=15".into(),
            format!("screen.feed_rate_t_h_per_m={rate}"),
        ])
        .unwrap();
        s.validate().unwrap();
        let r = screen_deck::simulate(&s, RunOptions::for_duration(0.4))
            .unwrap()
            .completed()
            .unwrap()
            .report;
        eprintln!(
            "{rate} t/(h·m): fed {:.3} of {:.3} t/h, fines {:?} of {:.3}, box full {:.3} s",
            r.fed_t_h, r.feed_rate_t_h, r.fed_fine_fraction, r.feed_fine_fraction, r.feed_blocked_s
        );
        r
    };
    let ok = run(20.0);
    assert!((ok.fed_t_h / ok.feed_rate_t_h - 1.0).abs() < 0.03);
    assert!((ok.fed_fine_fraction.unwrap() - ok.feed_fine_fraction).abs() < 0.02);
    assert!(ok.feed_blocked_s < 0.01);
    let full = run(200.0);
    assert!(full.fed_t_h < 0.95 * full.feed_rate_t_h);
    assert!(full.feed_blocked_s > 0.1);
    assert!(full.fed_fine_fraction.unwrap() > full.feed_fine_fraction + 0.1);
}
