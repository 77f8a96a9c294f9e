//! Duet's intermediate representations.
//!
//! Every frontend lowers into a [`Recording`]: the entities of a demonstration (hands and
//! objects) and, for each, its timestamped 6D poses in metres and seconds, in one fixed frame,
//! with t = 0 at the first sample. The conditioning pass turns it into a [`SampledRecording`]:
//! every entity on one uniform clock, with gaps kept as gaps. The interaction analysis turns
//! that into [`SceneGraphs`]: per-frame scene graphs of each hand, run-length compressed.
//!
//! The files made of them are typed here too, so that every writer and reader shares one
//! definition: the [`Timeline`] of units and primitives (`duet compile --emit timeline`), the
//! [`Truth`] of a synthetic demonstration, and the names of hands, objects and unities
//! ([`names`]).
//!
//! Architecture invariant: this crate does no IO (clippy's `disallowed-methods` in this crate's
//! `clippy.toml` enforces it). It holds data, the rules the data obeys ([`validate`]) and
//! nothing else.

pub mod coordination;
pub mod diagnostic;
pub mod names;
pub mod plan;
pub mod recording;
pub mod sampled;
pub mod scene;
pub mod timeline;
pub mod truth;
pub mod validate;

pub use coordination::{
    Action, Arm, Coordination, InteractionUnit, Mode, Pattern, Primitive, Robots,
};
pub use diagnostic::{Code, Diagnostic, Place, Severity, readable, readable_fixed};
pub use names::unity_name;
pub use plan::{Plan, PlanNode, PlanTree, PortValue, leaf_name, parse_pose_text, pose_text};
pub use recording::{
    Entity, EntityId, Pose, Recording, RecordingBuilder, Role, SourceFormat, TimeSource, Track,
    mean_rotation,
};
pub use sampled::{
    Clock, ConditioningReport, EntityConditioning, Gap, RateOrigin, SampledRecording, SampledTrack,
};
pub use scene::{
    Airborne, Edge, HandGraph, Interaction, InteractionKind, Node, PairSeries, Relation,
    SceneGraphs, SceneRun, Side, Unity, UnityId,
};
pub use timeline::Timeline;
pub use truth::Truth;
pub use validate::{ValidationError, validate_recording, validate_sampled, validate_scene};
