//! Contract: every Foxglove layout in `assets/foxglove/` matches the recordings it is
//! for — every topic and every message path of every panel exists (with its field),
//! the plots' units are the ones their titles name (never metres), the 3D panels follow
//! a published frame, hide only frames that exist, and point their camera (Foxglove
//! orbits `cameraState.targetOffset`) at what they are for.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use flipflow::record::{self, Metadata};
use flipflow::scenario::Scenario;
use foxglove::messages::{FrameTransforms, SceneUpdate};
use prost::Message as _;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// What a layout is for: the recording it opens, and the scene entities its 3D panel
/// must frame.
struct Case {
    layout: &'static str,
    recording: fn() -> Vec<u8>,
    subject: &'static [&'static str],
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            layout: "flipflow_testbed",
            recording: || record_testbed("worlds/frames.ron", None, 2000),
            subject: &["ground", "main_frame", "floating_frame"],
        },
        Case {
            layout: "flipflow_loaded",
            recording: || record_testbed("worlds/loaded_800.ron", Some(30), 300),
            subject: &["panel", "particles"],
        },
        Case {
            layout: "flipflow_3d",
            recording: || record_testbed("worlds/machine_3d.ron", None, 4000),
            subject: &["ground", "main_frame", "floating_frame"],
        },
        Case {
            layout: "flipflow_3d_loaded",
            recording: || record_testbed("worlds/machine_3d_loaded.ron", Some(30), 300),
            subject: &["panel", "particles"],
        },
        Case {
            layout: "flipflow_screen",
            recording: record_screen,
            subject: &["panel", "deck_walls"],
        },
        Case {
            layout: "flipflow_lumped",
            recording: record_lumped,
            subject: &[],
        },
    ]
}

/// Record `steps` steps of `world` (with `particles` particles if it has a deck) and
/// return the MCAP bytes.
fn record_testbed(world: &str, particles: Option<usize>, steps: u64) -> Vec<u8> {
    crate::common::record_testbed(world, particles, |_| steps).0
}

/// What `flipflow screen worlds/screen_deck.ron --duration 0.2` records.
fn record_screen() -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("flipflow-layout-screen-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args([
            "screen",
            "worlds/screen_deck.ron",
            "--duration",
            "0.2",
            "--out",
        ])
        .arg(&dir)
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(dir.join("screen_deck.mcap")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

/// What `flipflow lumped worlds/baseline.ron` writes as `lumped.mcap`, for 0.3 s.
fn record_lumped() -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("flipflow-layout-lumped-{}", std::process::id()));
    let file = dir.join("lumped.mcap");
    let s = Scenario::load(&Path::new(ROOT).join("worlds/baseline.ron")).unwrap();
    let run =
        flipflow::lumped::simulate(&s, flipflow::engine::RunOptions::for_duration(0.3)).unwrap();
    let meta = Metadata::new("lumped", &s.to_ron(), s.seed, s.dt_s());
    record::write_trace_mcap(&run.trace, &file, &meta).unwrap();
    let bytes = std::fs::read(&file).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

fn load_layout(name: &str) -> serde_json::Value {
    let path = Path::new(ROOT).join(format!("assets/foxglove/{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Topic → field → unit of every channel in `bytes` (Foxglove schemas: no fields).
fn channels(bytes: &[u8]) -> BTreeMap<String, BTreeMap<String, String>> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut out = BTreeMap::new();
    for ch in summary.channels.values() {
        let schema = ch.schema.as_ref().unwrap();
        let mut fields = BTreeMap::new();
        if schema.name.starts_with("flipflow.") {
            for f in record::fields_of_descriptor_set(&schema.name, &schema.data).unwrap() {
                let unit = ch.metadata.get(&format!("unit.{f}")).cloned();
                fields.insert(f.clone(), unit.unwrap_or_else(|| panic!("{f}: no unit")));
            }
        }
        out.insert(ch.topic.clone(), fields);
    }
    out
}

/// The first message of each 3D topic with its entities' centres and outer points
/// (cube corners, rotation ignored; sphere centres) in the display frame, and every
/// transform frame named in `/tf`.
struct Scene {
    centres: BTreeMap<String, Vec<[f64; 3]>>,
    outline: BTreeMap<String, Vec<[f64; 3]>>,
    frames: BTreeSet<String>,
}

/// The recording's `display → world` transform (rotation, translation): world y, the
/// deck normal, turned up (+90° about x), after the deck's inclination on the 3D
/// machine (−α about z). Taken from the first `/tf` message that has it; a recording
/// without `/tf` (the lumped model's, no scene) gets the plain turn.
fn display_from_world(bytes: &[u8]) -> (nalgebra::UnitQuaternion<f64>, nalgebra::Vector3<f64>) {
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.schema.as_ref().unwrap().name != "foxglove.FrameTransforms" {
            continue;
        }
        for t in FrameTransforms::decode(&m.data[..]).unwrap().transforms {
            if t.parent_frame_id == "display" && t.child_frame_id == "world" {
                let q = t.rotation.unwrap();
                let v = t.translation.unwrap_or_default();
                return (
                    nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        q.w, q.x, q.y, q.z,
                    )),
                    nalgebra::Vector3::new(v.x, v.y, v.z),
                );
            }
        }
    }
    (
        nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Vector3::x_axis(),
            std::f64::consts::FRAC_PI_2,
        ),
        nalgebra::Vector3::zeros(),
    )
}

