//! Property: a scenario written with `Scenario::to_ron` parses back to the same
//! scenario, whatever its values. Scenarios are drawn from every world file, changed
//! through `--set` at any of their fields (every leaf of the serialised tree, with a
//! value of that leaf's type) and through their public fields (any name, any seed, any
//! `f64` bit pattern including infinities and NaN).

use crate::common;

use flipflow::scenario::{AmplitudeConvention, FractionalMethod, Scenario, X0Policy};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;
use serde_json::Value;

/// Cases (each a few `--set` lines, one RON write and two parses: ~0.2 ms).
const CASES: u32 = 600;

pub const WORLDS: [&str; 5] = [
    "baseline.ron",
    "frames.ron",
    "loaded_800.ron",
    "loaded_screening.ron",
    "panel_identify.ron",
];

/// The scenario of each world file (as loaded, validated).
pub fn worlds() -> Vec<Scenario> {
    WORLDS
        .iter()
        .map(|w| {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("worlds")
                .join(w);
            let mut s = Scenario::load(&p).unwrap();
            s.source = None;
            s
        })
        .collect()
}

/// Every leaf of the serialised scenario that `--set` can reach (through externally
/// tagged enum variants as `--set` walks them), with its current value.
pub fn leaves(s: &Scenario) -> Vec<(String, Value)> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
        let Value::Object(m) = v else {
            out.push((prefix.to_string(), v.clone()));
            return;
        };
        let variant = m.len() == 1 && m.keys().all(|k| k.starts_with(char::is_uppercase));
        if variant {
            // The enum as a whole, and its fields: `--set` walks through the variant.
            out.push((prefix.to_string(), v.clone()));
            if let Some(inner @ Value::Object(_)) = m.values().next() {
                walk(prefix, inner, out);
            }
            return;
        }
        for (k, x) in m {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            walk(&path, x, out);
        }
    }
    let mut out = Vec::new();
    walk("", &serde_json::to_value(s).unwrap(), &mut out);
    out
}

/// Raw material for one `--set` value; [`value_for`] shapes it to the leaf's type.
#[derive(Debug, Clone)]
pub struct Draw {
    pub float: f64,
    pub int: u64,
    pub flag: bool,
    pub floats: Vec<f64>,
    pub pick: Index,
}

pub fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    prop_oneof![
        3 => POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO,
        2 => -1e4..1e4f64,
        1 => Just(0.0),
    ]
}

pub fn draw() -> impl Strategy<Value = Draw> {
    (
        finite(),
        prop_oneof![3 => 0u64..1000, 1 => any::<u32>().prop_map(u64::from), 1 => any::<u64>()],
        any::<bool>(),
        vec(finite(), 8),
        any::<Index>(),
    )
        .prop_map(|(float, int, flag, floats, pick)| Draw {
            float,
            int,
            flag,
            floats,
            pick,
        })
}

