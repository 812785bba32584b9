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
