//! Synthetic bimanual demonstrations with exact ground truth, and writers for every recording
//! format Duet reads.
//!
//! A scenario ([`scenarios::SCENARIOS`]) is a script: a scene and one action list per hand
//! ([`script`]). The interpreter ([`sim`]) turns it into minimum-jerk motion with seeded,
//! randomised durations and positions, rigid grasps and tremor, and records the events; the
//! truth ([`truth`]) is derived from those events by one function, [`truth::derive_units`].
//! A [`Demo`] then yields frames with a noise profile ([`noise`]) applied, which the writers
//! ([`mod@write`]) stream to canonical CSV, Motive CSV or MCAP. [`score`] compares a predicted
//! timeline with a truth file and times its grasps and releases. [`scenarios::EXTENDED`] are
//! the situations of real takes (in-hand motion, still holds, takes cut mid-hold, …) that the
//! standard set lacks.
//!
//! ```
//! let params = duet_synth::Params { scenario: "pan_cover".into(), ..Default::default() };
//! let demo = duet_synth::generate(&params).unwrap();
//! assert!(demo.truth().units.len() >= 4);
//! ```

pub mod demo;
pub mod error;
pub mod geometry;
pub mod noise;
pub mod random;
pub mod scenarios;
pub mod score;
pub mod script;
pub mod sim;
pub mod truth;
pub mod write;

pub use demo::{Demo, Frame, Frames, HAND_NAMES, HoldInfo, Params, generate};
pub use error::SynthError;
pub use noise::Noise;
pub use write::{Encoding, Format, Layout};
