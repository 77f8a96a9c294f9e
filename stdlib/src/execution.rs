//! The execution semantics of a plan on the runtime: one module that `duet simulate`'s
//! interpreter (`duet_backends::simulate`) and every generated Rust plan (which depends on this
//! crate) both call, so that the two cannot drift apart.
//!
//! A plan's control nodes are the caller's (the interpreter walks the plan IR, a generated plan
//! is Rust control flow); what they share is here:
//!
//! - [`Cx::leaf`] runs one catalog node: outside a parallel node it first brings both arms'
//!   clocks together (a sequence is sequential in time too), it keeps unities (objects moved
//!   as one, like a tray with what stands on it) together, and it remembers why a node failed;
//! - a `Parallel` node's branches run one after the other, each on its own arm's clock
//!   ([`Cx::parallel_begin`], [`Cx::parallel_step`], [`Cx::parallel_end`]): BehaviorTree.CPP's
//!   order of ticks for nodes that finish in one tick, with `failure_count` 1;
//! - `RetryUntilSuccessful` ([`Cx::retry_begin`], [`Cx::retry_failed`]): a bounded retry makes
//!   its attempts; one without limit stops as soon as an attempt leaves the world exactly as the
//!   one before it did (the simulated world is kinematic and deterministic, so no later attempt
//!   could differ) and after [`MAX_UNBOUNDED_ATTEMPTS`] in any case, with the cause;
//! - `Timeout` ([`Cx::timeout_begin`], [`Cx::timeout_end`]) against the robot clock: the child
//!   runs to its end (a motion is never cut half-way) and the node fails when the child took
//!   longer than allowed on any arm's clock;
//! - [`Cx::finish`] and [`report`]: what a run leaves, as one text that both print.
//!
//! A safety stop is an `Err` and ends the run at once: every later node would be refused.

use std::fmt::Write as _;

use crate::runtime::{
    Arm, Config, Object, Pose, Robots, Runtime, SafetyStop, Status, Summary, pose_text,
};

/// What a node returns: its status, or the safety stop that ended the run.
pub type Tick = Result<Status, SafetyStop>;

/// The most attempts a `RetryUntilSuccessful` without limit makes before it gives up.
pub const MAX_UNBOUNDED_ATTEMPTS: u32 = 100;

/// The scene a plan runs in: the robots, the objects (in a fixed order) and the unities.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Where the two arms stand and how they start.
    pub robots: Robots,
    /// Every object with its name.
    pub objects: Vec<(String, Object)>,
    /// Objects moved as one: the unity's name (its members joined by `+`) and its members,
    /// the first of which gives the unity's pose.
    pub unities: Vec<(String, Vec<String>)>,
}

/// Why a run failed: the node whose failure reached the root, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cause {
    /// The node: a leaf's name, or the control node that gave up.
    pub node: String,
    /// The subtree it is in.
    pub tree: String,
    /// Why, in a few words.
    pub why: String,
}

/// What a run leaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The main tree's status, or the safety stop that ended the run.
    pub result: Tick,
    /// Why it failed, when it did.
    pub cause: Option<Cause>,
    /// The runtime's summary: final object poses, clocks, the log.
    pub summary: Summary,
}

#[derive(Debug, Clone)]
struct Unity {
    name: String,
    members: Vec<String>,
    /// Each member's pose in the unity's frame, as of the last time no arm held the unity.
    offsets: Vec<Pose>,
}

/// The state of a retry loop.
#[derive(Debug, Clone)]
pub struct RetryGuard {
    attempts: Option<u32>,
    tries: u32,
    last: Snapshot,
}

/// Everything a node can change in the simulated world, except the clocks.
#[derive(Debug, Clone, PartialEq)]
struct Snapshot {
    joints: [[f64; 7]; 2],
    holding: [Option<String>; 2],
    widths: [f64; 2],
    objects: Vec<Pose>,
    blackboard: Vec<(String, Pose)>,
}

impl Snapshot {
    /// The same world up to rounding (1e-9 m, rad).
    fn same(&self, other: &Snapshot) -> bool {
        const EPS: f64 = 1e-9;
        let close = |a: &Pose, b: &Pose| {
            (a.translation.vector - b.translation.vector).norm() <= EPS
                && a.rotation.angle_to(&b.rotation) <= EPS
        };
        self.holding == other.holding
            && (0..2).all(|arm| {
                (self.widths[arm] - other.widths[arm]).abs() <= EPS
                    && (0..7).all(|j| (self.joints[arm][j] - other.joints[arm][j]).abs() <= EPS)
            })
            && self.objects.len() == other.objects.len()
            && self
                .objects
                .iter()
                .zip(&other.objects)
                .all(|(a, b)| close(a, b))
            && self.blackboard.len() == other.blackboard.len()
            && self
                .blackboard
                .iter()
                .zip(&other.blackboard)
                .all(|((ka, a), (kb, b))| ka == kb && close(a, b))
    }
}

