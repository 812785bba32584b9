//! Contract: the table of bad inputs and faults per command (README, "Bad input and
//! faults"): every case below runs the real binary in an empty folder and must end
//! within 5 s with the exit status given, one line on stderr containing every fragment
//! and no file left. `{out}` is a path inside the folder. The cases of
//! `cli_bad_input` (scenario syntax and values), `cli_limits` (the five size and time
//! step cases), `cli_watchdog` (divergence, exit 3) and `cli_signals` (SIGINT,
//! SIGTERM) complete the table.

use crate::cli_support::{refused, world};

/// One bad input: a label, the arguments (`{w}` is replaced by the world, `{out}` by a
/// path in the scratch folder), the exit status and the fragments of the line.
type Case = (
    &'static str,
    &'static [&'static str],
    i32,
    &'static [&'static str],
);

fn check(command: &str, w: &str, cases: &[Case]) {
    for (label, args, code, expect) in cases {
        let args: Vec<String> = std::iter::once(command.to_string())
            .chain(args.iter().map(|a| a.replace("{w}", w)))
            .collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&format!("{command}-{label}"), &args, *code, expect);
    }
}

/// The cases of each command, as the README's table counts them.
pub const LUMPED: &[Case] = &[
    (
        "gl-memory-cpu",
        &[
            "{w}",
            "--set",
            "machine.shear_springs.viscous.method=GrunwaldLetnikov",
            "--set",
            "solver.duration_s=20000",
            "--set",
            "solver.steps_per_period=64",
            "--out",
            "{out}",
        ],
        1,
        &["estimated", "lower solver.duration_s (at most"],
    ),
    (
        "short",
        &["{w}", "--set", "solver.duration_s=0.1", "--out", "{out}"],
        1,
        &["solver.duration_s = 0.1", "4 excitation periods"],
    ),
    (
        "coarse-dt",
        &["{w}", "--set", "solver.dt_s=0.05", "--out", "{out}"],
        1,
        &["solver.dt_s = 0.05", "use dt_s <= 1.795e-3"],
    ),
    (
        "full-disk",
        &["{w}", "--out", "/proc/flipflow-out"],
        1,
        &["would write an estimated", "free", "--out"],
    ),
];

pub const RUN: &[Case] = &[
    (
        "steps-per-period",
        &[
            "{w}",
            "--set",
            "testbed.steps_per_period=16",
            "--out",
            "{out}.mcap",
        ],
        1,
        &[
            "testbed.steps_per_period = 16",
            "testbed.steps_per_period=64",
        ],
    ),
    (
        "duration-1e9",
        &["{w}", "--duration", "1e9", "--out", "{out}.mcap"],
        1,
        &["estimated", "lower --duration (at most"],
    ),
    (
        "duration-nan",
        &["{w}", "--duration", "nan", "--out", "{out}.mcap"],
        1,
        &["--duration NaN", "positive"],
    ),
    (
        "dt-coarse",
        &["{w}", "--set", "testbed.dt_s=2e-3", "--out", "{out}.mcap"],
        1,
        &["testbed.dt_s = 0.002", "44.9 steps per excitation period"],
    ),
    (
        "full-disk",
        &["{w}", "--duration", "0.1", "--out", "/proc/flipflow.mcap"],
        1,
        &["would write an estimated", "free", "--out"],
    ),
];

pub const RUN_LOADED: &[Case] = &[(
    "duration-1e6",
    &["{w}", "--duration", "1e6", "--out", "{out}.mcap"],
    1,
    &["estimated", "800 particles", "lower --duration (at most"],
)];

