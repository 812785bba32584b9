//! Contract: every topic (and every `/trace` field) named in the shipped Foxglove
//! layout exists in a testbed recording, and the 3D panel's frame is published.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use flipflow::record::{self, Metadata};
use flipflow::scenario::Scenario;
use flipflow::testbed::Testbed;
use prost::Message as _;

const LAYOUT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/foxglove/flipflow_testbed.json"
);
const LOADED_LAYOUT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/foxglove/flipflow_loaded.json"
);

/// (topic, field path or "") for every message path and topic in the layout.
fn layout_paths(layout: &serde_json::Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let split = |p: &str| match p.split_once('.') {
        Some((t, f)) => (t.to_string(), f.to_string()),
        None => (p.to_string(), String::new()),
    };
    for (id, panel) in layout["configById"].as_object().unwrap() {
        if id.starts_with("3D!") {
            for topic in panel["topics"].as_object().unwrap().keys() {
                out.push((topic.clone(), String::new()));
            }
        }
        if id.starts_with("Plot!") {
            for p in panel["paths"].as_array().unwrap() {
                out.push(split(p["value"].as_str().unwrap()));
            }
            if let Some(x) = panel.get("xAxisPath") {
                out.push(split(x["value"].as_str().unwrap()));
            }
        }
    }
    out
}

/// Record `steps` steps of `world` (with `particles` particles if it has a deck) and
/// return the MCAP bytes.
fn record(world: &str, particles: Option<usize>, steps: usize) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!(
        "flipflow-layout-{}-{}",
        std::process::id(),
        world.replace('/', "_")
    ));
    let file = dir.join("layout.mcap");
    let mut s = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(world)).unwrap();
    if let Some(n) = particles {
        s.particles.count = n;
    }
    let mut tb = Testbed::new(&s).unwrap();
    flipflow::machine::install(&mut tb, &s).unwrap();
    tb.start_recording(
        &file,
        &Metadata::new("testbed", &s.to_ron(), s.seed, tb.dt_s()),
    )
    .unwrap();
    for _ in 0..steps {
        tb.step().unwrap();
    }
    tb.finish_recording().unwrap();
    let bytes = std::fs::read(&file).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

/// Every topic and field of the layout at `layout_path` is in the recording `bytes`,
/// and the 3D panel follows a published frame.
fn check_layout(layout_path: &str, bytes: &[u8]) {
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(layout_path).unwrap()).unwrap();
    let paths = layout_paths(&layout);
    assert!(paths.len() >= 5, "layout names its topics: {paths:?}");
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut fields: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for ch in summary.channels.values() {
        let schema = ch.schema.as_ref().unwrap();
        let f = if schema.name.starts_with("flipflow.") {
            record::fields_of_descriptor_set(&schema.name, &schema.data).unwrap()
        } else {
            Vec::new()
        };
        fields.insert(ch.topic.clone(), f.into_iter().collect());
    }
    for (topic, field) in &paths {
        let f = fields
            .get(topic)
            .unwrap_or_else(|| panic!("layout topic {topic} not in the recording"));
        if !field.is_empty() {
            assert!(
                f.contains(field),
                "layout field {topic}.{field} not in the recording ({f:?})"
            );
        }
    }
    let follow = layout["configById"]["3D!flipflow"]["followTf"]
        .as_str()
        .unwrap();
    let mut frames = BTreeSet::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/tf" {
            let tf = foxglove::messages::FrameTransforms::decode(&m.data[..]).unwrap();
            for t in tf.transforms {
                frames.insert(t.parent_frame_id);
                frames.insert(t.child_frame_id);
            }
        }
    }
    assert!(
        frames.contains(follow),
        "followTf {follow} not among {frames:?}"
    );
}

#[test]
fn every_layout_topic_exists_in_a_recording() {
    check_layout(LAYOUT, &record("worlds/frames.ron", None, 2000));
}

#[test]
fn the_loaded_layout_matches_a_loaded_recording_with_segments_and_particles() {
    let bytes = record("worlds/loaded_800.ron", Some(30), 300);
    check_layout(LOADED_LAYOUT, &bytes);
    // The 3D scene draws every panel segment and every particle.
    let (mut panels, mut particles) = (0, 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/scene" {
            let u = foxglove::messages::SceneUpdate::decode(&m.data[..]).unwrap();
            for e in u.entities {
                match e.id.as_str() {
                    "panel" => {
                        assert_eq!(e.cubes.len(), 16, "16 segments");
                        panels += 1;
                    }
                    "particles" => {
                        assert_eq!(e.spheres.len(), 30, "every particle");
                        assert!(e.spheres.iter().all(|s| s.pose.is_some()));
                        particles += 1;
                    }
                    _ => {}
                }
            }
        }
    }
    assert!(
        panels > 0 && panels == particles,
        "{panels} panel / {particles} particle entities"
    );
}
