//! [`TestbedRecording`]: what the testbed writes to MCAP each step — the `/trace`
//! numeric topic (and its plot-unit copy `/plot`) at the numeric rate, and the `/scene`
//! 3D scene plus `/tf` transforms at the display rate.
//!
//! A topic recorded at a rate r is sampled on the time grid k/r: its k-th message is
//! the first step at or after k/r s ([`RateGrid`]). Over a run the rate is r exactly;
//! the interval between two messages is a whole number of steps, the same every time
//! when 1/(r·dt) is whole (50 Hz at dt 4e-4 s: every 50th step) and otherwise
//! alternating between the two neighbouring counts (1 kHz at dt 4e-4 s: 2 and 3 steps).
//!
//! Each topic's state at a time is whole in one message: Foxglove replays the last
//! message per topic after a seek, so a second `SceneUpdate` on `/scene` at the same
//! time would hide the first. Worlds with more to draw (the loaded machine's deck) add
//! a scene topic of their own ([`TestbedRecording::add_scene`]).

use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, FrameTransforms, LinePrimitive, Point3, Pose, Quaternion,
    SceneEntity, SceneUpdate, TextPrimitive, Vector3, line_primitive,
};
use rapier3d_f64::prelude::{Rotation, Vector};

use super::channels;
use super::components::{BoxGeometry, FrameRole, Kinematics};
use crate::record::{
    McapRecorder, MessageChannel, Metadata, RecordError, RecordingSummary, ScalarChannel,
    TRACE_MESSAGE, TraceTopics, foxglove_timestamp, sim_time_ns,
};

/// Topic of the frames' 3D scene (`foxglove.SceneUpdate`).
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the frame transforms (`foxglove.FrameTransforms`).
pub const TF_TOPIC: &str = "/tf";
/// The fixed frame every pose is given in (x along the deck, y normal to it).
pub const WORLD_FRAME: &str = "world";
/// A z-up root frame for Foxglove's 3D panel (whose camera orbits about z): `world`
/// is its child, rotated +90° about x so that the deck normal y points up.
pub const DISPLAY_FRAME: &str = "display";

/// The steps a topic recorded at `rate_hz` samples, with time step `dt_s`: step n is
/// sampled when a grid time k/rate_hz falls in (t_{n−1}, t_n] (step 0 always), i.e.
/// each sample is the first step at or after its grid time, and there is at most one
/// sample per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateGrid {
    /// Grid points per step, rate·dt.
    per_step: f64,
}

impl RateGrid {
    /// The grid of `rate_hz` for steps of `dt_s` (both positive).
    pub fn new(rate_hz: f64, dt_s: f64) -> Self {
        Self {
            per_step: rate_hz * dt_s,
        }
    }

    /// Grid points at or before step `step` less one: ⌊n·rate·dt⌋, with a relative
    /// allowance of 1e-9 for a product that should be whole.
    fn index(&self, step: u64) -> u64 {
        let x = step as f64 * self.per_step;
        (x + 1e-9 * x.max(1.0)).floor() as u64
    }

    /// Whether step `step` is sampled.
    pub fn wants(&self, step: u64) -> bool {
        step == 0 || self.index(step) > self.index(step - 1)
    }
}

/// Handle of a scene topic made by [`TestbedRecording::add_scene`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneChannel(usize);

/// An open testbed recording with its channels and sampling grids.
pub struct TestbedRecording {
    rec: McapRecorder,
    trace: TraceTopics,
    scene: MessageChannel<SceneUpdate>,
    extra_scenes: Vec<MessageChannel<SceneUpdate>>,
    tf: MessageChannel<FrameTransforms>,
    numeric: RateGrid,
    display: RateGrid,
    /// The `display → world` rotation (x, y, z, w) when not the plain y-up turn.
    display_rotation: Option<[f64; 4]>,
}

fn color(role: FrameRole) -> Color {
    let (r, g, b, a) = match role {
        FrameRole::Ground => (0.45, 0.45, 0.45, 1.0),
        FrameRole::MainFrame => (0.20, 0.45, 0.80, 0.6),
        FrameRole::FloatingFrame => (0.90, 0.55, 0.15, 0.9),
    };
    Color { r, g, b, a }
}

fn vector3(v: Vector) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: Rotation) -> Quaternion {
    Quaternion {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    }
}