/// The execution context of one run: the runtime and the bookkeeping around its nodes.
pub struct Cx {
    /// The runtime that executes the nodes.
    pub rt: Runtime,
    unities: Vec<Unity>,
    parallel_depth: usize,
    trees: Vec<String>,
    cause: Option<Cause>,
}

impl Cx {
    /// A run on two simulated arms (a dry run unless `config` says otherwise).
    pub fn simulated(world: &World, config: Config) -> Cx {
        Cx::new(Runtime::simulated(world.robots, config), world)
    }

    /// A run on `rt`, with the world's objects and unities added to it.
    pub fn new(mut rt: Runtime, world: &World) -> Cx {
        for (name, object) in &world.objects {
            rt.add_object(name.clone(), *object);
        }
        let mut unities = Vec::new();
        for (name, members) in &world.unities {
            let Some(first) = members.first().and_then(|m| rt.objects().get(m)).copied() else {
                continue;
            };
            let known = members
                .iter()
                .all(|m| rt.objects().get(m).is_some_and(|o| o.orientation_known));
            rt.add_object(
                name.clone(),
                Object {
                    orientation_known: known,
                    ..first
                },
            );
            rt.add_group(name.clone(), members.clone());
            unities.push(Unity {
                name: name.clone(),
                members: members.clone(),
                offsets: Vec::new(),
            });
        }
        let mut cx = Cx {
            rt,
            unities,
            parallel_depth: 0,
            trees: Vec::new(),
            cause: None,
        };
        cx.refresh_unities();
        cx
    }

    /// Enters a subtree (for the causes of failures).
    pub fn enter(&mut self, tree: &str) {
        self.trees.push(tree.to_owned());
    }

    /// Leaves the subtree entered last.
    pub fn leave(&mut self) {
        self.trees.pop();
    }

    /// Runs one catalog node through `node`, which calls the runtime.
    pub fn leaf<F>(&mut self, node: F) -> Tick
    where
        F: FnOnce(&mut Runtime) -> Tick,
    {
        if self.parallel_depth == 0 {
            self.rt.sync();
        }
        let before = self.rt.log().len();
        let result = node(&mut self.rt);
        self.refresh_unities();
        if result == Ok(Status::Failure) {
            let (node, why) = match self.rt.log().get(before..).and_then(|new| new.last()) {
                Some(entry) => (entry.node.clone(), format!("{}: {}", entry.id, entry.note)),
                None => ("(leaf)".to_owned(), "failed".to_owned()),
            };
            self.fail(node, why);
        }
        result
    }

    /// Starts a parallel node: both arms start together.
    pub fn parallel_begin(&mut self) {
        self.rt.sync();
        self.parallel_depth += 1;
    }

    /// Counts a finished branch of a parallel node of `children` branches that needs
    /// `success` of them (`failure_count` 1): `Some(status)` when the node is decided.
    /// `counts` is (successes, failures) so far.
    pub fn parallel_step(
        &mut self,
        counts: &mut (usize, usize),
        branch: Status,
        success: usize,
        children: usize,
    ) -> Option<Status> {
        match branch {
            Status::Success => counts.0 += 1,
            Status::Failure => counts.1 += 1,
        }
        if counts.0 >= success {
            Some(Status::Success)
        } else if counts.1 >= 1 || children.saturating_sub(counts.1) < success {
            Some(Status::Failure)
        } else {
            None
        }
    }

    /// Ends a parallel node: both arms' clocks move to the later one.
    pub fn parallel_end(&mut self) {
        self.parallel_depth = self.parallel_depth.saturating_sub(1);
        self.rt.sync();
    }

    /// Starts a `RetryUntilSuccessful` of `attempts` tries (`None`: without limit).
    pub fn retry_begin(&self, attempts: Option<u32>) -> RetryGuard {
        RetryGuard {
            attempts,
            tries: 0,
            last: self.snapshot(),
        }
    }

    /// After a failed attempt: true when the retry gives up (and fails).
    pub fn retry_failed(&mut self, guard: &mut RetryGuard) -> bool {
        guard.tries = guard.tries.saturating_add(1);
        if let Some(attempts) = guard.attempts {
            return guard.tries >= attempts;
        }
        let now = self.snapshot();
        let last = self.last_failure();
        if now.same(&guard.last) {
            self.fail(
                "RetryUntilSuccessful".into(),
                format!(
                    "without limit, it cannot progress: attempt {} left the world as it was before it, and the simulated world is deterministic, so no later attempt can succeed (last failure: {last})",
                    guard.tries
                ),
            );
            return true;
        }
        if guard.tries >= MAX_UNBOUNDED_ATTEMPTS {
            self.fail(
                "RetryUntilSuccessful".into(),
                format!(
                    "without limit, it gave up after {MAX_UNBOUNDED_ATTEMPTS} attempts (last failure: {last})"
                ),
            );
            return true;
        }
        guard.last = now;
        false
    }

    /// Starts a `Timeout`: the arms' clocks now.
    pub fn timeout_begin(&self) -> [f64; 2] {
        [self.rt.arm_time_s(Arm::X), self.rt.arm_time_s(Arm::Y)]
    }

