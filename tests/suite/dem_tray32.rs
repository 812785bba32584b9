//! The tray in rapier's f32 build (`Tray32`, `tray.precision: F32`) holds the DEM
//! contracts of the f64 tray: the same spawn without overlap, the configured
//! restitution off its deck, Coulomb friction on its deck through the Max rule and the
//! hooks, screening through its apertures, bitwise determinism, and the f64 tray's
//! integration parameters.
//!
//! Expected values as in `dem_restitution.rs` and `dem_friction.rs`: rebound speed /
//! impact speed = e, rebound height / drop height = e², a rotation-locked sliding
//! sphere decelerates at μ g (μ = 0.48 particle–panel).

use flipflow::constants::GRAVITY_M_S2;
use flipflow::dem::{
    PairwiseMode, ParticlesConfig, Precision, SizeClass, Tray, Tray32, TrayConfig, TraySection,
    particle_integration_parameters,
};
use flipflow::scenario::Scenario;
use rapier3d::prelude::{LockedAxes, Vector};

const RADIUS_M: f64 = 7.5e-3;

/// One class of `count` spheres of `RADIUS_M`, the paper's other values.
fn one_class(count: usize) -> ParticlesConfig {
    ParticlesConfig {
        count,
        size_classes: vec![SizeClass {
            radius_m: RADIUS_M,
            fraction: 1.0,
        }],
        ..ParticlesConfig::paper()
    }
}

/// A still deck (no vibration) of the paper's size.
fn still_deck() -> TrayConfig {
    TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    }
}