/// The label drawn on a frame's front face.
fn label(role: FrameRole) -> &'static str {
    match role {
        FrameRole::Ground => "ground",
        FrameRole::MainFrame => "main frame (x1)",
        FrameRole::FloatingFrame => "floating frame (x1 + x2)",
    }
}

/// Letter height of the frames' labels, m (the floating frame's front face is 0.3 m).
const LABEL_HEIGHT_M: f64 = 0.15;

/// Where the drawn springs sit, as fractions of the half-lengths of a box in x and z.
const SPRING_INSET: f64 = 0.8;

/// Lines standing for the support springs (ground top to main frame bottom) and the
/// shear springs (main frame top to floating frame bottom), four of each, at the
/// corners of the upper box; they lean as the frames move.
fn spring_lines(
    bodies: &[(&FrameRole, &Kinematics, &BoxGeometry)],
    stamp: Option<foxglove::messages::Timestamp>,
) -> Option<SceneEntity> {
    let find = |role| {
        bodies
            .iter()
            .find(|(r, _, _)| **r == role)
            .map(|(_, k, g)| (k.position_m, k.rest_m, g.size_m))
    };
    let (ground, main, float) = (
        find(FrameRole::Ground)?,
        find(FrameRole::MainFrame)?,
        find(FrameRole::FloatingFrame)?,
    );
    let mut points = Vec::new();
    // (lower body, upper body): lines from the lower's top face to the upper's bottom
    // face, at the upper's corners, each end moving with its own body.
    for ((lo_p, lo_rest, lo_s), (up_p, up_rest, up_s)) in [(ground, main), (main, float)] {
        for (sx, sz) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let dx = sx * SPRING_INSET * 0.5 * up_s[0];
            let dz = sz * SPRING_INSET * 0.5 * up_s[2];
            // The lower end is fixed to the lower body, below the upper end at rest.
            points.push(Point3 {
                x: lo_p.x + (up_rest.x - lo_rest.x) + dx,
                y: lo_p.y + 0.5 * lo_s[1],
                z: lo_p.z + dz,
            });
            points.push(Point3 {
                x: up_p.x + dx,
                y: up_p.y - 0.5 * up_s[1],
                z: up_p.z + dz,
            });
        }
    }
    Some(SceneEntity {
        timestamp: stamp,
        frame_id: WORLD_FRAME.to_string(),
        id: "springs".to_string(),
        lines: vec![LinePrimitive {
            r#type: line_primitive::Type::LineList as i32,
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                }),
                orientation: Some(Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                }),
            }),
            thickness: 3.0,
            scale_invariant: true,
            points,
            color: Some(Color {
                r: 0.1,
                g: 0.7,
                b: 0.3,
                a: 1.0,
            }),
            ..Default::default()
        }],
        ..Default::default()
    })
}

impl TestbedRecording {
    /// Open a recording at `path` for steps of `dt_s`, logging `/trace` and `/plot` at
    /// `numeric_rate_hz` and `/scene` and `/tf` at `display_rate_hz` ([`RateGrid`]).
    pub fn create(
        path: &std::path::Path,
        meta: &Metadata,
        dt_s: f64,
        numeric_rate_hz: f64,
        display_rate_hz: f64,
    ) -> Result<Self, RecordError> {
        let mut rec = McapRecorder::create(path, meta)?;
        let trace = TraceTopics::add(&mut rec, TRACE_MESSAGE, &channels::ALL)?;
        let scene = rec.add_channel::<SceneUpdate>(SCENE_TOPIC)?;
        let tf = rec.add_channel::<FrameTransforms>(TF_TOPIC)?;
        Ok(Self {
            rec,
            trace,
            scene,
            extra_scenes: Vec::new(),
            tf,
            numeric: RateGrid::new(numeric_rate_hz, dt_s),
            display: RateGrid::new(display_rate_hz, dt_s),
            display_rotation: None,
        })
    }

    /// Log the trace sample of step `step` (on `/trace` and `/plot`) if it falls on the
    /// numeric rate.
    pub fn log_numeric(&mut self, step: u64, t_s: f64, sample: &[f64]) -> Result<(), RecordError> {
        if self.numeric.wants(step) {
            self.trace.log(&mut self.rec, t_s, sample)?;
        }
        Ok(())
    }

