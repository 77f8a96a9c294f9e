//! The MuJoCo engine behind the arm backends: [`MujocoWorld`] holds one `MjData` with both arms
//! and every object, and [`MujocoArm`] is one arm's [`ArmBackend`] in it.
//!
//! The runtime keeps one clock per arm and runs a parallel node's branches one after the other
//! (see [`crate::runtime`]), so commands do not arrive in time order. Each command therefore
//! comes with its arm's clock at its start ([`ArmBackend::follow_at`] and friends); the world
//! queues each arm's timed joint targets and gripper commands, and advances physics only up to
//! the earlier of the two arms' latest command ends: no command can start before that any more.
//! [`MujocoWorld::finish`] runs to the end of the plan and lets the scene settle.
//!
//! Control, every 2 ms step: each joint's servo gets the motion's position and velocity at that
//! instant (`ctrl = q + kv/kp · q̇`, so the servo's force is `kp·(q_ref − q) + kv·(q̇_ref − q̇)`);
//! between motions the arm holds its last target. Each finger is a PD controller on a target
//! that moves at the gripper's speed, its force limited to the grasp's `force_n` while grasping
//! (the target is closed past the object, so the fingers squeeze with that force) and to the
//! hand's 70 N while opening. Deterministic: the same commands give the same steps.
//!
//! Every step's contacts are checked against the rules of a replica ([`Rule`]).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use mujoco_rs::prelude::*;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

use super::super::backend::{ArmBackend, BackendError};
use super::super::panda::Joints;
use super::super::pose::Pose;
use super::super::trajectory::JointMotion;
use super::super::{Arm, Limits};
use super::mjcf::{self, FINGER_STROKE_M, JOINT_KP, JOINT_KV, Owner, Scene, TIMESTEP_S};
use super::rules::{PhysicsOutcome, Rule, TABLE_PENETRATION_M, Violation};

/// How long the scene settles after the plan's last command (s).
pub const SETTLE_S: f64 = 1.0;

/// Finger servo: stiffness (N/m) and damping (N·s/m).
const FINGER_KP: f64 = 5000.0;
const FINGER_KV: f64 = 20.0;

/// An object counts as out of the fingers after this long without both pads on it (s): a
/// contact flickers for a step or two while the grip settles.
const SLIP_AFTER_S: f64 = 0.05;

/// One arm's timed commands.
#[derive(Debug, Clone)]
struct ArmQueue {
    /// Motions by start time (s), in arrival order (which is time order for one arm).
    motions: Vec<(f64, JointMotion)>,
    /// The first motion that may still be running.
    current: usize,
    /// Where the arm stands before its first motion.
    start: Joints,
    /// Gripper commands by start time: (start, from width, to width, speed, force limit,
    /// closing). The first is the initial state.
    gripper: Vec<GripperCommand>,
    /// The end of the latest command (s).
    until_s: f64,
    /// The width the runtime believes the gripper is at (m).
    width_m: f64,
}

#[derive(Debug, Clone, Copy)]
struct GripperCommand {
    start_s: f64,
    from_m: f64,
    to_m: f64,
    speed_mps: f64,
    force_n: f64,
    closing: bool,
}

impl ArmQueue {
    /// Queues `command`, after which the runtime believes the gripper is at `width_m`: the
    /// command lasts as long as the fingers take from its start width to that one.
    fn push_gripper(&mut self, command: GripperCommand, width_m: f64) {
        let duration = if command.speed_mps > 0.0 {
            (command.from_m - width_m).abs() / command.speed_mps
        } else {
            0.0
        };
        self.until_s = self.until_s.max(command.start_s + duration);
        self.width_m = width_m;
        self.gripper.push(command);
    }
}

