//! Contract: one channel list. The lumped model's and the testbed's traces carry
//! exactly `flipflow::channels::ALL` (names, units, order), a motion-only run exactly
//! `channels::MOTION`, and every `/trace` field the Foxglove layouts plot is one of them.

use flipflow::channels;
use flipflow::engine::RunOptions;
use flipflow::scenario::Scenario;
use flipflow::trace::Trace;

fn names_units(t: &Trace) -> Vec<(String, String)> {
    t.channels
        .iter()
        .map(|c| (c.name.clone(), c.unit.clone()))
        .collect()
}

fn expected(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(n, u)| (n.to_string(), u.to_string()))
        .collect()
}

#[test]
fn both_engines_trace_the_one_channel_list() {
    let s = Scenario::load(std::path::Path::new("worlds/frames.ron")).unwrap();
    let lumped = flipflow::lumped::simulate(&s, RunOptions::for_duration(0.05)).unwrap();
    assert_eq!(names_units(&lumped.trace), expected(&channels::ALL));
    let motion = flipflow::lumped::simulate(
        &s,
        RunOptions::for_duration(0.05).with_detail(flipflow::engine::Detail::Motion),
    )
    .unwrap();
    assert_eq!(names_units(&motion.trace), expected(channels::MOTION));
    let testbed = flipflow::testbed::simulate(&s, RunOptions::for_duration(0.05)).unwrap();
    assert_eq!(names_units(&testbed.trace), expected(&channels::ALL));
}

/// Every `/trace.<field>` path in the layouts names a channel of the list.
#[test]
fn the_layouts_plot_only_listed_trace_channels() {
    let names: Vec<&str> = channels::ALL.iter().map(|(n, _)| *n).collect();
    let dir = std::path::Path::new("assets/foxglove");
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, _) in text.match_indices("/trace.") {
            let field: String = text[i + "/trace.".len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            assert!(
                names.contains(&field.as_str()),
                "{}: /trace.{field} is not in flipflow::channels::ALL",
                path.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 0, "no /trace paths found in {}", dir.display());
}