    /// Whether step `step` falls on the display rate.
    pub fn wants_display(&self, step: u64) -> bool {
        self.display.wants(step)
    }

    /// Show the machine on a deck inclined by `alpha_rad` (the discharge end, +x,
    /// lower): the `display → world` transform turns the machine's axes by −α about z
    /// before the y-up to z-up turn.
    pub fn set_deck_inclination(&mut self, alpha_rad: f64) {
        use nalgebra::{UnitQuaternion, Vector3 as V};
        let q = UnitQuaternion::from_axis_angle(&V::x_axis(), std::f64::consts::FRAC_PI_2)
            * UnitQuaternion::from_axis_angle(&V::z_axis(), -alpha_rad);
        self.display_rotation = Some([q.i, q.j, q.k, q.w]);
    }

    /// Log the scene and transforms of `bodies` at time `t_s`.
    pub fn log_display(
        &mut self,
        t_s: f64,
        bodies: &[(&FrameRole, &Kinematics, &BoxGeometry)],
    ) -> Result<(), RecordError> {
        let stamp = Some(foxglove_timestamp(sim_time_ns(t_s).unwrap_or(0)));
        let mut entities = Vec::with_capacity(bodies.len());
        let mut transforms = Vec::with_capacity(bodies.len() + 1);
        let half = std::f64::consts::FRAC_1_SQRT_2;
        transforms.push(FrameTransform {
            timestamp: stamp,
            parent_frame_id: DISPLAY_FRAME.to_string(),
            child_frame_id: WORLD_FRAME.to_string(),
            translation: Some(Vector3 {
                x: 0.0,
                y: 0.0,
                z: 0.0,
            }),
            rotation: Some(match self.display_rotation {
                Some([x, y, z, w]) => Quaternion { x, y, z, w },
                None => Quaternion {
                    x: half,
                    y: 0.0,
                    z: 0.0,
                    w: half,
                },
            }),
        });
        for (role, kin, geom) in bodies {
            let pose = Pose {
                position: Some(vector3(kin.position_m)),
                orientation: Some(quaternion(kin.rotation)),
            };
            entities.push(SceneEntity {
                timestamp: stamp,
                frame_id: WORLD_FRAME.to_string(),
                id: role.name().to_string(),
                cubes: vec![CubePrimitive {
                    pose: Some(pose),
                    size: Some(Vector3 {
                        x: geom.size_m[0],
                        y: geom.size_m[1],
                        z: geom.size_m[2],
                    }),
                    color: Some(color(**role)),
                }],
                // Flat on the front face (+z), along x.
                texts: vec![TextPrimitive {
                    pose: Some(Pose {
                        position: Some(vector3(
                            kin.position_m + Vector::new(0.0, 0.0, 0.5 * geom.size_m[2] + 0.005),
                        )),
                        orientation: Some(Quaternion {
                            x: 0.0,
                            y: 0.0,
                            z: 0.0,
                            w: 1.0,
                        }),
                    }),
                    billboard: false,
                    font_size: LABEL_HEIGHT_M,
                    scale_invariant: false,
                    color: Some(Color {
                        r: 0.05,
                        g: 0.05,
                        b: 0.05,
                        a: 1.0,
                    }),
                    text: label(**role).to_string(),
                }],
                ..Default::default()
            });
            transforms.push(FrameTransform {
                timestamp: stamp,
                parent_frame_id: WORLD_FRAME.to_string(),
                child_frame_id: role.name().to_string(),
                translation: Some(vector3(kin.position_m)),
                rotation: Some(quaternion(kin.rotation)),
            });
        }
        entities.extend(spring_lines(bodies, stamp));
        self.rec
            .log(&mut self.tf, t_s, &FrameTransforms { transforms })?;
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        self.rec.log(&mut self.scene, t_s, &update)
    }

    /// Add a numeric topic (a `flipflow.*` message of one double per field) to the
    /// recording, for worlds that log more than the frames' `/trace`.
    pub fn add_scalars(
        &mut self,
        topic: &str,
        message_name: &str,
        fields: &[(&str, &str)],
    ) -> Result<ScalarChannel, RecordError> {
        self.rec.add_scalar_channel(topic, message_name, fields)
    }

