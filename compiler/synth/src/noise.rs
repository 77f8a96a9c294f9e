//! Sensor noise profiles: what a motion-capture system or a markerless (camera) tracker adds
//! to the true poses.
//!
//! | profile | position | orientation | also |
//! |---|---|---|---|
//! | `none` | exact | exact | — |
//! | `mocap` | white, σ = 0.5 mm per axis | white, σ = 0.2° per axis | — |
//! | `markerless` | white σ = 6 mm plus a drift (first-order, τ = 0.3 s, σ = 5 mm) per axis: ≈ 8 mm | white, σ = 2° per axis | 2 % of samples dropped, one occlusion of 0.1–0.3 s of an object while it is held, 0.2 % outliers displaced 15–25 cm |
//!
//! The first and the last frame are never dropped, so that every recording starts at t = 0
//! and lasts exactly its duration. The noise has its own random stream: changing the profile
//! never changes the motion.

use nalgebra::{UnitQuaternion, Vector3};

use crate::SynthError;
use crate::geometry::{Pose, shifted};
use crate::random::{Random, Stream};

/// A noise profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Noise {
    /// Exact poses (tests).
    None,
    /// A marker-based motion-capture system.
    Mocap,
    /// A markerless tracker from video.
    Markerless,
}

impl Noise {
    /// Every profile.
    pub const ALL: [Noise; 3] = [Noise::None, Noise::Mocap, Noise::Markerless];

    /// The profile's name.
    pub fn as_str(self) -> &'static str {
        match self {
            Noise::None => "none",
            Noise::Mocap => "mocap",
            Noise::Markerless => "markerless",
        }
    }

    /// Parses a profile name.
    pub fn parse(text: &str) -> Result<Noise, SynthError> {
        Noise::ALL
            .into_iter()
            .find(|noise| noise.as_str() == text)
            .ok_or_else(|| SynthError::UnknownNoise(text.to_owned()))
    }

    /// The numbers of the profile.
    pub fn model(self) -> NoiseModel {
        let quiet = NoiseModel {
            position_sigma_m: 0.0,
            rotation_sigma_rad: 0.0,
            drift_sigma_m: 0.0,
            drift_tau_s: 0.3,
            drop_probability: 0.0,
            outlier_probability: 0.0,
            outlier_distance_m: (0.15, 0.25),
            occlusion_s: None,
        };
        match self {
            Noise::None => quiet,
            Noise::Mocap => NoiseModel {
                position_sigma_m: 0.5e-3,
                rotation_sigma_rad: 0.2f64.to_radians(),
                ..quiet
            },
            Noise::Markerless => NoiseModel {
                position_sigma_m: 6e-3,
                rotation_sigma_rad: 2f64.to_radians(),
                drift_sigma_m: 5e-3,
                drop_probability: 0.02,
                outlier_probability: 0.002,
                occlusion_s: Some((0.1, 0.3)),
                ..quiet
            },
        }
    }
}

/// The numbers of a noise profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// White position noise, σ per axis, metres.
    pub position_sigma_m: f64,
    /// White orientation noise, σ per axis of the rotation vector, radians.
    pub rotation_sigma_rad: f64,
    /// Stationary σ per axis of a first-order drift, metres.
    pub drift_sigma_m: f64,
    /// Time constant of the drift, seconds.
    pub drift_tau_s: f64,
    /// Probability that a sample is not delivered.
    pub drop_probability: f64,
    /// Probability that a sample is an outlier.
    pub outlier_probability: f64,
    /// Range of the outliers' displacement, metres.
    pub outlier_distance_m: (f64, f64),
    /// Duration range of the one occlusion of a held object, seconds.
    pub occlusion_s: Option<(f64, f64)>,
}

/// Applies a noise profile frame after frame.
#[derive(Debug, Clone)]
pub struct Noiser {
    model: NoiseModel,
    rng: Random,
    drift: Vec<Vector3<f64>>,
    started: bool,
    decay: f64,
    occlusion: Option<(usize, f64, f64)>,
}

impl Noiser {
    /// A noiser for `entities` entities sampled every `dt` seconds, with the noise stream of
    /// `seed`. `holds` lists (entity, start, end) of every object hold: the occlusion, if the
    /// profile has one, falls inside the longest.
    pub fn new(
        noise: Noise,
        seed: u64,
        entities: usize,
        dt: f64,
        holds: &[(usize, f64, f64)],
    ) -> Self {
        let model = noise.model();
        let mut rng = Random::new(seed, Stream::Noise);
        let occlusion = model.occlusion_s.and_then(|(low, high)| {
            let longest = holds
                .iter()
                .copied()
                .filter(|(_, start, end)| end - start > high + 0.4)
                .max_by(|a, b| (a.2 - a.1).total_cmp(&(b.2 - b.1)))?;
            let length = rng.uniform(low, high);
            let (entity, start, end) = longest;
            let begin = rng.uniform(start + 0.2, end - 0.2 - length);
            Some((entity, begin, begin + length))
        });
        Noiser {
            model,
            rng,
            drift: vec![Vector3::zeros(); entities],
            started: false,
            decay: (-dt / model.drift_tau_s).exp(),
            occlusion,
        }
    }

    /// The occlusion: (entity, start, end).
    pub fn occlusion(&self) -> Option<(usize, f64, f64)> {
        self.occlusion
    }

    /// The observed poses of one frame. `edge` is true for the first and the last frame,
    /// which are never dropped.
    pub fn apply(&mut self, t: f64, edge: bool, truth: &[Pose], out: &mut Vec<Option<Pose>>) {
        out.clear();
        let model = self.model;
        let drifting = model.drift_sigma_m > 0.0;
        let innovation = model.drift_sigma_m * (1.0 - self.decay * self.decay).sqrt();
        for (entity, pose) in truth.iter().enumerate() {
            if drifting {
                let fresh = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal());
                self.drift[entity] = if self.started {
                    self.drift[entity] * self.decay + fresh * innovation
                } else {
                    fresh * model.drift_sigma_m
                };
            }
            if model.position_sigma_m == 0.0 && model.rotation_sigma_rad == 0.0 && !drifting {
                out.push(Some(*pose));
                continue;
            }
            let white = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal())
                * model.position_sigma_m;
            let spin = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal())
                * model.rotation_sigma_rad;
            let dropped = self.rng.chance(model.drop_probability);
            let outlier = self.rng.chance(model.outlier_probability);
            let occluded = self
                .occlusion
                .is_some_and(|(who, start, end)| who == entity && t >= start && t < end);
            if !edge && (dropped || occluded) {
                out.push(None);
                continue;
            }
            let mut noisy = shifted(pose, white + self.drift[entity]);
            noisy.rotation = UnitQuaternion::from_scaled_axis(spin) * noisy.rotation;
            if outlier && !edge {
                let (low, high) = model.outlier_distance_m;
                let jump = self.rng.direction() * self.rng.uniform(low, high);
                noisy = shifted(&noisy, jump);
            }
            out.push(Some(noisy));
        }
        self.started = true;
    }
}