impl GripperCommand {
    /// The finger target (one finger's opening, m) at `t`.
    fn finger_target(&self, t: f64) -> f64 {
        let travel = (self.to_m - self.from_m).abs();
        let moved = if self.speed_mps > 0.0 {
            (self.speed_mps * (t - self.start_s).max(0.0)).min(travel)
        } else {
            travel
        };
        let width = if self.to_m >= self.from_m {
            self.from_m + moved
        } else {
            self.from_m - moved
        };
        (width / 2.0).clamp(0.0, FINGER_STROKE_M)
    }
}

impl ArmQueue {
    /// The joint reference (position, velocity) at `t`.
    fn reference(&mut self, t: f64) -> (Joints, Joints) {
        while self.current + 1 < self.motions.len() && self.motions[self.current + 1].0 <= t {
            self.current += 1;
        }
        let Some((start, motion)) = self.motions.get(self.current) else {
            return (self.start, [0.0; 7]);
        };
        if t < *start {
            // Before this arm's first motion (or between motions, the previous one's end).
            return match self
                .current
                .checked_sub(1)
                .and_then(|i| self.motions.get(i))
            {
                Some((_, previous)) => (previous.last(), [0.0; 7]),
                None => (self.start, [0.0; 7]),
            };
        }
        let local = t - start;
        if local >= motion.duration_s() {
            return (motion.last(), [0.0; 7]);
        }
        let h = 1e-4;
        let (before, after) = (motion.at(local - h), motion.at(local + h));
        let mut velocity = [0.0; 7];
        for j in 0..7 {
            velocity[j] = (after[j] - before[j]) / (2.0 * h);
        }
        (motion.at(local), velocity)
    }

    /// The gripper command in force at `t`.
    fn gripper_at(&self, t: f64) -> GripperCommand {
        let mut current = self.gripper[0];
        for command in &self.gripper {
            if command.start_s <= t {
                current = *command;
            }
        }
        current
    }
}

/// Indices of one arm in the model.
#[derive(Debug, Clone, Copy)]
struct ArmIds {
    qpos: [usize; 7],
    dof: [usize; 7],
    act: [usize; 7],
    finger_qpos: [usize; 2],
    finger_dof: [usize; 2],
    finger_act: [usize; 2],
}

/// A rule broken by one pair, as it accumulates.
#[derive(Debug, Clone)]
struct Episode {
    arm: Option<Arm>,
    what: String,
    object: Option<String>,
    first_s: f64,
    last_s: f64,
    depth_m: f64,
}

/// A rule broken in this step: the rule, the arm, what, the object's index, the depth.
type Found = (Rule, Option<Arm>, String, Option<usize>, f64);

/// Both arms and the scene in one MuJoCo simulation.
pub struct MujocoWorld {
    data: MjData<Box<MjModel>>,
    arms: [ArmIds; 2],
    queues: [ArmQueue; 2],
    /// The owner of every geom, by geom id.
    owners: Vec<Option<Owner>>,
    names: Vec<String>,
    object_body: Vec<usize>,
    steps: u64,
    /// Per object: the arm whose two pads hold it, and since when they last both touched it.
    held: Vec<Option<(Arm, f64)>>,
    episodes: BTreeMap<(Rule, String), Episode>,
    estimated: usize,
}

impl std::fmt::Debug for MujocoWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MujocoWorld")
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// A world shared by the two arms' backends.
pub type SharedWorld = Arc<Mutex<MujocoWorld>>;

