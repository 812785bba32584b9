//! Contract: the symmetric limit of the 3D machine. `worlds/frames.ron` with
//! `testbed.x_only=false` (both frames free in six degrees of freedom, gravity on, the
//! machine started from its solved static equilibrium, every element at its default
//! mount points) and the floating frame's centre of mass on the excitation line (offset
//! 0: with the default offset of 0.75 m normal to the deck the line through the main
//! frame's centre of mass misses the floating frame's, and the frames pitch, as a real
//! machine would) gives the same steady x1 and x2 amplitudes as `x_only: true` within
//! 0.1 %, and every other degree of freedom (y, z, and the rotations times the main
//! frame's half-length) stays below 1e-6 of the largest x1.

use flipflow::analysis::{SteadySettings, steady_state};
use flipflow::engine::RunOptions;
use flipflow::scenario::Scenario;

fn frames(over: &[&str]) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");
    let o: Vec<String> = over.iter().map(|s| s.to_string()).collect();
    Scenario::load_with(std::path::Path::new(path), &o).unwrap()
}

#[test]
fn free_frames_reduce_to_the_x_only_world() {
    let duration = 4.0;
    let x_only = frames(&[]);
    let free = frames(&[
        "testbed.x_only=false",
        "testbed.floating_frame_offset_m=[0.0, 0.0, 0.0]",
    ]);
    let a = flipflow::testbed::simulate(&x_only, RunOptions::for_duration(duration)).unwrap();
    let b = flipflow::testbed::simulate(&free, RunOptions::for_duration(duration)).unwrap();
    let sa = steady_state(&SteadySettings::of(&x_only), &a.trace).unwrap();
    let sb = steady_state(&SteadySettings::of(&free), &b.trace).unwrap();
    for (name, x, y) in [
        ("x1", sa.x1.steady_mean, sb.x1.steady_mean),
        ("x2", sa.x2.steady_mean, sb.x2.steady_mean),
    ] {
        let rel = (y - x).abs() / x;
        eprintln!("{name}: x_only {x:.6e} m, free {y:.6e} m, rel {rel:.3e}");
        assert!(rel < 1e-3, "{name}: {y:e} vs {x:e} (rel {rel:e})");
    }
    let x1 = b.trace.channel("x1_m").unwrap();
    let x_max = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let half_length = 0.5 * free.testbed.main_frame_size_m[0];
    let mut worst = 0.0f64;
    for frame in ["main", "floating"] {
        for (dof, scale) in [
            ("y_m", 1.0),
            ("z_m", 1.0),
            ("rx_rad", half_length),
            ("ry_rad", half_length),
            ("rz_rad", half_length),
        ] {
            let name = format!("{frame}_{dof}");
            let c = b.trace.channel(&name).unwrap();
            let m = c.iter().fold(0.0f64, |m, v| m.max(v.abs())) * scale;
            worst = worst.max(m / x_max);
            assert!(m < 1e-6 * x_max, "{name}: {m:e} against max |x1| {x_max:e}");
        }
    }
    eprintln!("largest other degree of freedom / max |x1| = {worst:.3e}");
}

#[test]
fn compare_projects_the_3d_motion_on_the_excitation_line() {
    // The symmetric limit at β = 0: the excitation line is the deck's x axis and the
    // centres of mass are the box centres, so the projection is x1, x2 themselves.
    let duration = 3.0;
    let free = frames(&[
        "testbed.x_only=false",
        "testbed.floating_frame_offset_m=[0.0, 0.0, 0.0]",
    ]);
    let b = flipflow::testbed::simulate(&free, RunOptions::for_duration(duration)).unwrap();
    let l = flipflow::lumped::simulate(&free, RunOptions::for_duration(duration)).unwrap();
    let c = flipflow::compare::compare_traces(&free, &l.trace, &b.trace).unwrap();
    let line = c
        .along_excitation
        .expect("a 3D run has the along-line rows");
    assert_eq!(line.angle_deg, 0.0);
    for (name, deck, along) in [("x1", &c.x1, &line.x1), ("x2", &c.x2, &line.x2)] {
        let rel =
            (along.testbed_amplitude_m - deck.testbed_amplitude_m).abs() / deck.testbed_amplitude_m;
        assert!(
            rel < 1e-9,
            "{name}: along the line {along:?}, along the deck {deck:?}"
        );
        assert_eq!(along.lumped_amplitude_m, deck.lumped_amplitude_m);
    }
    // Turned to β = 30°, the line takes the main frame's y motion in: the main frame's
    // amplitude along the line is that of main_x·cos β + main_y·sin β, computed here
    // from the trace by an independent least-squares fit of the excitation harmonic.
    let tilted = frames(&[
        "testbed.x_only=false",
        "testbed.floating_frame_offset_m=[0.0, 0.0, 0.0]",
        "testbed.frames_3d.exciter.angle_deg=30",
    ]);
    let b = flipflow::testbed::simulate(&tilted, RunOptions::for_duration(duration)).unwrap();
    let c = flipflow::compare::compare_traces(&tilted, &l.trace, &b.trace).unwrap();
    let line = c.along_excitation.unwrap();
    let omega = tilted.machine.exciter.omega_rad_s;
    let t0 = c.first_steady_cycle as f64 * std::f64::consts::TAU / omega;
    let (cb, sb) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let [mx, my] = ["main_x_m", "main_y_m"].map(|n| b.trace.channel(n).unwrap());
    let (mut cc, mut ss, mut cs, mut xc, mut xs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, &t) in b.trace.time_s.iter().enumerate().filter(|(_, t)| **t >= t0) {
        let x = mx[i] * cb + my[i] * sb;
        let (c1, s1) = ((omega * t).cos(), (omega * t).sin());
        cc += c1 * c1;
        ss += s1 * s1;
        cs += c1 * s1;
        xc += x * c1;
        xs += x * s1;
    }
    let det = cc * ss - cs * cs;
    let (a, bq) = ((xc * ss - xs * cs) / det, (xs * cc - xc * cs) / det);
    let fitted = a.hypot(bq);
    let rel = (line.x1.testbed_amplitude_m - fitted).abs() / fitted;
    eprintln!(
        "β = 30°: along the line {:.6e} m, fitted {fitted:.6e} m, along the deck {:.6e} m",
        line.x1.testbed_amplitude_m, c.x1.testbed_amplitude_m
    );
    assert!(
        rel < 1e-2,
        "{} vs {fitted} ({rel:e})",
        line.x1.testbed_amplitude_m
    );
    assert!(
        (line.x1.testbed_amplitude_m - c.x1.testbed_amplitude_m).abs()
            > 0.01 * c.x1.testbed_amplitude_m,
        "the projection changed nothing"
    );
}
