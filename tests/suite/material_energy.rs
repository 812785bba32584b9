//! Each model's stresses against finite-difference derivatives of its strain energy
//! (a grid of stretches 0.5–3 with seeded random parameters, and a property test over
//! random models, modes and stretches 0.3–4), plus identities between models and the
//! small-strain limits.

use crate::common;

use flipflow::material::{
    ArrudaBoyce, HyperelasticModel, Mode, MooneyRivlin, NeoHooke, Ogden, OgdenTerm, Yeoh,
    ogden::TABLE1_OGDEN,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const MPA: f64 = 1e6;

fn signed(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let m = rng.random_range(lo..hi);
    if rng.random::<bool>() { m } else { -m }
}

/// Random models of every family (parameters need not be physical for the identity).
fn random_models(seed: u64) -> Vec<Box<dyn HyperelasticModel>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v: Vec<Box<dyn HyperelasticModel>> = vec![Box::new(Ogden::table1())];
    for _ in 0..4 {
        v.push(Box::new(MooneyRivlin {
            c10_pa: signed(&mut rng, 0.1, 2.0) * MPA,
            c01_pa: signed(&mut rng, 0.1, 2.0) * MPA,
        }));
        v.push(Box::new(NeoHooke {
            c10_pa: rng.random_range(0.1..2.0) * MPA,
        }));
        v.push(Box::new(Yeoh {
            c_pa: [0; 3].map(|_| signed(&mut rng, 0.01, 2.0) * MPA),
        }));
        for n in 1..=3 {
            v.push(Box::new(Ogden::new(
                (0..n)
                    .map(|_| OgdenTerm {
                        mu_pa: signed(&mut rng, 0.1, 5.0) * MPA,
                        alpha: signed(&mut rng, 0.5, 6.0),
                    })
                    .collect(),
            )));
        }
        v.push(Box::new(ArrudaBoyce {
            mu_pa: rng.random_range(0.1..3.0) * MPA,
            lambda_m: rng.random_range(1.5..10.0),
        }));
    }
    v
}

/// w(λ) = W along the mode's path, using only `strain_energy`.
fn path_energy(m: &dyn HyperelasticModel, mode: Mode, l: f64) -> f64 {
    m.strain_energy(mode.path(l).stretches)
}

fn stretches() -> Vec<f64> {
    (0..=50).map(|i| 0.5 + 2.5 * i as f64 / 50.0).collect()
}

#[test]
fn stress_is_the_derivative_of_strain_energy() {
    for m in random_models(11) {
        for mode in Mode::ALL {
            let k = mode.path(1.0).loaded_directions;
            for l in stretches() {
                let h = 1e-5 * l;
                let fd = (path_energy(m.as_ref(), mode, l + h)
                    - path_energy(m.as_ref(), mode, l - h))
                    / (2.0 * h)
                    / k;
                let p = m.nominal_stress_pa(mode, l);
                let scale = p.abs() + m.initial_shear_modulus_pa().abs() + MPA;
                assert!(
                    (p - fd).abs() < 1e-6 * scale,
                    "{} {:?} λ={l}: stress {p} vs FD {fd}",
                    m.name(),
                    mode
                );
            }
        }
    }
}

/// Cases of the random-stretch property (each one model, one mode, one stretch).
const PROPERTY_CASES: u32 = 3000;

/// A random model of any family, from raw draws (`m` moduli in MPa, `a` exponents).
fn model_of(family: usize, m: [f64; 3], a: [f64; 3], lock: f64) -> Box<dyn HyperelasticModel> {
    match family {
        0 => Box::new(NeoHooke {
            c10_pa: m[0].abs() * MPA,
        }),
        1 => Box::new(MooneyRivlin {
            c10_pa: m[0] * MPA,
            c01_pa: m[1] * MPA,
        }),
        2 => Box::new(Yeoh {
            c_pa: m.map(|x| x * MPA),
        }),
        3..=5 => Box::new(Ogden::new(
            (0..family - 2)
                .map(|i| OgdenTerm {
                    mu_pa: m[i] * MPA,
                    alpha: a[i],
                })
                .collect(),
        )),
        _ => Box::new(ArrudaBoyce {
            mu_pa: m[0].abs() * MPA,
            lambda_m: lock,
        }),
    }
}

#[test]
fn stress_is_the_derivative_of_strain_energy_at_random_stretches() {
    let modulus = prop_oneof![-5.0..-0.01f64, 0.01..5.0f64];
    let exponent = prop_oneof![-6.0..-0.5f64, 0.5..6.0f64];
    common::check(
        "stress_is_dw_dlambda",
        PROPERTY_CASES,
        (
            0usize..7,
            [modulus.clone(), modulus.clone(), modulus],
            [exponent.clone(), exponent.clone(), exponent],
            1.5..10.0f64,
            0usize..3,
            0.3..4.0f64,
        ),
        |(family, m, a, lock, mode, l)| {
            let model = model_of(family, m, a, lock);
            let mode = Mode::ALL[mode];
            let k = mode.path(1.0).loaded_directions;
            let h = 1e-5 * l;
            let fd = (path_energy(model.as_ref(), mode, l + h)
                - path_energy(model.as_ref(), mode, l - h))
                / (2.0 * h)
                / k;
            let p = model.nominal_stress_pa(mode, l);
            let scale = p.abs() + model.initial_shear_modulus_pa().abs() + MPA;
            prop_assert!(
                (p - fd).abs() < 1e-6 * scale,
                "{} {:?} λ={}: stress {} vs FD {}",
                model.name(),
                mode,
                l,
                p,
                fd
            );
            Ok(())
        },
    );
}

