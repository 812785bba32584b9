//! Contract: each mistake a batch job can make with sizes and time steps ends within
//! 5 s with one line naming the estimate (or the field) and what to change, a non-zero
//! exit and no output file (the first five cases of the hardening list; the sixth,
//! SIGTERM to `flipflow run`, is in `cli_signals`). Every case runs the real binary.

use crate::cli_support::{refused, world};

/// `flipflow run worlds/loaded_800.ron --set particles.count=1000000000` printed nothing
/// and was still spawning after 20 s: now the estimate (16 kB per particle) is refused
/// before a particle exists.
#[test]
fn a_billion_particles_are_refused_before_spawning() {
    let w = world("loaded_800.ron");
    let line = refused(
        "particles",
        &[
            "run",
            &w,
            "--set",
            "particles.count=1000000000",
            "--out",
            "{out}.mcap",
        ],
        1,
        &[
            "loaded_800.ron",
            "estimated",
            "memory",
            "lower particles.count (at most",
        ],
    );
    assert!(!line.contains("--force"), "memory cannot be forced: {line}");
}

/// `flipflow lumped worlds/baseline.ron --set solver.duration_s=100000` was on its way
/// to a trace of 5.7e8 rows (87 GB): refused, naming solver.duration_s.
#[test]
fn a_lumped_run_of_1e5_seconds_is_refused() {
    let w = world("baseline.ron");
    refused(
        "lumped_duration",
        &[
            "lumped",
            &w,
            "--set",
            "solver.duration_s=100000",
            "--out",
            "{out}",
        ],
        1,
        &[
            "baseline.ron",
            "570411316 steps",
            "estimated",
            "lower solver.duration_s (at most",
        ],
    );
}

/// `flipflow run worlds/frames.ron --set machine.exciter.omega_rad_s=1e9 --duration 0.01`
/// hung on 3.3e9 steps: refused, naming --duration and ω.
#[test]
fn a_run_at_omega_1e9_is_refused() {
    let w = world("frames.ron");
    refused(
        "omega",
        &[
            "run",
            &w,
            "--set",
            "machine.exciter.omega_rad_s=1e9",
            "--duration",
            "0.01",
            "--out",
            "{out}.mcap",
        ],
        1,
        &[
            "frames.ron",
            "3259493235 steps",
            "lower --duration (at most",
            "machine.exciter.omega_rad_s",
        ],
    );
}

/// `flipflow sweep worlds/baseline.ron --omega 40:130:100000000` started 1e8 runs (and
/// built the frequency list first): refused before the list exists.
#[test]
fn a_sweep_of_1e8_points_is_refused() {
    let w = world("baseline.ron");
    refused(
        "sweep",
        &["sweep", &w, "--omega", "40:130:100000000", "--out", "{out}"],
        1,
        &[
            "baseline.ron",
            "100000000 runs",
            "POINTS of --omega (at most",
        ],
    );
}

/// `flipflow run worlds/frames.ron --set testbed.dt_s=0.05` exited 0 with x1 = 10 m:
/// refused, naming the field and the largest step that resolves the excitation.
#[test]
fn a_testbed_step_of_half_a_period_is_refused() {
    let w = world("frames.ron");
    refused(
        "dt",
        &[
            "run",
            &w,
            "--set",
            "testbed.dt_s=0.05",
            "--out",
            "{out}.mcap",
        ],
        1,
        &[
            "frames.ron",
            "testbed.dt_s = 0.05",
            "1.8 steps per excitation period",
            "use testbed.dt_s <= 1.402e-3",
        ],
    );
}