impl MujocoWorld {
    /// Builds the model of `scene` with both arms at `scene.robots.start`, the grippers open.
    /// Fails with MuJoCo's message when the model does not compile.
    pub fn new(scene: &Scene) -> Result<MujocoWorld, String> {
        let model = mjcf::scene_xml(scene);
        let compiled = MjModel::from_xml_string(&model.xml)
            .map_err(|error| format!("MuJoCo rejected the generated model: {error}"))?;
        let compiled = Box::new(compiled);
        let joint = |name: &str| -> Result<usize, String> {
            compiled
                .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| format!("the generated model has no joint '{name}'"))
        };
        let actuator = |name: &str| -> Result<usize, String> {
            compiled
                .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, name)
                .ok_or_else(|| format!("the generated model has no actuator '{name}'"))
        };
        let qposadr = compiled.jnt_qposadr();
        let dofadr = compiled.jnt_dofadr();
        let mut arms = Vec::with_capacity(2);
        for arm in Arm::BOTH {
            let mut ids = ArmIds {
                qpos: [0; 7],
                dof: [0; 7],
                act: [0; 7],
                finger_qpos: [0; 2],
                finger_dof: [0; 2],
                finger_act: [0; 2],
            };
            for j in 0..7 {
                let id = joint(&mjcf::joint_name(arm, j))?;
                ids.qpos[j] = qposadr[id] as usize;
                ids.dof[j] = dofadr[id] as usize;
                ids.act[j] = actuator(&mjcf::joint_name(arm, j))?;
            }
            for f in 0..2 {
                let id = joint(&mjcf::finger_joint_name(arm, f))?;
                ids.finger_qpos[f] = qposadr[id] as usize;
                ids.finger_dof[f] = dofadr[id] as usize;
                ids.finger_act[f] = actuator(&mjcf::finger_joint_name(arm, f))?;
            }
            arms.push(ids);
        }
        let arms = [arms[0], arms[1]];
        let ngeom = compiled.ffi().ngeom.max(0) as usize;
        let mut owners = vec![None; ngeom];
        for (name, owner) in &model.geoms {
            if let Some(id) = compiled.name_to_id(MjtObjBase::mjOBJ_GEOM, name)
                && let Some(slot) = owners.get_mut(id)
            {
                *slot = Some(*owner);
            }
        }
        let mut object_body = Vec::with_capacity(scene.objects.len());
        for k in 0..scene.objects.len() {
            let name = mjcf::object_body_name(k);
            object_body.push(
                compiled
                    .name_to_id(MjtObjBase::mjOBJ_BODY, &name)
                    .ok_or_else(|| format!("the generated model has no body '{name}'"))?,
            );
        }
        let mut data = MjData::try_new(compiled)
            .map_err(|error| format!("MuJoCo could not allocate its data: {error}"))?;
        let open = Limits::PANDA.gripper_width;
        for arm in Arm::BOTH {
            let ids = arms[arm.index()];
            let start = scene.robots.start[arm.index()];
            let qpos = data.qpos_mut();
            for j in 0..7 {
                qpos[ids.qpos[j]] = start[j];
            }
            for f in 0..2 {
                qpos[ids.finger_qpos[f]] = open / 2.0;
            }
        }
        data.forward();
        let queue = |arm: Arm| ArmQueue {
            motions: Vec::new(),
            current: 0,
            start: scene.robots.start[arm.index()],
            gripper: vec![GripperCommand {
                start_s: 0.0,
                from_m: open,
                to_m: open,
                speed_mps: 0.0,
                force_n: Limits::PANDA.gripper_force,
                closing: false,
            }],
            until_s: 0.0,
            width_m: open,
        };
        Ok(MujocoWorld {
            data,
            arms,
            queues: [queue(Arm::X), queue(Arm::Y)],
            owners,
            names: scene
                .objects
                .iter()
                .map(|(name, ..)| name.clone())
                .collect(),
            object_body,
            steps: 0,
            held: vec![None; scene.objects.len()],
            episodes: BTreeMap::new(),
            estimated: scene
                .objects
                .iter()
                .filter(|(_, _, shape)| shape.estimated)
                .count(),
        })
    }

    /// The world shared by two backends: `(world, [arm_x, arm_y])`.
    pub fn shared(scene: &Scene) -> Result<(SharedWorld, [Box<dyn ArmBackend>; 2]), String> {
        let world = Arc::new(Mutex::new(MujocoWorld::new(scene)?));
        let backends: [Box<dyn ArmBackend>; 2] = [
            Box::new(MujocoArm {
                world: Arc::clone(&world),
                arm: Arm::X,
            }),
            Box::new(MujocoArm {
                world: Arc::clone(&world),
                arm: Arm::Y,
            }),
        ];
        Ok((world, backends))
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * TIMESTEP_S
    }

    /// Advances physics to `t` (s), one step at a time.
    fn advance_to(&mut self, t: f64) {
        // Half a step of slack, so that rounding never skips or repeats a step.
        while (self.steps as f64 + 0.5) * TIMESTEP_S <= t {
            self.control();
            self.data.step();
            self.steps += 1;
            self.check_contacts();
        }
    }

    /// Advances physics as far as no command can reach back any more.
    fn catch_up(&mut self) {
        let safe = self.queues[0].until_s.min(self.queues[1].until_s);
        self.advance_to(safe);
    }

    /// Sets every actuator for the step starting now.
    fn control(&mut self) {
        let t = self.time_s();
        for arm in Arm::BOTH {
            let ids = self.arms[arm.index()];
            let (q, qd) = self.queues[arm.index()].reference(t);
            let command = self.queues[arm.index()].gripper_at(t);
            let target = command.finger_target(t);
            let fingers = {
                let qpos = self.data.qpos();
                let qvel = self.data.qvel();
                [0, 1].map(|f| (qpos[ids.finger_qpos[f]], qvel[ids.finger_dof[f]]))
            };
            let ctrl = self.data.ctrl_mut();
            for j in 0..7 {
                ctrl[ids.act[j]] = q[j] + JOINT_KV[j] / JOINT_KP[j] * qd[j];
            }
            for f in 0..2 {
                let (position, velocity) = fingers[f];
                let force = FINGER_KP * (target - position) - FINGER_KV * velocity;
                ctrl[ids.finger_act[f]] = force.clamp(-command.force_n, command.force_n);
            }
        }
    }

    /// Records the rules this step's contacts break, and which objects the fingers hold.
    fn check_contacts(&mut self) {
        let t = self.time_s();
        let mut pads: Vec<[[bool; 2]; 2]> = vec![[[false; 2]; 2]; self.names.len()];
        let mut found: Vec<Found> = Vec::new();
        for contact in self.data.contact() {
            let owner = |g: i32| {
                usize::try_from(g)
                    .ok()
                    .and_then(|g| self.owners.get(g).copied().flatten())
            };
            let (Some(a), Some(b)) = (owner(contact.geom[0]), owner(contact.geom[1])) else {
                continue;
            };
            let depth = (-contact.dist).max(0.0);
            for (x, y) in [(a, b), (b, a)] {
                match (x, y) {
                    (Owner::Table, other) if depth > TABLE_PENETRATION_M => {
                        found.push((
                            Rule::TablePenetration,
                            arm_of(other),
                            format!("{} in the table", self.describe(other)),
                            object_of(other),
                            depth,
                        ));
                    }
                    (Owner::Object(k), Owner::Finger(arm, f)) => {
                        if let Some(slot) = pads.get_mut(k) {
                            slot[arm.index()][f] = true;
                        }
                    }
                    (Owner::Object(k), Owner::Link(arm, _)) => {
                        found.push((
                            Rule::LinkTouchesObject,
                            Some(arm),
                            format!("{} on {}", self.describe(y), self.describe(x)),
                            Some(k),
                            depth,
                        ));
                    }
                    _ => {}
                }
            }
            if let (Some(first), Some(second)) = (arm_of(a), arm_of(b))
                && first != second
            {
                let (x, y) = if first == Arm::X { (a, b) } else { (b, a) };
                found.push((
                    Rule::ArmsTouch,
                    Some(Arm::X),
                    format!("{} and {}", self.describe(x), self.describe(y)),
                    None,
                    depth,
                ));
            }
        }
        for (k, touching) in pads.iter().enumerate() {
            let holding = Arm::BOTH
                .into_iter()
                .find(|arm| touching[arm.index()][0] && touching[arm.index()][1]);
            match (self.held[k], holding) {
                (_, Some(arm)) => self.held[k] = Some((arm, t)),
                (Some((arm, since)), None) if t - since > SLIP_AFTER_S => {
                    self.held[k] = None;
                    // Out of the fingers while the gripper is still closed: a slip.
                    let command = self.queues[arm.index()].gripper_at(t);
                    if command.closing {
                        found.push((
                            Rule::Slip,
                            Some(arm),
                            format!("{:?} out of {}'s fingers", self.names[k], arm.as_str()),
                            Some(k),
                            0.0,
                        ));
                    }
                }
                _ => {}
            }
        }
        for (rule, arm, what, object, depth) in found {
            let object = object.and_then(|k| self.names.get(k).cloned());
            self.episodes
                .entry((rule, what.clone()))
                .and_modify(|episode| {
                    episode.last_s = t;
                    episode.depth_m = episode.depth_m.max(depth);
                })
                .or_insert(Episode {
                    arm,
                    what,
                    object,
                    first_s: t,
                    last_s: t,
                    depth_m: depth,
                });
        }
    }

    fn describe(&self, owner: Owner) -> String {
        match owner {
            Owner::Table => "the table".to_owned(),
            Owner::Link(arm, 8) => format!("{} hand", arm.as_str()),
            Owner::Link(arm, 0) => format!("{} base", arm.as_str()),
            Owner::Link(arm, i) => format!("{} link {i}", arm.as_str()),
            Owner::Finger(arm, f) => format!("{} finger {}", arm.as_str(), f + 1),
            Owner::Object(k) => self
                .names
                .get(k)
                .map_or_else(|| format!("object {k}"), |name| format!("{name:?}")),
        }
    }

    /// Runs physics to `end_s` (the plan's end) plus [`SETTLE_S`] and returns what it left.
    pub fn finish(&mut self, end_s: f64) -> PhysicsOutcome {
        self.advance_to(end_s.max(self.time_s()) + SETTLE_S);
        let mut objects = BTreeMap::new();
        for (k, name) in self.names.iter().enumerate() {
            let body = self.object_body[k];
            let (Some(p), Some(q)) = (self.data.xpos().get(body), self.data.xquat().get(body))
            else {
                continue;
            };
            let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
            objects.insert(
                name.clone(),
                Pose::from_parts(Translation3::new(p[0], p[1], p[2]), rotation),
            );
        }
        let mut violations: Vec<Violation> = self
            .episodes
            .iter()
            .map(|((rule, _), episode)| Violation {
                rule: *rule,
                arm: episode.arm,
                what: episode.what.clone(),
                object: episode.object.clone(),
                first_s: episode.first_s,
                last_s: episode.last_s,
                depth_m: episode.depth_m,
            })
            .collect();
        violations.sort_by(|a, b| {
            a.first_s
                .total_cmp(&b.first_s)
                .then(a.rule.cmp(&b.rule))
                .then(a.what.cmp(&b.what))
        });
        PhysicsOutcome {
            objects,
            violations,
            simulated_s: self.time_s(),
            steps: self.steps,
            estimated_shapes: self.estimated,
        }
    }

    /// An arm's measured joint angles and TCP (for tests).
    pub fn tcp_site(&self, arm: Arm) -> Option<[f64; 3]> {
        let id = self
            .data
            .model()
            .name_to_id(MjtObjBase::mjOBJ_SITE, &mjcf::tcp_site_name(arm))?;
        self.data.site_xpos().get(id).copied()
    }

    /// Sets an arm's joints (no dynamics) and recomputes the kinematics, for tests of the
    /// model against the runtime's forward kinematics.
    pub fn pose_arm(&mut self, arm: Arm, q: &Joints) {
        let ids = self.arms[arm.index()];
        let qpos = self.data.qpos_mut();
        for j in 0..7 {
            qpos[ids.qpos[j]] = q[j];
        }
        self.data.forward();
    }

    fn queue(&mut self, arm: Arm) -> &mut ArmQueue {
        &mut self.queues[arm.index()]
    }
}