    /// Whether step `step` falls on the numeric rate.
    pub fn wants_numeric(&self, step: u64) -> bool {
        self.numeric.wants(step)
    }

    /// Add a numeric topic in SI units and its plot-unit copy (`si`, `plot`: topic and
    /// message name each), for worlds that log more than the frames' `/trace`.
    pub fn add_scalar_pair(
        &mut self,
        si: (&str, &str),
        plot: (&str, &str),
        fields: &[(&str, &str)],
    ) -> Result<TraceTopics, RecordError> {
        TraceTopics::add_pair(&mut self.rec, si, plot, fields)
    }

    /// Log one sample (SI values) of a pair made by
    /// [`add_scalar_pair`](Self::add_scalar_pair) on both its topics.
    pub fn log_scalar_pair(
        &mut self,
        pair: &mut TraceTopics,
        t_s: f64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        pair.log(&mut self.rec, t_s, values)
    }

    /// Log one sample of a topic made by [`add_scalars`](Self::add_scalars).
    pub fn log_scalars(
        &mut self,
        ch: ScalarChannel,
        t_s: f64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        self.rec.log_scalars(ch, t_s, values)
    }

    /// Add a scene topic (`foxglove.SceneUpdate`) for entities beyond the frames'.
    pub fn add_scene(&mut self, topic: &str) -> Result<SceneChannel, RecordError> {
        self.extra_scenes
            .push(self.rec.add_channel::<SceneUpdate>(topic)?);
        Ok(SceneChannel(self.extra_scenes.len() - 1))
    }

    /// Log the whole state of a topic made by [`add_scene`](Self::add_scene) at `t_s`:
    /// one `SceneUpdate` holding every entity (the entities' own timestamps should be
    /// `t_s`).
    pub fn log_scene(
        &mut self,
        ch: SceneChannel,
        t_s: f64,
        entities: Vec<SceneEntity>,
    ) -> Result<(), RecordError> {
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        self.rec.log(&mut self.extra_scenes[ch.0], t_s, &update)
    }

    /// Write a further metadata record `name` before finishing (how the run ended).
    pub fn write_metadata(
        &mut self,
        name: &str,
        metadata: std::collections::BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        self.rec.write_metadata(name, metadata)
    }

    /// Finish and rename the recording into place.
    pub fn finish(self) -> Result<RecordingSummary, RecordError> {
        self.rec.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The samples of `grid` among the first `n` steps.
    fn sampled(grid: RateGrid, n: u64) -> Vec<u64> {
        (0..n).filter(|&k| grid.wants(k)).collect()
    }

    #[test]
    fn a_whole_number_of_steps_per_sample_samples_every_nth_step() {
        // 50 Hz at dt 4e-4 s: every 50th step, although 50 × 4e-4 is not exact in f64.
        let s = sampled(RateGrid::new(50.0, 4e-4), 1001);
        assert_eq!(s, (0..=1000).step_by(50).collect::<Vec<_>>());
    }

    #[test]
    fn the_rate_is_kept_and_each_sample_is_the_first_step_at_its_grid_time() {
        // 1 kHz at the loaded machine's 4e-4 s and at the frames' 2π/(70·2048) s.
        for dt in [4e-4, std::f64::consts::TAU / 70.0 / 2048.0] {
            let rate = 1000.0;
            let steps = (2.0 / dt).round() as u64; // 2 s
            let s = sampled(RateGrid::new(rate, dt), steps);
            let last_t = (steps - 1) as f64 * dt;
            assert_eq!(
                s.len() as u64,
                (last_t * rate + 1e-9).floor() as u64 + 1,
                "dt {dt}"
            );
            for (k, &n) in s.iter().enumerate() {
                let grid_t = k as f64 / rate;
                assert!(
                    n as f64 * dt >= grid_t - 1e-12,
                    "sample {k} before its time"
                );
                assert!(
                    n == 0 || ((n - 1) as f64 * dt) < grid_t - 1e-12,
                    "sample {k} at step {n} is not the first at or after {grid_t} s"
                );
            }
        }
    }

    #[test]
    fn a_rate_above_the_step_rate_samples_every_step() {
        let s = sampled(RateGrid::new(1e4, 4e-4), 100);
        assert_eq!(s, (0..100).collect::<Vec<_>>());
    }
}
