//! Contract: one channel list. The lumped model's and the testbed's traces carry
//! exactly `flipflow::channels::ALL` (names, units, order), a motion-only run exactly
//! `channels::MOTION`, and every `/trace` (or `/plot`) field the Foxglove layouts plot is
//! one of them.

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

/// Every `/trace.<field>` path in the layouts names a channel of the list, and every
/// `/plot.<field>` path the plot-unit copy of one (`record::plot_field`).
#[test]
fn the_layouts_plot_only_listed_trace_channels() {
    let names: Vec<&str> = channels::ALL.iter().map(|(n, _)| *n).collect();
    let plot_names: Vec<String> = channels::ALL
        .iter()
        .map(|(n, u)| flipflow::record::plot_field(n, u).name)
        .collect();
    let dir = std::path::Path::new("assets/foxglove");
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for topic in ["/trace.", "/plot."] {
            for (i, _) in text.match_indices(topic) {
                let field: String = text[i + topic.len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let listed = if topic == "/trace." {
                    names.contains(&field.as_str())
                } else {
                    plot_names.contains(&field)
                };
                assert!(
                    listed,
                    "{}: {topic}{field} is not from flipflow::channels::ALL",
                    path.display()
                );
                checked += 1;
            }
        }
    }
    assert!(
        checked > 0,
        "no /trace or /plot paths found in {}",
        dir.display()
    );
}