pub const SWEEP: &[Case] = &[
    (
        "two-parts",
        &["{w}", "--omega", "40:130", "--out", "{out}"],
        1,
        &["--omega 40:130", "FROM:TO:POINTS"],
    ),
    (
        "zero-omega",
        &["{w}", "--omega", "0:130:10", "--out", "{out}"],
        1,
        &["--omega 0:130:10", "positive"],
    ),
    (
        "points-not-a-number",
        &["{w}", "--omega", "40:130:x", "--out", "{out}"],
        1,
        &["POINTS is not a whole number"],
    ),
    (
        "shard",
        &[
            "{w}",
            "--omega",
            "40:130:10",
            "--shard",
            "3/2",
            "--out",
            "{out}",
        ],
        1,
        &["--shard 3/2", "0 <= I < N"],
    ),
    (
        "vary-field",
        &[
            "{w}",
            "--omega",
            "40:130:10",
            "--vary",
            "machine.bogus=1,2",
            "--out",
            "{out}",
        ],
        1,
        &["no such field `bogus`"],
    ),
    (
        "vary-form",
        &[
            "{w}",
            "--omega",
            "40:130:10",
            "--vary",
            "machine.panel.stiffness_n_per_m",
            "--out",
            "{out}",
        ],
        1,
        &["expected PATH=V1,V2"],
    ),
    (
        "omega-1e9",
        &["{w}", "--omega", "1e9:2e9:2", "--out", "{out}"],
        1,
        &["estimated", "memory"],
    ),
];

pub const IDENTIFY: &[Case] = &[
    (
        "particles-1e8",
        &["{w}", "--particles", "100000000", "--out", "{out}"],
        1,
        &[
            "estimated",
            "lower the largest count of --particles (at most",
        ],
    ),
    (
        "drive-cycles-1e8",
        &[
            "{w}",
            "--set",
            "identify.drive_cycles=100000000",
            "--out",
            "{out}",
        ],
        1,
        &["estimated", "lower identify.drive_cycles (at most"],
    ),
    (
        "contact-substeps",
        &[
            "{w}",
            "--set",
            "identify.dt_s=2e-4",
            "--set",
            "identify.solver_iterations=1",
            "--out",
            "{out}",
        ],
        1,
        &[
            "identify.solver_iterations = 1",
            "set identify.solver_iterations=2",
        ],
    ),
    (
        "drive-dt",
        &["{w}", "--set", "identify.dt_s=0.01", "--out", "{out}"],
        1,
        &["identify.dt_s = 0.01", "32 steps per drive period"],
    ),
    (
        "steady-cycles",
        &[
            "{w}",
            "--set",
            "identify.steady_cycles=20",
            "--out",
            "{out}",
        ],
        1,
        &["identify.steady_cycles = 20", "drive_cycles"],
    ),
    (
        "replicates-0",
        &["{w}", "--replicates", "0", "--out", "{out}"],
        1,
        &["--replicates 0"],
    ),
    (
        "connected-mass",
        &["{w}", "--connected-mass-kg=-1", "--out", "{out}"],
        1,
        &["--connected-mass-kg -1", "positive"],
    ),
];

pub const CALIBRATE: &[Case] = &[
    (
        "duration-1e5",
        &["{w}", "--set", "solver.duration_s=1e5"],
        1,
        &["estimated", "solver.duration_s"],
    ),
    (
        "omega-0",
        &["{w}", "--set", "machine.exciter.omega_rad_s=0"],
        1,
        &["machine.exciter.omega_rad_s = 0"],
    ),
];

pub const PAPER: &[Case] = &[
    (
        "duration-1e5",
        &["{w}", "--set", "solver.duration_s=1e5"],
        1,
        &["estimated", "solver.duration_s"],
    ),
    (
        "set-path",
        &["{w}", "--set", "machine.bogus=1"],
        1,
        &["no such field `bogus`"],
    ),
];

pub const COMPARE: &[Case] = &[
    (
        "omega-1e9",
        &["{w}", "--set", "machine.exciter.omega_rad_s=1e9"],
        1,
        &["estimated", "lower --duration (at most"],
    ),
    (
        "tolerance",
        &["{w}", "--tolerance-pct=-1"],
        1,
        &["--tolerance-pct -1", "non-negative"],
    ),
];

pub const COMPARE_LOADED: &[Case] = &[(
    "deck-dt",
    &["{w}", "--set", "testbed.dt_s=1e-3", "--out", "{out}"],
    1,
    &["testbed.dt_s = 0.001", "4e-4"],
)];

