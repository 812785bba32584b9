//! Contracts of the loaded machine (frames + panel deck, `flipflow::machine`):
//! - the staggered coupling conserves x momentum: frames and deck contents together
//!   change momentum by the exciter's and support springs' impulses only (up to the
//!   one step the deck's force is applied late);
//! - independently of that bookkeeping, the clamp reactions rapier reports (the joint
//!   impulses the deck's force is made of) equal the chain's tension law — the end
//!   link's Ogden + Prony tension at its stretch after the step — at every step;
//! - a bare pretensioned panel standing for 10 identical panels moves the frames like
//!   the lumped model with the panel element k_ez = C·P'(λ)·A/L (the chain's
//!   small-amplitude stiffness from the Ogden planar law), c_dz = 0, whatever the
//!   deck's substeps, at dt 2e-4 and 4e-4 s;
//! - the same scenario and seed give identical traces;
//! - particles finer than the aperture pass, coarser ones never do.

use crate::common;
use flipflow::engine::RunOptions;

use flipflow::machine::{self, DeckState};
use flipflow::material::model::Mode;
use flipflow::scenario::Scenario;
use flipflow::testbed::Testbed;

/// Largest relative difference allowed between a clamp's x reaction and the end link's
/// law tension at its end-of-step stretch. Measured over the 1500 steps: 1.3e-3 at clamp
/// A, 6.3e-3 at clamp B (the tension applied is solved from the start of the step with
/// the law's tangent, backward Euler, while rapier's substeps move the clamp and the
/// segments along); twice the larger.
const CLAMP_LAW_TOLERANCE: f64 = 1.3e-2;
/// The same against the tension the end link's motor was set to apply: rapier's joint
/// reaction reports it to 2.9e-4 (measured); twice that.
const CLAMP_APPLIED_TOLERANCE: f64 = 6e-4;

fn loaded(particles: usize) -> Scenario {
    let mut s = Scenario {
        name: "loaded_test".into(),
        seed: 3,
        ..Default::default()
    };
    s.testbed.dt_s = Some(2e-4);
    s.testbed.trace_samples_per_period = 1_000_000; // every step
    s.panel_chain = Some(flipflow::panel::PanelChainConfig::taut());
    s.particles.count = particles;
    s
}