    /// Ends a `Timeout` of `msec` whose child ended with `status`: a failure when the child took
    /// longer on any arm's clock.
    pub fn timeout_end(&mut self, start: [f64; 2], msec: u64, status: Status) -> Status {
        let took = Arm::BOTH
            .iter()
            .map(|&arm| self.rt.arm_time_s(arm) - start[arm.index()])
            .fold(0.0, f64::max);
        let allowed = msec as f64 / 1000.0;
        if status == Status::Success && took > allowed {
            self.fail(
                "Timeout".into(),
                format!("its child took {took:.3} s of robot time, more than {msec} ms"),
            );
            return Status::Failure;
        }
        status
    }

    /// Ends the run with the main tree's `result`.
    pub fn finish(self, result: Tick) -> Run {
        let cause = if result == Ok(Status::Failure) {
            self.cause
        } else {
            None
        };
        Run {
            result,
            cause,
            summary: self.rt.summary(),
        }
    }

    fn fail(&mut self, node: String, why: String) {
        self.cause = Some(Cause {
            node,
            tree: self.trees.last().cloned().unwrap_or_default(),
            why,
        });
    }

    fn last_failure(&self) -> String {
        self.cause.as_ref().map_or_else(
            || "none".to_owned(),
            |cause| format!("'{}': {}", cause.node.escape_debug(), cause.why),
        )
    }

    fn snapshot(&self) -> Snapshot {
        let rt = &self.rt;
        Snapshot {
            joints: [rt.joints(Arm::X), rt.joints(Arm::Y)],
            holding: [
                rt.holding(Arm::X).map(str::to_owned),
                rt.holding(Arm::Y).map(str::to_owned),
            ],
            widths: [rt.gripper_width(Arm::X), rt.gripper_width(Arm::Y)],
            objects: rt.objects().values().map(|object| object.pose).collect(),
            blackboard: rt
                .blackboard()
                .iter()
                .map(|(key, pose)| (key.clone(), *pose))
                .collect(),
        }
    }

    /// Keeps each unity together: while an arm holds it, its members follow it; otherwise it
    /// is where its first member is, and the members' offsets are taken anew.
    fn refresh_unities(&mut self) {
        let rt = &mut self.rt;
        for unity in &mut self.unities {
            let held = Arm::BOTH
                .iter()
                .any(|&arm| rt.holding(arm) == Some(unity.name.as_str()));
            let Some(whole) = rt.objects().get(&unity.name).copied() else {
                continue;
            };
            if held {
                for (member, offset) in unity.members.iter().zip(&unity.offsets) {
                    if let Some(object) = rt.objects().get(member).copied() {
                        let pose = whole.pose * offset;
                        rt.add_object(member.clone(), Object { pose, ..object });
                    }
                }
            } else if let Some(first) = unity.members.first().and_then(|m| rt.objects().get(m)) {
                let pose = first.pose;
                unity.offsets = unity
                    .members
                    .iter()
                    .map(|m| {
                        rt.objects()
                            .get(m)
                            .map_or_else(Pose::identity, |o| pose.inverse() * o.pose)
                    })
                    .collect();
                rt.add_object(unity.name.clone(), Object { pose, ..whole });
            }
        }
    }
}

/// The text both the interpreter and a generated plan print for a run: the outcome, the
/// cause of a failure or the safety stop, the clocks, and every object's final pose.
pub fn report(run: &Run) -> String {
    let mut text = String::new();
    let summary = &run.summary;
    let outcome = match &run.result {
        Ok(Status::Success) => "success",
        Ok(Status::Failure) => "failure",
        Err(_) => "safety stop",
    };
    let _ = writeln!(text, "outcome: {outcome}");
    if let Some(cause) = &run.cause {
        let _ = writeln!(
            text,
            "failed: node '{}' in subtree '{}': {}",
            cause.node.escape_debug(),
            cause.tree.escape_debug(),
            one_line(&cause.why)
        );
    }
    if let Err(stop) = &run.result {
        let _ = writeln!(text, "{}", one_line(&stop.to_string()));
    }
    let _ = writeln!(
        text,
        "robot time: {:.3} s (arm_x {:.3} s, arm_y {:.3} s)",
        summary.robot_time_s, summary.arm_time_s[0], summary.arm_time_s[1]
    );
    match summary.closest_arms_m {
        Some(distance) => {
            let _ = writeln!(text, "closest the arms came: {distance:.4} m");
        }
        None => {
            let _ = writeln!(text, "closest the arms came: (nothing moved)");
        }
    }
    let _ = writeln!(text, "nodes run: {}", summary.log.len());
    let _ = writeln!(text, "final poses (x;y;z;qx;qy;qz;qw):");
    for (name, pose) in &summary.objects {
        let _ = writeln!(text, "  {:?} {}", name, pose_text(pose));
    }
    text
}

/// `text` with every control character a space, so that it stays on its line.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}