#[test]
fn tangent_is_the_derivative_of_stress() {
    for m in random_models(12) {
        for mode in Mode::ALL {
            for l in stretches() {
                let h = 1e-5 * l;
                let fd = (m.nominal_stress_pa(mode, l + h) - m.nominal_stress_pa(mode, l - h))
                    / (2.0 * h);
                let t = m.tangent_pa(mode, l);
                let scale = t.abs() + m.initial_shear_modulus_pa().abs() + MPA;
                assert!(
                    (t - fd).abs() < 1e-5 * scale,
                    "{} {:?} λ={l}: tangent {t} vs FD {fd}",
                    m.name(),
                    mode
                );
            }
        }
    }
}

#[test]
fn energy_gradient_matches_finite_differences() {
    let l0 = [1.3, 0.8, 1.0 / (1.3 * 0.8)];
    for m in random_models(13) {
        let g = m.energy_gradient(l0);
        let hess = m.energy_hessian(l0);
        for i in 0..3 {
            let h = 1e-6;
            let (mut a, mut b) = (l0, l0);
            a[i] += h;
            b[i] -= h;
            let fd = (m.strain_energy(a) - m.strain_energy(b)) / (2.0 * h);
            let scale = g[i].abs() + MPA;
            assert!((g[i] - fd).abs() < 1e-6 * scale, "{} dW/dλ{i}", m.name());
            let (ga, gb) = (m.energy_gradient(a), m.energy_gradient(b));
            for j in 0..3 {
                let fdh = (ga[j] - gb[j]) / (2.0 * h);
                assert!(
                    (hess[j][i] - fdh).abs() < 1e-5 * (fdh.abs() + MPA),
                    "{} H[{j}][{i}]",
                    m.name()
                );
            }
        }
    }
}

#[test]
fn small_strain_limits_follow_the_shear_modulus() {
    // Linear incompressible elasticity: E = 3μ0 (uniaxial), 6μ0 (equibiaxial),
    // 4μ0 (planar), and no stress in the reference state.
    for m in random_models(14) {
        let mu0 = m.initial_shear_modulus_pa();
        for (mode, factor) in [
            (Mode::Uniaxial, 3.0),
            (Mode::Equibiaxial, 6.0),
            (Mode::Planar, 4.0),
        ] {
            assert!(m.nominal_stress_pa(mode, 1.0).abs() < 1e-6 * MPA);
            let t = m.tangent_pa(mode, 1.0);
            assert!(
                (t - factor * mu0).abs() < 1e-9 * (mu0.abs() + MPA),
                "{} {:?}: {t} vs {}",
                m.name(),
                mode,
                factor * mu0
            );
        }
    }
}

#[test]
fn neo_hooke_and_mooney_rivlin_are_ogden_special_cases() {
    // α = 2 gives μ/2 (I1 − 3); α = −2 gives μ/2 (I2 − 3) since λ1λ2λ3 = 1.
    let (c10, c01) = (0.7 * MPA, 0.3 * MPA);
    let nh = NeoHooke { c10_pa: c10 };
    let mr = MooneyRivlin {
        c10_pa: c10,
        c01_pa: c01,
    };
    let o1 = Ogden::new(vec![OgdenTerm {
        mu_pa: 2.0 * c10,
        alpha: 2.0,
    }]);
    let o2 = Ogden::new(vec![
        OgdenTerm {
            mu_pa: 2.0 * c10,
            alpha: 2.0,
        },
        OgdenTerm {
            mu_pa: 2.0 * c01,
            alpha: -2.0,
        },
    ]);
    for mode in Mode::ALL {
        for l in stretches() {
            let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * (a.abs() + MPA);
            assert!(close(
                nh.nominal_stress_pa(mode, l),
                o1.nominal_stress_pa(mode, l)
            ));
            assert!(close(
                mr.nominal_stress_pa(mode, l),
                o2.nominal_stress_pa(mode, l)
            ));
        }
    }
}

#[test]
fn arruda_boyce_tends_to_neo_hooke_without_locking() {
    let ab = ArrudaBoyce {
        mu_pa: 1.2 * MPA,
        lambda_m: 1e4,
    };
    let nh = NeoHooke { c10_pa: 0.6 * MPA };
    for mode in Mode::ALL {
        for l in stretches() {
            let (a, b) = (ab.nominal_stress_pa(mode, l), nh.nominal_stress_pa(mode, l));
            assert!((a - b).abs() < 1e-6 * (b.abs() + MPA), "{mode:?} λ={l}");
        }
    }
    // Locking stiffens: a finite λ_m gives more stress at large stretch.
    let locked = ArrudaBoyce {
        mu_pa: 1.2 * MPA,
        lambda_m: 2.0,
    };
    assert!(locked.uniaxial_nominal_stress_pa(2.5) > ab.uniaxial_nominal_stress_pa(2.5));
}

#[test]
fn table1_ogden_is_positive_and_drucker_stable() {
    let m = Ogden::table1();
    let sum_mu: f64 = TABLE1_OGDEN.iter().map(|t| t.1).sum();
    assert!((m.initial_shear_modulus_pa() - sum_mu * MPA).abs() < 1e-6);
    assert!(m.initial_shear_modulus_pa() > 0.0);
    // Uniaxial compression and tension, equibiaxial and planar tension, λ 0.3–5.
    for mode in Mode::ALL {
        for i in 0..=470 {
            let l = 0.3 + 0.01 * i as f64;
            assert!(m.tangent_pa(mode, l) > 0.0, "{mode:?} λ={l}");
        }
    }
}
