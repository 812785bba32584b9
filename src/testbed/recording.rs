//! [`TestbedRecording`]: what the testbed writes to MCAP each step — the `/trace`
//! numeric topic at the numeric rate, and the `/scene` 3D scene plus `/tf`
//! transforms at the display rate.

use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, FrameTransforms, LinePrimitive, Point3, Pose, Quaternion,
    SceneEntity, SceneUpdate, Vector3, line_primitive,
};
use rapier3d_f64::prelude::{Rotation, Vector};

use super::channels;
use super::components::{BoxGeometry, FrameRole, Kinematics};
use crate::record::{
    McapRecorder, MessageChannel, Metadata, RecordError, RecordingSummary, ScalarChannel,
    TRACE_MESSAGE, TRACE_TOPIC, foxglove_timestamp, sim_time_ns,
};

/// Topic of the 3D scene (`foxglove.SceneUpdate`).
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the frame transforms (`foxglove.FrameTransforms`).
pub const TF_TOPIC: &str = "/tf";
/// The fixed frame every pose is given in (x along the deck, y normal to it).
pub const WORLD_FRAME: &str = "world";
/// A z-up root frame for Foxglove's 3D panel (whose camera orbits about z): `world`
/// is its child, rotated +90° about x so that the deck normal y points up.
pub const DISPLAY_FRAME: &str = "display";

/// An open testbed recording with its channels and decimation.
pub struct TestbedRecording {
    rec: McapRecorder,
    trace: ScalarChannel,
    scene: MessageChannel<SceneUpdate>,
    tf: MessageChannel<FrameTransforms>,
    numeric_every: u64,
    display_every: u64,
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
    /// Open a recording at `path`, logging every `numeric_every`-th step on `/trace`
    /// and every `display_every`-th step on `/scene` and `/tf`.
    pub fn create(
        path: &std::path::Path,
        meta: &Metadata,
        numeric_every: u64,
        display_every: u64,
    ) -> Result<Self, RecordError> {
        let mut rec = McapRecorder::create(path, meta)?;
        let trace = rec.add_scalar_channel(TRACE_TOPIC, TRACE_MESSAGE, &channels::ALL)?;
        let scene = rec.add_channel::<SceneUpdate>(SCENE_TOPIC)?;
        let tf = rec.add_channel::<FrameTransforms>(TF_TOPIC)?;
        Ok(Self {
            rec,
            trace,
            scene,
            tf,
            numeric_every: numeric_every.max(1),
            display_every: display_every.max(1),
        })
    }

    /// Log the trace sample of step `step` if it falls on the numeric rate.
    pub fn log_numeric(&mut self, step: u64, t_s: f64, sample: &[f64]) -> Result<(), RecordError> {
        if step % self.numeric_every == 0 {
            self.rec.log_scalars(self.trace, t_s, sample)?;
        }
        Ok(())
    }

    /// Whether step `step` falls on the display rate.
    pub fn wants_display(&self, step: u64) -> bool {
        step % self.display_every == 0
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
            rotation: Some(Quaternion {
                x: half,
                y: 0.0,
                z: 0.0,
                w: half,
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
        self.log_scene_entities(t_s, entities)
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
        step % self.numeric_every == 0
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

    /// Log more scene entities at `t_s` (an extra `SceneUpdate` on `/scene`; Foxglove
    /// keys entities by id, so these add to the frames' entities of the same time).
    pub fn log_scene_entities(
        &mut self,
        t_s: f64,
        entities: Vec<SceneEntity>,
    ) -> Result<(), RecordError> {
        self.rec.log(
            &mut self.scene,
            t_s,
            &SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
        )
    }

    /// Finish and rename the recording into place.
    pub fn finish(self) -> Result<RecordingSummary, RecordError> {
        self.rec.finish()
    }
}