#[test]
fn spawn_is_the_f64_trays_rounded_and_does_not_overlap() {
    let mut s = Scenario::default();
    s.apply_overrides(&["particles.count=3200".into()]).unwrap();
    let config = TrayConfig::for_count(3200);
    let t32 = Tray32::new(&s.particles, &config, 7).unwrap();
    let t64 = Tray::new(&s.particles, &config, 7).unwrap();
    assert_eq!(t32.len(), 3200);
    let c32 = t32.centers_m();
    let c64 = t64.bed.centers_m(&t64.world);
    for (a, b) in c32.iter().zip(&c64) {
        for k in 0..3 {
            assert_eq!(a[k], b[k] as f32 as f64, "centre {a:?} against {b:?}");
        }
    }
    // Brute force: every pair keeps the spawn gap, less the f32 rounding of two
    // centres (half an ulp of a coordinate below 1 m, 6e-8 m, per axis and centre).
    let gap = s.particles.spawn.gap_m - 4.0 * 6e-8 * 3f64.sqrt();
    for i in 0..c32.len() {
        for j in i + 1..c32.len() {
            let d: f64 = (0..3)
                .map(|k| (c32[i][k] - c32[j][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let reach = t32.spawned[i].radius_m + t32.spawned[j].radius_m;
            assert!(
                d >= reach + gap,
                "particles {i} and {j}: {d} m apart, radii {reach}"
            );
        }
    }
}

/// `(impact speed, rebound speed, rebound height)` of one sphere dropped from 0.1 m on
/// the still deck of an f32 tray with restitution `e`.
fn drop(e: f64) -> (f64, f64, f64) {
    const DROP_M: f64 = 0.10;
    let p = ParticlesConfig {
        restitution: e,
        ..one_class(1)
    };
    let mut t = Tray32::new(&p, &still_deck(), 1).unwrap();
    let h = t.bodies[0];
    let b = &mut t.world.bodies[h];
    b.set_translation(Vector::new(0.0, (RADIUS_M + DROP_M) as f32, 0.0), true);
    b.set_linvel(Vector::ZERO, true);
    let (mut impact, mut rebound, mut apex) = (0.0f64, 0.0f64, 0.0f64);
    let mut bounced = false;
    let dt = t.config().dt_s;
    let steps = (2.5 * (2.0 * DROP_M / GRAVITY_M_S2).sqrt() / dt) as usize;
    for _ in 0..steps {
        t.step();
        let v = t.velocities_m_s()[0][1];
        let y = t.centers_m()[0][1] - RADIUS_M;
        if !bounced {
            impact = impact.max(-v);
            bounced = v > 0.0;
        }
        if bounced {
            rebound = rebound.max(v);
            apex = apex.max(y);
        }
    }
    (impact, rebound, apex / DROP_M)
}

#[test]
fn rebound_off_the_f32_deck_follows_the_restitution() {
    let free_fall = (2.0 * GRAVITY_M_S2 * 0.10).sqrt();
    for e in [0.3, 0.5, 0.8] {
        let (impact, rebound, height_ratio) = drop(e);
        eprintln!("e = {e}: impact {impact:.4}, rebound {rebound:.4}, height {height_ratio:.4}");
        assert!(
            (impact - free_fall).abs() < 2.0 * GRAVITY_M_S2 * 2e-4,
            "impact {impact}"
        );
        assert!(
            (rebound / impact / e - 1.0).abs() < 0.03,
            "e = {e}: rebound/impact = {}",
            rebound / impact
        );
        assert!(
            (height_ratio / (e * e) - 1.0).abs() < 0.05,
            "e = {e}: apex/drop = {height_ratio}, expected {}",
            e * e
        );
    }
    let (_, _, h0) = drop(0.0);
    assert!(h0 * 0.10 < 1e-3, "e = 0 bounced {} m", h0 * 0.10);
}

/// Deceleration of a rotation-locked sphere launched at 1 m/s along the still f32
/// deck (least-squares slope of v(t) while 0.1 < v < 0.9 m/s).
fn sliding_deceleration(mode: PairwiseMode) -> f64 {
    let p = ParticlesConfig {
        pairwise: mode,
        ..one_class(1)
    };
    let mut t = Tray32::new(&p, &still_deck(), 1).unwrap();
    let h = t.bodies[0];
    let b = &mut t.world.bodies[h];
    b.set_locked_axes(LockedAxes::ROTATION_LOCKED, true);
    b.set_translation(Vector::new(-0.14, RADIUS_M as f32, 0.0), true);
    for _ in 0..250 {
        t.step();
    }
    t.world.bodies[h].set_linvel(Vector::new(1.0, 0.0, 0.0), true);
    let mut pts = Vec::new();
    for _ in 0..(1.0 / (0.3 * GRAVITY_M_S2) / 2e-4) as usize {
        t.step();
        let v = t.velocities_m_s()[0][0];
        if v > 0.1 && v < 0.9 {
            pts.push((t.time_s(), v));
        }
    }
    assert!(pts.len() > 20, "too few sliding samples: {}", pts.len());
    let n = pts.len() as f64;
    let (mt, mv) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - mv)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    -sxy / sxx
}

#[test]
fn sliding_on_the_f32_deck_decelerates_at_0_48_g() {
    for mode in [PairwiseMode::Auto, PairwiseMode::Hooks] {
        let a = sliding_deceleration(mode);
        let expected = 0.48 * GRAVITY_M_S2;
        eprintln!("{mode:?}: a = {a:.5}, μg = {expected:.5}");
        assert!(
            (a / expected - 1.0).abs() < 0.03,
            "{mode:?}: deceleration {a} m/s², expected {expected}"
        );
    }
}

/// Bits of the final positions and velocities and the screening trace of 150 paper
/// particles on the vibrated apertured f32 tray with `seed`.
fn run(seed: u64) -> (Vec<u32>, flipflow::trace::Trace, usize) {
    let mut s = Scenario::default();
    s.apply_overrides(&["particles.count=150".into()]).unwrap();
    let plate = flipflow::dem::AperturePlate::paper_panel();
    let tray = TrayConfig {
        apertures: Some((plate.aperture_m, plate.pitch_m)),
        ..TrayConfig::default()
    };
    let mut t = Tray32::new(&s.particles, &tray, seed).unwrap();
    t.run(600, 20);
    let mut bits = Vec::new();
    for (p, v) in t.centers_m().iter().zip(t.velocities_m_s()) {
        bits.extend(p.iter().chain(v.iter()).map(|x| (*x as f32).to_bits()));
    }
    let passed = t.screening.passed_total();
    (bits, t.screening.trace().clone(), passed)
}

#[test]
fn same_seed_gives_bitwise_identical_f32_trays() {
    let (a, ta, _) = run(42);
    let (b, tb, _) = run(42);
    assert_eq!(a.len(), 150 * 6);
    assert_eq!(a, b);
    assert_eq!(ta, tb);
    let (c, _, _) = run(43);
    assert_ne!(a, c);
}

#[test]
fn fines_pass_the_f32_apertures_and_oversize_does_not() {
    // 4.5 mm spheres (9 mm across) cannot pass the 8 mm side; 3 mm ones can.
    let mut p = ParticlesConfig::paper();
    p.count = 200;
    p.size_classes = vec![
        SizeClass {
            radius_m: 0.003,
            fraction: 1.0,
        },
        SizeClass {
            radius_m: 0.0045,
            fraction: 1.0,
        },
    ];
    let plate = flipflow::dem::AperturePlate::paper_panel();
    // The 3 mm spheres' stiffer contacts need a shorter step than the default 2e-4 s.
    let tray = TrayConfig {
        apertures: Some((plate.aperture_m, plate.pitch_m)),
        dt_s: 1.5e-4,
        ..TrayConfig::default()
    };
    let mut t = Tray32::new(&p, &tray, 3).unwrap();
    t.run(6000, 50);
    let s = t.screening.summary();
    eprintln!("{s:?}");
    assert!(
        s.classes[0].passed > 0,
        "no fine passed: {:?}",
        s.classes[0]
    );
    assert_eq!(
        s.classes[1].passed, 0,
        "oversize passed: {:?}",
        s.classes[1]
    );
}

#[test]
fn f32_world_runs_the_f64_integration_parameters() {
    let ip = particle_integration_parameters(2e-4, 4.5e-3, 15.0);
    let ip32 = flipflow::dem::integration_parameters_f32(&ip);
    assert_eq!(ip32.dt, 2e-4f32);
    assert_eq!(ip32.length_unit, 9e-3f32);
    assert_eq!(ip32.num_solver_iterations, ip.num_solver_iterations);
    assert_eq!(
        ip32.contact_softness.natural_frequency,
        ip.contact_softness.natural_frequency as f32
    );
    assert_eq!(
        ip32.static_contact_softness.natural_frequency,
        ip.static_contact_softness.natural_frequency as f32
    );
    assert_eq!(
        ip32.normalized_max_linear_velocity,
        ip.normalized_max_linear_velocity as f32
    );
    assert_eq!(
        ip32.normalized_prediction_distance,
        ip.normalized_prediction_distance as f32
    );
    assert_eq!(ip32.max_ccd_substeps, ip.max_ccd_substeps);
    assert_eq!(ip32.contact_recycling, ip.contact_recycling);
}

#[test]
fn precision_reads_from_ron_and_refuses_f32_slabs() {
    let s = Scenario::from_ron_str("(particles: (count: 10), tray: (precision: F32))", "<test>")
        .unwrap();
    assert_eq!(s.tray.as_ref().unwrap().precision, Precision::F32);
    assert_eq!(TraySection::default().precision, Precision::F64);
    let e = Scenario::from_ron_str(
        "(particles: (count: 10), tray: (precision: F32, slabs: 2))",
        "<test>",
    )
    .and_then(|s| s.validate().map(|_| s))
    .unwrap_err();
    assert!(format!("{e:#}").contains("tray.slabs"), "{e:#}");
}