/// A `--set` value of the same JSON type as `current`, from `d`; `None` where no
/// value can be made (an array of records, a name of an unknown enum).
pub fn value_for(path: &str, current: &Value, d: &Draw) -> Option<String> {
    let num = |x: f64| format!("{x:?}");
    Some(match current {
        Value::Bool(_) => d.flag.to_string(),
        Value::Number(n) if n.is_f64() => num(d.float),
        Value::Number(_) => d.int.to_string(),
        Value::Null => {
            if d.flag {
                "None".into()
            } else {
                num(d.float.abs())
            }
        }
        Value::Array(a) if a.iter().all(Value::is_number) => {
            let len = if path.ends_with("_poly")
                || path.ends_with("_poly_n")
                || path.ends_with("_poly_mm")
            {
                1 + d.int as usize % 6
            } else {
                a.len()
            };
            let xs: Vec<String> = d.floats.iter().cycle().take(len).map(|x| num(*x)).collect();
            format!("[{}]", xs.join(", "))
        }
        Value::String(_) if path == "analysis.amplitude" => {
            d.pick.get(&["ZeroToPeak", "PeakToPeak"]).to_string()
        }
        Value::String(_) if path.ends_with("viscous.method") => d
            .pick
            .get(&["GrunwaldLetnikov", "SumOfExponentials"])
            .to_string(),
        // An externally tagged variant with data as a whole (the x0 policy).
        Value::Object(_) if path.ends_with("x0_policy") => {
            let x = d.float.abs();
            if d.flag {
                format!(r#"{{"Fixed": {{"x0_mm": {}}}}}"#, num(x))
            } else {
                format!(
                    r#"{{"PreviousPeriod": {{"min_mm": {}, "max_mm": {}, "initial_mm": {}}}}}"#,
                    num(x),
                    num(d.floats[0]),
                    num(d.floats[1])
                )
            }
        }
        _ => return None,
    })
}

fn same_ron(a: &Scenario, b: &Scenario) -> bool {
    a.to_ron() == b.to_ron()
}

fn has_nan(s: &Scenario) -> bool {
    s.machine.support.damping_n_s_per_m.is_nan()
}

#[test]
fn to_ron_then_parse_gives_the_same_scenario() {
    let worlds = worlds();
    let leaf_sets: Vec<Vec<(String, Value)>> = worlds.iter().map(leaves).collect();
    assert!(leaf_sets.iter().all(|l| l.len() > 40), "leaves found");
    let strategy = (
        0..worlds.len(),
        vec((any::<Index>(), draw()), 0..8),
        any::<String>(),
        any::<u64>(),
        any::<u64>(),
        any::<bool>(),
    );
    common::check(
        "ron_roundtrip",
        CASES,
        strategy,
        |(w, sets, name, seed, bits, use_bits)| {
            let mut s = worlds[w].clone();
            let leaves = &leaf_sets[w];
            for (which, d) in &sets {
                let (path, current) = which.get(leaves);
                let Some(v) = value_for(path, current, d) else {
                    continue;
                };
                let mut t = s.clone();
                // A value the type refuses (u64 into a u32) is an error, not a change.
                if t.apply_overrides(&[format!("{path}={v}")]).is_ok() {
                    s = t;
                }
            }
            s.name = name;
            s.seed = seed;
            if use_bits {
                // Any bit pattern, infinities and NaN included, in a public field.
                s.machine.support.damping_n_s_per_m = f64::from_bits(bits);
            }
            let text = s.to_ron();
            let back = Scenario::from_ron_str(&text, "<to_ron>")
                .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert!(
                same_ron(&s, &back),
                "RON text changed:\n{text}\n{}",
                back.to_ron()
            );
            if !has_nan(&s) {
                prop_assert_eq!(&back, &s);
            } else {
                let (x, y) = (
                    s.machine.support.damping_n_s_per_m,
                    back.machine.support.damping_n_s_per_m,
                );
                prop_assert!(x.is_nan() && y.is_nan());
            }
            Ok(())
        },
    );
}

#[test]
fn every_variant_of_every_enum_round_trips() {
    // The enum values a --set line can give, each written and read back.
    let base = Scenario::default();
    for amp in [
        AmplitudeConvention::ZeroToPeak,
        AmplitudeConvention::PeakToPeak,
    ] {
        for method in [
            FractionalMethod::GrunwaldLetnikov,
            FractionalMethod::SumOfExponentials,
        ] {
            for x0 in [
                X0Policy::Fixed { x0_mm: 9.58 },
                X0Policy::PreviousPeriod {
                    min_mm: 1.0,
                    max_mm: 20.0,
                    initial_mm: 2.0,
                },
            ] {
                let mut s = base.clone();
                s.analysis.amplitude = amp;
                s.machine.shear_springs.viscous.method = method;
                s.machine.shear_springs.x0_policy = x0;
                let back = Scenario::from_ron_str(&s.to_ron(), "<to_ron>").unwrap();
                assert_eq!(back, s);
            }
        }
    }
}