fn scene(bytes: &[u8]) -> Scene {
    let mut centres: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
    let mut outline: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
    let mut frames = BTreeSet::new();
    let mut seen = BTreeSet::new();
    let (rotation, translation) = display_from_world(bytes);
    let display_of = |p: &foxglove::messages::Vector3| -> [f64; 3] {
        let d = rotation * nalgebra::Vector3::new(p.x, p.y, p.z) + translation;
        [d.x, d.y, d.z]
    };
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let enc = &m.channel.schema.as_ref().unwrap().name;
        if enc == "foxglove.FrameTransforms" {
            for t in FrameTransforms::decode(&m.data[..]).unwrap().transforms {
                frames.insert(t.parent_frame_id);
                frames.insert(t.child_frame_id);
            }
        } else if enc == "foxglove.SceneUpdate" && seen.insert(m.channel.topic.clone()) {
            for e in SceneUpdate::decode(&m.data[..]).unwrap().entities {
                assert_eq!(e.frame_id, "world", "entity {} frame", e.id);
                let c = centres.entry(e.id.clone()).or_default();
                let o = outline.entry(e.id.clone()).or_default();
                for cube in &e.cubes {
                    let p = cube.pose.as_ref().unwrap().position.as_ref().unwrap();
                    let h = cube.size.as_ref().unwrap();
                    c.push(display_of(p));
                    for k in 0..8 {
                        let sign = |bit: i32| if k & bit == 0 { -0.5 } else { 0.5 };
                        o.push(display_of(&foxglove::messages::Vector3 {
                            x: p.x + sign(1) * h.x,
                            y: p.y + sign(2) * h.y,
                            z: p.z + sign(4) * h.z,
                        }));
                    }
                }
                for sphere in &e.spheres {
                    let p = display_of(sphere.pose.as_ref().unwrap().position.as_ref().unwrap());
                    c.push(p);
                    o.push(p);
                }
            }
        }
    }
    Scene {
        centres,
        outline,
        frames,
    }
}

/// (topic, field or "") of a message path `/topic.field`.
fn split(path: &str) -> (String, String) {
    match path.split_once('.') {
        Some((t, f)) => (t.to_string(), f.to_string()),
        None => (path.to_string(), String::new()),
    }
}

/// The camera of a 3D panel as Foxglove 1.48 places it: orbiting `targetOffset` at
/// `distance`, polar angle `phi` from +z, azimuth −`thetaOffset` (degrees); returns
/// (eye, unit view direction, vertical half field of view in radians).
fn camera(cam: &serde_json::Value) -> ([f64; 3], [f64; 3], f64) {
    let num = |k: &str| {
        cam[k]
            .as_f64()
            .unwrap_or_else(|| panic!("cameraState.{k} missing"))
    };
    let target: Vec<f64> = cam["targetOffset"]
        .as_array()
        .expect("cameraState.targetOffset (Foxglove ignores cameraState.target)")
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let (d, phi, theta) = (
        num("distance"),
        num("phi").to_radians(),
        -num("thetaOffset").to_radians(),
    );
    // three.js spherical (y up) turned +90° about x into the z-up display frame.
    let offset = [
        d * phi.sin() * theta.sin(),
        -d * phi.sin() * theta.cos(),
        d * phi.cos(),
    ];
    let eye = [
        target[0] + offset[0],
        target[1] + offset[1],
        target[2] + offset[2],
    ];
    let dir = [-offset[0] / d, -offset[1] / d, -offset[2] / d];
    (eye, dir, 0.5 * num("fovy").to_radians())
}

/// Angle between the view direction and the ray from the eye to `p`, radians.
fn off_axis(eye: [f64; 3], dir: [f64; 3], p: [f64; 3]) -> f64 {
    let r = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
    let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    ((r[0] * dir[0] + r[1] * dir[1] + r[2] * dir[2]) / n)
        .clamp(-1.0, 1.0)
        .acos()
}