pub const OPTIMIZE: &[Case] = &[
    (
        "population-1e8",
        &[
            "{w}",
            "--set",
            "nsga2.population_size=100000000",
            "--out",
            "{out}",
        ],
        1,
        &["estimated", "lower nsga2.population_size (at most"],
    ),
    (
        "generations-0",
        &["{w}", "--set", "nsga2.max_generations=0", "--out", "{out}"],
        1,
        &["max_generations", ">= 1"],
    ),
    (
        "missing",
        &["{out}/missing.ron"],
        1,
        &["missing.ron", "cannot read"],
    ),
];

pub const FIT: &[Case] = &[
    (
        "missing",
        &[
            "prony",
            "--relaxation",
            "{out}/missing.csv",
            "--out",
            "{out}",
        ],
        1,
        &["missing.csv", "cannot read"],
    ),
    (
        "terms",
        &[
            "prony",
            "--relaxation",
            "{w}",
            "--terms",
            "9",
            "--out",
            "{out}",
        ],
        1,
        &["--terms `9`"],
    ),
];

pub const FIT_HYPERELASTIC: &[Case] = &[(
    "models",
    &[
        "hyperelastic",
        "--uniaxial",
        "{w}",
        "--models",
        "bogus",
        "--out",
        "{out}",
    ],
    1,
    &["unknown model `bogus`"],
)];

pub const SHOW: &[Case] = &[
    (
        "missing",
        &["{out}/missing.ron"],
        1,
        &["missing.ron", "cannot read"],
    ),
    ("not-ron", &["{w}"], 1, &["README.md:1:"]),
];

fn asset(path: &str) -> String {
    format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn lumped_bad_inputs() {
    check("lumped", &world("baseline.ron"), LUMPED);
}

#[test]
fn run_bad_inputs() {
    check("run", &world("frames.ron"), RUN);
    check("run", &world("loaded_800.ron"), RUN_LOADED);
}

#[test]
fn sweep_bad_inputs() {
    check("sweep", &world("baseline.ron"), SWEEP);
}

#[test]
fn identify_bad_inputs() {
    check("identify", &world("panel_identify.ron"), IDENTIFY);
    check(
        "identify",
        &world("baseline.ron"),
        &[(
            "no-rig",
            &["{w}", "--out", "{out}"],
            1,
            &["no `identify: (...)` block"],
        )],
    );
}

#[test]
fn calibrate_paper_and_compare_bad_inputs() {
    check("calibrate", &world("baseline.ron"), CALIBRATE);
    check("paper", &world("baseline.ron"), PAPER);
    check("compare", &world("frames.ron"), COMPARE);
    check("compare", &world("loaded_800.ron"), COMPARE_LOADED);
}

#[test]
fn optimize_fit_and_show_bad_inputs() {
    check("optimize", &world("optimize.ron"), OPTIMIZE);
    check("fit", &asset("assets/materials/relaxation.csv"), FIT);
    check(
        "fit",
        &asset("assets/materials/uniaxial.csv"),
        FIT_HYPERELASTIC,
    );
    check("show", &asset("README.md"), SHOW);
}

/// Temporary names carry the process id and a counter: four `lumped` runs writing the
/// same files into one folder at the same time all succeed, and leave whole files and
/// no temporary one (with one shared temporary name per file they would write into
/// each other's, and all but one rename would fail).
#[test]
fn runs_writing_to_one_folder_at_once_do_not_collide() {
    let dir = crate::cli_support::scratch("collide");
    let out = dir.join("out");
    let children: Vec<_> = (0..4)
        .map(|_| {
            std::process::Command::new(crate::cli_support::bin())
                .args(["lumped", &world("baseline.ron"), "--out"])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(crate::cli_support::temp_files_under(&dir).is_empty());
    let rows = crate::cli_support::check_csv(&out.join("lumped.csv"), true);
    assert_eq!(
        rows,
        flipflow::trace::Trace::decimated_len(34_226, 8),
        "one whole 6 s run at 512 steps per period, every 8th step and the last"
    );
    crate::cli_support::check_mcap(&out.join("lumped.mcap"));
    let _ = std::fs::remove_dir_all(&dir);
}
