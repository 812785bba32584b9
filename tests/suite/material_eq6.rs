//! Eq. 6: a model's uniaxial-compression curve, converted to equibiaxial tension,
//! equals the model's own equibiaxial-tension curve.

use flipflow::material::{
    ArrudaBoyce, HyperelasticModel, MooneyRivlin, NeoHooke, Ogden, OgdenTerm, Yeoh,
    compression_strain_to_equibiaxial, compression_to_equibiaxial,
};

const MPA: f64 = 1e6;

fn models() -> Vec<Box<dyn HyperelasticModel>> {
    vec![
        Box::new(Ogden::table1()),
        Box::new(Ogden::new(vec![OgdenTerm {
            mu_pa: 1.1 * MPA,
            alpha: 4.2,
        }])),
        Box::new(MooneyRivlin {
            c10_pa: 0.5 * MPA,
            c01_pa: 0.2 * MPA,
        }),
        Box::new(NeoHooke { c10_pa: 0.8 * MPA }),
        Box::new(Yeoh {
            c_pa: [0.9 * MPA, -0.05 * MPA, 0.01 * MPA],
        }),
        Box::new(ArrudaBoyce {
            mu_pa: 1.0 * MPA,
            lambda_m: 2.5,
        }),
    ]
}

#[test]
fn converted_compression_equals_equibiaxial_tension() {
    for m in models() {
        for i in 0..=60 {
            let lc = 0.4 + 0.01 * i as f64; // compression stretches 0.4–1.0
            let pc = m.uniaxial_nominal_stress_pa(lc);
            assert!(
                pc <= 1e-6,
                "{}: compression stress must be negative",
                m.name()
            );
            let (lb, pb) = compression_to_equibiaxial(lc, pc);
            assert!(lb >= 1.0);
            let expect = m.equibiaxial_nominal_stress_pa(lb);
            assert!(
                (pb - expect).abs() < 1e-9 * (expect.abs() + MPA),
                "{} λc={lc}: converted {pb} vs equibiaxial {expect}",
                m.name()
            );
        }
    }
}

#[test]
fn strain_form_agrees_with_stretch_form() {
    let m = Ogden::table1();
    for i in 1..=25 {
        let ec = -0.02 * i as f64;
        let sc = m.uniaxial_nominal_stress_pa(1.0 + ec);
        let (eb, sb) = compression_strain_to_equibiaxial(ec, sc);
        assert!(eb > 0.0 && sb > 0.0, "compression maps to tension");
        let expect = m.equibiaxial_nominal_stress_pa(1.0 + eb);
        assert!((sb - expect).abs() < 1e-9 * expect.abs());
    }
}

#[test]
fn paper_eq6_read_literally_does_not_match() {
    // The paper prints ε_b = √(1+ε_c) − 1 and σ_b = σ_c/(√(1+ε_c))³: for a compression
    // strain that gives a negative equibiaxial strain and a negative stress, not the
    // model's equibiaxial tension curve (documented in `material::conversion`).
    let m = Ogden::table1();
    let ec: f64 = -0.3;
    let sc = m.uniaxial_nominal_stress_pa(1.0 + ec);
    let eb_literal = (1.0 + ec).sqrt() - 1.0;
    let sb_literal = sc / (1.0 + ec).sqrt().powi(3);
    assert!(eb_literal < 0.0 && sb_literal < 0.0);
    let expect = m.equibiaxial_nominal_stress_pa(1.0 + eb_literal);
    assert!((sb_literal - expect).abs() > 0.1 * expect.abs());
}
