//! Physics for the runtime: the scene of a run as a MuJoCo model, and (feature `mujoco`) the
//! engine that executes both arms' commands in it.
//!
//! ```text
//!  World + grasps of a kinematic run ──shapes──▶ Scene ──mjcf::scene_xml──▶ MJCF text
//!                                                  │
//!                                                  └──engine::MujocoWorld (feature mujoco)──▶ two MujocoArm backends
//! ```
//!
//! - [`mjcf`]: the [`Scene`] (two Pandas, the table, every object as a free body with a
//!   [`Shape`]), the shapes estimated where the world knows none, and the MJCF text of a scene:
//!   the Pandas written from the runtime's own DH table, so the model's kinematics and the
//!   runtime's agree (a test checks the TCP to 1e-6 m). No external assets. It needs no MuJoCo,
//!   so it is built and tested everywhere.
//! - [`rules`]: what a physics run leaves (final poses, the rules its contacts broke).
//! - `engine` (feature `mujoco`): [`MujocoWorld`](engine::MujocoWorld), one `MjData` holding
//!   both arms, and [`MujocoArm`](engine::MujocoArm), the [`ArmBackend`](super::ArmBackend) of
//!   one arm in it.
//!
//! **Invariant:** grasps hold by friction alone: the fingers squeeze with the plan's force and
//! nothing else keeps an object in a hand (no weld, no attachment, no teleport).

pub mod mjcf;
pub mod rules;

#[cfg(feature = "mujoco")]
pub mod engine;

pub use mjcf::{
    Scene, Shape, Solid, estimate_shapes, given_box, scene_xml, shapes_of, table_height, table_of,
};
pub use rules::{PhysicsOutcome, Rule, Violation};
