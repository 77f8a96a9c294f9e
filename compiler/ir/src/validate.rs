//! The rules an IR value obeys, checked between passes.
//!
//! A frontend or pass that produces IR breaking these rules has a bug; the validator names the
//! entity and the sample so the bug can be found.

use crate::recording::{Recording, Role};
use crate::sampled::SampledRecording;
use crate::scene::{InteractionKind, Node, SceneGraphs};

/// An IR invariant that does not hold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValidationError {
    /// The entity and track tables differ in length.
    #[error("{entities} entities but {tracks} tracks")]
    TableMismatch {
        /// Entities.
        entities: usize,
        /// Tracks.
        tracks: usize,
    },
    /// Times and poses of a track differ in length.
    #[error("entity '{entity}': {times} times but {poses} poses")]
    TrackLengths {
        /// Entity name.
        entity: String,
        /// Times.
        times: usize,
        /// Poses.
        poses: usize,
    },
    /// A sample is not finite, not unit, or out of time order.
    #[error("entity '{entity}', sample {sample} at t = {time:.6} s: {problem}")]
    BadSample {
        /// Entity name.
        entity: String,
        /// Index of the sample.
        sample: usize,
        /// Its time.
        time: f64,
        /// What is wrong.
        problem: &'static str,
    },
    /// Two entities share a name.
    #[error("two entities are named '{0}'")]
    DuplicateName(String),
    /// More than one entity has the same hand role.
    #[error("more than one entity is the {0}")]
    DuplicateHand(&'static str),
    /// The sampled clock is not usable.
    #[error("clock: {0}")]
    Clock(&'static str),
    /// The scene graphs break a rule.
    #[error("scene graphs: {0}")]
    Scene(String),
}

/// Checks a [`Recording`]: parallel tables, unique names, at most one entity per hand, and
/// every sample finite, unit-rotation, non-negative and strictly after the previous one.
pub fn validate_recording(recording: &Recording) -> Result<(), ValidationError> {
    if recording.entities.len() != recording.tracks.len() {
        return Err(ValidationError::TableMismatch {
            entities: recording.entities.len(),
            tracks: recording.tracks.len(),
        });
    }
    check_names_and_hands(
        recording
            .entities
            .iter()
            .map(|entity| (&entity.name, entity.role)),
    )?;
    for (entity, track) in recording.entities.iter().zip(&recording.tracks) {
        if track.times.len() != track.poses.len() {
            return Err(ValidationError::TrackLengths {
                entity: entity.name.clone(),
                times: track.times.len(),
                poses: track.poses.len(),
            });
        }
        let mut previous = f64::NEG_INFINITY;
        for (sample, (&time, pose)) in track.times.iter().zip(&track.poses).enumerate() {
            let bad = |problem| ValidationError::BadSample {
                entity: entity.name.clone(),
                sample,
                time,
                problem,
            };
            if !time.is_finite() || time < 0.0 {
                return Err(bad("time is not a finite, non-negative number"));
            }
            if time <= previous {
                return Err(bad("time does not increase"));
            }
            previous = time;
            if !pose.translation.vector.iter().all(|v| v.is_finite()) {
                return Err(bad("position is not finite"));
            }
            if (pose.rotation.quaternion().norm() - 1.0).abs() > 1e-6 {
                return Err(bad("rotation is not a unit quaternion"));
            }
        }
    }
    Ok(())
}

/// Checks a [`SampledRecording`]: a positive rate, every track as long as the clock, and every
/// observed pose finite.
pub fn validate_sampled(sampled: &SampledRecording) -> Result<(), ValidationError> {
    if !(sampled.clock.rate_hz.is_finite() && sampled.clock.rate_hz > 0.0) {
        return Err(ValidationError::Clock("rate is not a positive number"));
    }
    if sampled.entities.len() != sampled.tracks.len()
        || sampled.entities.len() != sampled.report.entities.len()
    {
        return Err(ValidationError::TableMismatch {
            entities: sampled.entities.len(),
            tracks: sampled.tracks.len(),
        });
    }
    check_names_and_hands(
        sampled
            .entities
            .iter()
            .map(|entity| (&entity.name, entity.role)),
    )?;
    for (entity, track) in sampled.entities.iter().zip(&sampled.tracks) {
        if track.poses.len() != sampled.clock.frames || track.observed.len() != sampled.clock.frames
        {
            return Err(ValidationError::TrackLengths {
                entity: entity.name.clone(),
                times: sampled.clock.frames,
                poses: track.poses.len(),
            });
        }
        for (frame, (pose, &seen)) in track.poses.iter().zip(&track.observed).enumerate() {
            if seen && !pose.translation.vector.iter().all(|v| v.is_finite()) {
                return Err(ValidationError::BadSample {
                    entity: entity.name.clone(),
                    sample: frame,
                    time: sampled.clock.time(frame),
                    problem: "observed position is not finite",
                });
            }
        }
    }
    Ok(())
}

/// Checks [`SceneGraphs`] against the recording they were built from: the runs tile the
/// frames in order, every interaction lies within them, every node names an entity that exists
/// (objects are objects, unities exist and have at least two members), and every OO edge hangs
/// off an object its hand manipulates.
pub fn validate_scene(
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Result<(), ValidationError> {
    let bad = |message: String| Err(ValidationError::Scene(message));
    if scene.frames != sampled.clock.frames {
        return bad(format!(
            "{} frames, but the clock has {}",
            scene.frames, sampled.clock.frames
        ));
    }
    let mut next = 0;
    for run in &scene.runs {
        if run.start != next || run.end <= run.start {
            return bad(format!(
                "run {}..{} does not follow frame {next}",
                run.start, run.end
            ));
        }
        next = run.end;
    }
    if next != scene.frames {
        return bad(format!(
            "the runs end at frame {next}, not {}",
            scene.frames
        ));
    }
    let node_ok = |node: Node| match node {
        Node::Hand(_) => true,
        Node::Object(id) => sampled
            .entities
            .get(id.index())
            .is_some_and(|entity| entity.role == Role::Object),
        Node::Unity(unity) => scene.unities.get(unity.0 as usize).is_some_and(|unity| {
            unity.members.len() >= 2
                && unity.members.iter().all(|id| {
                    sampled
                        .entities
                        .get(id.index())
                        .is_some_and(|e| e.role == Role::Object)
                })
        }),
    };
    for interaction in &scene.interactions {
        if interaction.start >= interaction.end || interaction.end > scene.frames {
            return bad(format!(
                "interaction {:?} spans {}..{}",
                interaction.kind, interaction.start, interaction.end
            ));
        }
        let nodes: Vec<Node> = match interaction.kind {
            InteractionKind::HandObject { object, .. } => vec![object],
            InteractionKind::ObjectObject {
                object, background, ..
            } => vec![object, Node::Object(background)],
        };
        if let Some(node) = nodes.into_iter().find(|node| !node_ok(*node)) {
            return bad(format!(
                "interaction {:?} names {node:?}, which is not an object of the recording",
                interaction.kind
            ));
        }
    }
    for run in &scene.runs {
        for graph in [&run.right, &run.left] {
            let hand = graph.nodes().find(|node| matches!(node, Node::Hand(_)));
            for (from, to, edge) in graph.all_edges() {
                if !edge.relation.is_hand_object()
                    && !hand.is_some_and(|hand| graph.contains_edge(hand, from))
                {
                    return bad(format!(
                        "frames {}..{}: {from:?} rests on {to:?} but no hand manipulates it",
                        run.start, run.end
                    ));
                }
            }
        }
    }
    Ok(())
}

fn check_names_and_hands<'a>(
    entities: impl Iterator<Item = (&'a String, Role)>,
) -> Result<(), ValidationError> {
    let mut names = std::collections::BTreeSet::new();
    let mut right = false;
    let mut left = false;
    for (name, role) in entities {
        if !names.insert(name.as_str()) {
            return Err(ValidationError::DuplicateName(name.clone()));
        }
        let seen = match role {
            Role::RightHand => &mut right,
            Role::LeftHand => &mut left,
            Role::Object => continue,
        };
        if *seen {
            return Err(ValidationError::DuplicateHand(role.as_str()));
        }
        *seen = true;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::{RecordingBuilder, SourceFormat, TimeSource};
    use nalgebra::Isometry3;

    fn two_hands() -> Recording {
        let mut builder = RecordingBuilder::new();
        let right = builder.entity("r");
        let left = builder.entity("l");
        builder.push(right, 0.0, Isometry3::identity());
        builder.push(left, 0.1, Isometry3::identity());
        builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                None,
            )
            .expect("samples")
    }

    #[test]
    fn built_recordings_are_valid() {
        assert_eq!(validate_recording(&two_hands()), Ok(()));
    }

    #[test]
    fn two_right_hands_are_rejected() {
        let mut recording = two_hands();
        recording.entities[0].role = Role::RightHand;
        recording.entities[1].role = Role::RightHand;
        assert_eq!(
            validate_recording(&recording),
            Err(ValidationError::DuplicateHand("right_hand"))
        );
    }

    #[test]
    fn time_going_back_is_rejected() {
        let mut recording = two_hands();
        recording.tracks[0].times.push(0.0);
        recording.tracks[0].poses.push(Isometry3::identity());
        assert!(matches!(
            validate_recording(&recording),
            Err(ValidationError::BadSample {
                problem: "time does not increase",
                ..
            })
        ));
    }
}