fn arm_of(owner: Owner) -> Option<Arm> {
    match owner {
        Owner::Link(arm, _) | Owner::Finger(arm, _) => Some(arm),
        Owner::Table | Owner::Object(_) => None,
    }
}

fn object_of(owner: Owner) -> Option<usize> {
    match owner {
        Owner::Object(k) => Some(k),
        Owner::Table | Owner::Link(..) | Owner::Finger(..) => None,
    }
}

/// One arm of a [`MujocoWorld`].
#[derive(Debug)]
pub struct MujocoArm {
    world: SharedWorld,
    arm: Arm,
}

impl MujocoArm {
    fn with<T>(&self, body: impl FnOnce(&mut MujocoWorld, Arm) -> T) -> Result<T, BackendError> {
        let mut world = self
            .world
            .lock()
            .map_err(|_| BackendError("the MuJoCo world's lock is poisoned".into()))?;
        Ok(body(&mut world, self.arm))
    }
}

impl ArmBackend for MujocoArm {
    fn joints(&mut self) -> Result<Joints, BackendError> {
        self.with(|world, arm| {
            let queue = world.queue(arm);
            queue
                .motions
                .last()
                .map_or(queue.start, |(_, motion)| motion.last())
        })
    }

    fn follow(&mut self, motion: &JointMotion) -> Result<(), BackendError> {
        let start = self.with(|world, arm| world.queue(arm).until_s)?;
        self.follow_at(start, motion)
    }