#[test]
fn frames_and_deck_change_momentum_by_the_external_impulse_only() {
    let s = loaded(40);
    let mut tb = Testbed::new(&s).unwrap();
    machine::install(&mut tb, &s).unwrap();
    let steps = 1500; // 0.3 s: the particles land and the panel is driven
    // One step more than analysed: the trace holds the state at the start of each step.
    let mut pc = vec![0.0];
    let mut deck_force = Vec::new();
    // Per step: clamp reactions (A, B) and the end links' law tensions (first, last).
    let mut clamps = Vec::new();
    let mut laws = Vec::new();
    let mut applied = Vec::new();
    for _ in 0..=steps {
        tb.step().unwrap();
        let d = tb.world().resource::<DeckState>();
        pc.push(d.contents_momentum_x());
        deck_force.push(d.force_main_n + d.force_floating_n);
        clamps.push(d.clamp_force_x_n);
        // The law advanced (on a copy) to each end link's extension after the step: what
        // the material gives for the stretch the clamps hold, not what rapier applied.
        let chain = &d.deck.chain;
        let law_tension = |j: usize| {
            let e = chain.extension_m(&d.world, j);
            let mut law = chain.links[j].law.clone();
            law.advance(e, d.world.integration_parameters.dt).0
        };
        laws.push((law_tension(0), law_tension(chain.links.len() - 1)));
        let last = chain.links.len() - 1;
        applied.push((chain.links[0].tension_n, chain.links[last].tension_n));
    }
    // The panel pulls clamp A towards +x and clamp B towards −x with its tension.
    let mut worst = [0.0_f64; 4];
    for (n, (((fa, fb), (ta, tb_law)), (pa, pb))) in
        clamps.iter().zip(&laws).zip(&applied).enumerate()
    {
        let rel = |f: f64, t: f64| (f - t).abs() / t.abs();
        let e = [
            rel(*fa, *ta),
            rel(-fb, *tb_law),
            rel(*fa, *pa),
            rel(-fb, *pb),
        ];
        for (w, x) in worst.iter_mut().zip(e) {
            *w = w.max(x);
        }
        assert!(
            e[0] < CLAMP_LAW_TOLERANCE && e[1] < CLAMP_LAW_TOLERANCE,
            "step {n}: clamp A {fa:.4} N vs law {ta:.4} N, clamp B {fb:.4} N vs law −{tb_law:.4} N"
        );
        assert!(
            e[2] < CLAMP_APPLIED_TOLERANCE && e[3] < CLAMP_APPLIED_TOLERANCE,
            "step {n}: clamp A {fa:.4} N vs applied {pa:.4} N, clamp B {fb:.4} N vs applied −{pb:.4} N"
        );
    }
    eprintln!(
        "clamp reactions against the tension law: worst relative difference A {:.2e}, B {:.2e}; against the applied tension A {:.2e}, B {:.2e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    let deck = tb.world().resource::<DeckState>();
    assert_eq!(deck.lost, 0, "no particle left the deck");
    assert_eq!(
        deck.screening.passed_total(),
        0,
        "no paper-size particle passes"
    );
    let last_deck_force = deck_force[steps - 1];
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
    let dt = 2e-4;
    let p = |n: usize| m1 * v1[n] + m2 * (v1[n] + v2[n]) + pc[n];
    let impulse: f64 = (0..steps).map(|n| dt * (fex[n] - fsup[n])).sum();
    let scale: f64 = (0..steps)
        .map(|n| dt * (fex[n].abs() + fsup[n].abs()))
        .sum();
    // Σ over steps telescopes to the deck force measured in the last step and not yet
    // applied to the frames.
    let residual = p(steps) - p(0) - impulse + dt * last_deck_force;
    assert!(
        pc.iter().any(|p| p.abs() > 1e-4),
        "the deck's contents moved along x"
    );
    assert!(
        residual.abs() < 1e-9 * scale,
        "momentum residual {residual:e} kg·m/s against impulses of {scale:e}"
    );
}

#[test]
fn a_bare_panel_moves_the_frames_like_its_lumped_stiffness() {
    let copies = 10.0;
    let mut base = loaded(0);
    base.solver.duration_s = 6.0;
    base.testbed.panel_chain_copies = copies as u32;
    let panel = base.panel_chain.clone().unwrap();
    let model = panel.material.hyperelastic.build();
    let k_one = model.tangent_pa(Mode::Planar, panel.mount_stretch) * panel.cross_section_m2()
        / panel.length_m;
    let mut x2_at_2e4 = Vec::new();
    // The chain's tensions are solved exactly each step, so neither the deck's substeps
    // nor (beyond the frames' own first-order error) the step should matter; with
    // rapier's iterative joint motors 2 substeps were 8 % off on x1.
    for (dt, substeps) in [(2e-4, 2), (2e-4, 4), (4e-4, 4)] {
        let mut s = base.clone();
        s.testbed.dt_s = Some(dt);
        s.testbed.deck_solver_substeps = Some(substeps);
        let trace = machine::simulate(&s, RunOptions::default()).unwrap().trace;
        let mut lumped = s.clone();
        lumped.machine.panel.stiffness_n_per_m = copies * k_one;
        lumped.machine.panel.damping_n_s_per_m = 0.0;
        let lumped_trace = flipflow::lumped::simulate(&lumped, RunOptions::default())
            .unwrap()
            .trace;
        let c = flipflow::compare::compare_traces(&lumped, &lumped_trace, &trace).unwrap();
        // The frames alone differ from the lumped model by 0.3–0.4 % at dt 2e-4 (the
        // explicit first-order update, tests/suite/testbed_compare.rs), twice that at 4e-4;
        // the Ogden law is linear to 1 % over the ±0.7 % strain of the stroke.
        assert!(
            c.within(1.0, 1.0),
            "dt {dt:e}, {substeps} substeps: x1 {:+.3} % {:+.3}°, x2 {:+.3} % {:+.3}°",
            c.x1.amplitude_diff_pct(),
            c.x1.phase_diff_deg(),
            c.x2.amplitude_diff_pct(),
            c.x2.phase_diff_deg()
        );
        if dt == 2e-4 {
            x2_at_2e4.push((
                substeps,
                c.x1.amplitude_diff_pct(),
                c.x2.amplitude_diff_pct(),
            ));
        }
    }
    let [(_, x1a, x2a), (_, x1b, x2b)] = x2_at_2e4[..] else {
        unreachable!()
    };
    assert!(
        (x1a - x1b).abs() < 0.1 && (x2a - x2b).abs() < 0.1,
        "2 against 4 substeps: x1 {x1a:+.3} / {x1b:+.3} %, x2 {x2a:+.3} / {x2b:+.3} %"
    );
    // And the panel matters: without it the lumped x2 is several times larger.
    let mut lumped = base.clone();
    lumped.machine.panel.stiffness_n_per_m = copies * k_one;
    lumped.machine.panel.damping_n_s_per_m = 0.0;
    let lumped_trace = flipflow::lumped::simulate(&lumped, RunOptions::default())
        .unwrap()
        .trace;
    let mut bare = base.clone();
    bare.machine.panel.enabled = false;
    let bare_trace = flipflow::lumped::simulate(&bare, RunOptions::default())
        .unwrap()
        .trace;
    let without = flipflow::compare::compare_traces(&lumped, &lumped_trace, &bare_trace).unwrap();
    assert!(
        without.x2.amplitude_diff_pct() > 50.0,
        "10 panels change x2: {:+.1} %",
        without.x2.amplitude_diff_pct()
    );
}

#[test]
fn the_loaded_machine_is_deterministic() {
    let s = loaded(60);
    let run = || machine::simulate(&s, RunOptions::for_duration(0.08)).unwrap();
    let (a, b) = (run(), run());
    let (a, da, b, db) = (a.trace, a.deck_trace, b.trace, b.deck_trace);
    assert!(a.len() > 300);
    common::assert_bit_equal(&a, &b, "frames");
    common::assert_bit_equal(&da, &db, "deck");
}

#[test]
fn fine_particles_pass_the_panel_and_coarse_ones_never_do() {
    fine_pass_and_coarse_never(loaded(240));
}

/// Run the 240 particles of `s` as 80 each of 3, 4.5 and 7.5 mm radius for 0.6 s: at
/// least 8 of the 3 mm spheres pass the 8 mm apertures, none larger does, none is lost.
pub(crate) fn fine_pass_and_coarse_never(mut s: Scenario) {
    assert_eq!(s.particles.count, 240);
    s.particles.size_classes = vec![
        flipflow::dem::SizeClass {
            radius_m: 0.003,
            fraction: 1.0,
        },
        flipflow::dem::SizeClass {
            radius_m: 0.0045,
            fraction: 1.0,
        },
        flipflow::dem::SizeClass {
            radius_m: 0.0075,
            fraction: 1.0,
        },
    ];
    let run = machine::simulate(&s, RunOptions::for_duration(0.6)).unwrap();
    let (deck, sc) = (run.deck_trace, run.screening);
    assert_eq!(sc.classes[0].total, 80);
    assert!(
        sc.classes[0].passed >= 8,
        "6 mm spheres fall through 8 mm apertures: {} of 80",
        sc.classes[0].passed
    );
    assert_eq!(sc.oversize_passed, 0, "no 9 or 15 mm sphere passes: {sc:?}");
    let on_deck = deck.channel("particles_on_deck").unwrap();
    assert_eq!(
        *on_deck.last().unwrap() as usize + sc.passed_total,
        240,
        "every particle is on the deck or screened (none lost)"
    );
}
