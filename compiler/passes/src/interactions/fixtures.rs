//! Small constructed recordings for the unit tests of interaction detection: bodies whose
//! positions are functions of time, sampled on a uniform clock, with reproducible noise.

use duet_ir::{
    Clock, ConditioningReport, Entity, EntityId, Pose, RateOrigin, Role, SampledRecording,
    SampledTrack, SourceFormat, TimeSource,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

/// A point in the world frame (z is up).
pub fn at(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// Reproducible white noise of standard deviation `sigma` per axis: stream `seed` at time `t`.
pub fn noise(seed: u64, t: f64, sigma: f64) -> Vector3<f64> {
    // SplitMix64 of (seed, t); the sum of four uniforms is close enough to a Gaussian.
    let mut state = seed ^ t.to_bits().rotate_left(17);
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    // Four uniforms on [0, 1) sum to mean 2, variance 1/3.
    let mut gaussian = || ((next() + next() + next() + next()) - 2.0) * 3f64.sqrt() * sigma;
    Vector3::new(gaussian(), gaussian(), gaussian())
}

type Path = Box<dyn Fn(f64) -> Vector3<f64>>;

/// A demonstration under construction: bodies and their paths.
pub struct Demo {
    rate_hz: f64,
    frames: usize,
    bodies: Vec<(String, Role, Path)>,
    hidden: Vec<(usize, usize, usize)>,
}

impl Demo {
    /// An empty demonstration of `seconds` at `rate_hz`.
    pub fn new(rate_hz: f64, seconds: f64) -> Self {
        Demo {
            rate_hz,
            frames: (seconds * rate_hz).round() as usize,
            bodies: Vec::new(),
            hidden: Vec::new(),
        }
    }

    /// Adds a body (entity id: the number of bodies before it) following `path` (t in s).
    pub fn body(
        mut self,
        name: &str,
        role: Role,
        path: impl Fn(f64) -> Vector3<f64> + 'static,
    ) -> Self {
        self.bodies.push((name.to_owned(), role, Box::new(path)));
        self
    }

    /// Hides `entity` over frames `from..to` (an occlusion).
    pub fn hide(mut self, entity: usize, from: usize, to: usize) -> Self {
        self.hidden.push((entity, from, to));
        self
    }

    /// The entity id of the body called `name`.
    pub fn id(&self, name: &str) -> EntityId {
        let index = self
            .bodies
            .iter()
            .position(|(body, _, _)| body == name)
            .unwrap_or_else(|| panic!("no body {name}"));
        EntityId(index as u32)
    }

    /// The recording on its clock, every body with identity orientation.
    pub fn sampled(&self) -> SampledRecording {
        let entities = self
            .bodies
            .iter()
            .map(|(name, role, _)| Entity {
                name: name.clone(),
                source_name: name.clone(),
                role: *role,
                orientation_known: true,
            })
            .collect();
        let tracks =
            self.bodies
                .iter()
                .enumerate()
                .map(|(index, (_, _, path))| SampledTrack {
                    poses: (0..self.frames)
                        .map(|k| {
                            Pose::from_parts(
                                Translation3::from(path(k as f64 / self.rate_hz)),
                                UnitQuaternion::identity(),
                            )
                        })
                        .collect(),
                    observed: (0..self.frames)
                        .map(|k| {
                            !self.hidden.iter().any(|&(entity, from, to)| {
                                entity == index && (from..to).contains(&k)
                            })
                        })
                        .collect(),
                })
                .collect();
        SampledRecording {
            format: SourceFormat::Csv,
            frame: "world".into(),
            time_source: TimeSource::TimeColumn,
            entities,
            clock: Clock {
                rate_hz: self.rate_hz,
                frames: self.frames,
            },
            tracks,
            report: ConditioningReport {
                max_gap_s: 0.25,
                max_speed_m_per_s: 5.0,
                rate_origin: RateOrigin::Declared,
                entities: Vec::new(),
            },
            warnings: Vec::new(),
        }
    }

    /// The right hand `hand` holding the single object `object` over `frames`.
    pub fn right_grasp(
        &self,
        hand: &str,
        object: &str,
        frames: std::ops::Range<usize>,
    ) -> super::hand_object::Grasp {
        super::hand_object::Grasp {
            side: duet_ir::Side::Right,
            hand: self.id(hand),
            node: duet_ir::Node::Object(self.id(object)),
            members: vec![self.id(object)],
            frames,
        }
    }
}

/// Linear motion from `from` (until `t0`) to `to` (from `t1` on).
pub fn between(
    t: f64,
    (t0, from): (f64, Vector3<f64>),
    (t1, to): (f64, Vector3<f64>),
) -> Vector3<f64> {
    let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    from + (to - from) * s
}