    fn grasp(&mut self, width_m: f64, speed_mps: f64, force_n: f64) -> Result<bool, BackendError> {
        let start = self.with(|world, arm| world.queue(arm).until_s)?;
        self.grasp_at(start, width_m, speed_mps, force_n)
    }

    fn open(&mut self, width_m: f64, speed_mps: f64) -> Result<(), BackendError> {
        let start = self.with(|world, arm| world.queue(arm).until_s)?;
        self.open_at(start, width_m, speed_mps)
    }

    fn stop(&mut self) -> Result<(), BackendError> {
        // Every command the runtime sent was checked and is executed; after a stop it sends
        // none, so the arms hold their last targets.
        Ok(())
    }

    fn follow_at(&mut self, start_s: f64, motion: &JointMotion) -> Result<(), BackendError> {
        self.with(|world, arm| {
            let queue = world.queue(arm);
            queue.motions.push((start_s, motion.clone()));
            queue.until_s = queue.until_s.max(start_s + motion.duration_s());
            world.catch_up();
        })
    }

    fn grasp_at(
        &mut self,
        start_s: f64,
        width_m: f64,
        speed_mps: f64,
        force_n: f64,
    ) -> Result<bool, BackendError> {
        self.with(|world, arm| {
            let queue = world.queue(arm);
            let from = queue.width_m;
            // Close past the object (to nothing): the fingers stop on it and squeeze with
            // `force_n`, as the Franka Hand's grasp does.
            queue.push_gripper(
                GripperCommand {
                    start_s,
                    from_m: from,
                    to_m: 0.0,
                    speed_mps,
                    force_n: force_n.clamp(0.0, Limits::PANDA.gripper_force),
                    closing: true,
                },
                width_m,
            );
            world.catch_up();
            // Whether the fingers hold it is physics' to tell later: the grasp was commanded.
            true
        })
    }

    fn open_at(&mut self, start_s: f64, width_m: f64, speed_mps: f64) -> Result<(), BackendError> {
        self.with(|world, arm| {
            let queue = world.queue(arm);
            let from = queue.width_m;
            // The fingers open from wherever they closed to (the physical width is not known
            // until physics gets there): from the object's width, the runtime's belief.
            queue.push_gripper(
                GripperCommand {
                    start_s,
                    from_m: from,
                    to_m: width_m,
                    speed_mps,
                    force_n: Limits::PANDA.gripper_force,
                    closing: false,
                },
                width_m,
            );
            world.catch_up();
        })
    }
}