/// Check the layout `case` against its recording; returns the `/plot` fields with
/// their units.
fn check(case: &Case) -> BTreeMap<String, String> {
    let layout = load_layout(case.layout);
    let bytes = (case.recording)();
    let topics = channels(&bytes);
    let scene = scene(&bytes);
    let name = case.layout;
    let mut panels_3d = 0;
    let mut paths = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let title = panel["foxglovePanelTitle"]
            .as_str()
            .unwrap_or_else(|| panic!("{name}: {id} has no title"));
        if id.starts_with("3D!") {
            panels_3d += 1;
            for topic in panel["topics"].as_object().unwrap().keys() {
                assert!(
                    topics.contains_key(topic),
                    "{name}: {id} topic {topic} not in the recording"
                );
            }
            let follow = panel["followTf"].as_str().unwrap();
            assert!(
                scene.frames.contains(follow),
                "{name}: followTf {follow} not among {:?}",
                scene.frames
            );
            for key in panel["transforms"].as_object().unwrap().keys() {
                let frame = key.strip_prefix("frame:").expect("frame:<id> keys");
                assert!(
                    scene.frames.contains(frame),
                    "{name}: transform setting for a frame {frame} that is not published"
                );
            }
            // The subject is in view: every entity centre within the vertical half
            // field of view of the camera's axis (the narrower one in a landscape
            // panel), and it is not a speck (its outer points reach a third of the
            // half field at least).
            let (eye, dir, half_fov) = camera(&panel["cameraState"]);
            let mut spread: Vec<f64> = Vec::new();
            for entity in case.subject {
                for p in &scene.outline[*entity] {
                    spread.push(off_axis(eye, dir, *p));
                }
                let pts = scene
                    .centres
                    .get(*entity)
                    .unwrap_or_else(|| panic!("{name}: no entity {entity} in the scene"));
                assert!(!pts.is_empty(), "{name}: entity {entity} is empty");
                for p in pts {
                    let a = off_axis(eye, dir, *p);
                    assert!(
                        a < half_fov,
                        "{name}: {entity} at {p:?} is {:.1}° off the camera axis (half field \
                         {:.1}°)",
                        a.to_degrees(),
                        half_fov.to_degrees()
                    );
                }
            }
            let widest = spread.iter().cloned().fold(0.0, f64::max);
            assert!(
                widest > half_fov / 3.0,
                "{name}: the subject spans only {:.1}° of a {:.1}° half field (zoom in)",
                widest.to_degrees(),
                half_fov.to_degrees()
            );
        }
        if id.starts_with("Plot!") {
            let mut named: Vec<&str> = panel["paths"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p["value"].as_str().unwrap())
                .collect();
            if let Some(x) = panel.get("xAxisPath") {
                named.push(x["value"].as_str().unwrap());
            }
            for path in named {
                paths += 1;
                let (topic, field) = split(path);
                let fields = topics
                    .get(&topic)
                    .unwrap_or_else(|| panic!("{name}: {id} topic {topic} not in the recording"));
                let unit = fields.get(&field).unwrap_or_else(|| {
                    panic!("{name}: {id} field {path} not in the recording ({fields:?})")
                });
                assert_ne!(unit, "m", "{name}: {id} plots {path} in metres: use /plot");
                assert!(
                    unit == "1" || title.contains(&format!("({unit})")),
                    "{name}: {id} plots {path} in {unit} but its title {title:?} does not say so"
                );
            }
        }
    }
    assert_eq!(
        panels_3d,
        usize::from(!case.subject.is_empty()),
        "{name}: one 3D panel when there is a subject"
    );
    assert!(paths >= 3, "{name}: only {paths} message paths");
    topics
        .get(record::PLOT_TOPIC)
        .cloned()
        .unwrap_or_else(|| panic!("{name}: no {} topic", record::PLOT_TOPIC))
}

#[test]
fn every_layout_matches_its_recording() {
    let dir = Path::new(ROOT).join("assets/foxglove");
    let shipped: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let cases = cases();
    let checked: BTreeSet<String> = cases.iter().map(|c| c.layout.to_string()).collect();
    assert_eq!(shipped, checked, "every shipped layout has a case here");
    let plots: Vec<BTreeMap<String, String>> = cases.iter().map(check).collect();
    // The lumped and the testbed recordings plot the same fields in the same units.
    assert!(plots.windows(2).all(|w| w[0] == w[1]), "{plots:?}");
    assert_eq!(plots[0].get("x2_mm").map(String::as_str), Some("mm"));
    assert_eq!(
        plots[0].get("rss_elastic_force_kn").map(String::as_str),
        Some("kN")
    );
}

#[test]
fn the_loaded_recording_draws_every_segment_and_particle() {
    let bytes = record_testbed("worlds/loaded_800.ron", Some(30), 300);
    let (mut panels, mut particles) = (0, 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == flipflow::machine::DECK_SCENE_TOPIC {
            let u = SceneUpdate::decode(&m.data[..]).unwrap();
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
