//! From a script to motion: the interpreter that runs both hands' action lists, and the world
//! model that gives every body's pose at any time.
//!
//! # Motion model
//!
//! Each body (the two hands, then the objects) has a timeline of segments. A segment is a
//! motion that starts at a time and lasts until the next segment starts:
//!
//! - `Still`: a fixed pose (objects at rest; a hand waiting).
//! - `Move`: minimum-jerk interpolation between two poses (`10s³ − 15s⁴ + 6s⁵` in time,
//!   linear in position, shortest rotation in orientation), with an optional vertical arc
//!   `4 h s (1 − s)` for transports.
//! - `Attached`: the pose of another body times a constant offset. A held object is the
//!   *driver* of its hand(s): the hand is attached to the object with the grasp offset it had
//!   at the grasp, so `object = hand × offset` holds exactly at every instant of the hold. A
//!   placed object is attached to the object it stands on, with a constant resting offset.
//! - `Circle` and `Stroke`: stirring circles and wiping strokes around a pose, with an
//!   amplitude that ramps in and out over 0.3 s so that the motion starts and ends at rest.
//! - `Wander`: in-hand motion. For a while the hand is the driver (its wrist still but for
//!   tremor) and the object is attached to it with an offset that wanders: in the hand's
//!   frame it shifts along one direction by `a·e(τ)·sin(ωτ)` (peak 1–2.5 cm) and turns about
//!   an axis of its own by `θ·e(τ)·sin(ωτ + φ)` (peak 8–20°), at 0.4–1.2 Hz, `e` a 0.4 s
//!   minimum-jerk ramp in and out. At the end the offset is the grasp's again and the object
//!   drives the hand as before.
//!
//! # Tremor
//!
//! Every hand carries physiological tremor: per axis a sum of three sinusoids of 1–3 Hz with
//! amplitudes of 0.25–0.5 mm each (peaks of 1–2 mm). It is scaled down to 25 % while the hand
//! holds an object that stands on a support (the support steadies the hand), with a 0.3 s
//! minimum-jerk ramp between levels so the displacement stays smooth. The displacement is
//! applied to the root of each chain of attached bodies (the mean of the hands holding it), so
//! a held object trembles with its hand and the grasp offset stays exact.

use std::collections::BTreeMap;

use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

use crate::SynthError;
use crate::geometry::{Pose, at, distance, interpolate, min_jerk, shifted};
use crate::random::Random;
use crate::script::{Act, Joint, LEFT, RIGHT, Script, Target};

/// Tremor level of a free hand, or one holding an object in the air.
pub const TREMOR_FREE: f64 = 1.0;
/// Tremor level of a hand holding an object that stands on a support.
pub const TREMOR_STEADIED: f64 = 0.25;
/// Duration of the ramp between tremor levels, seconds.
pub const TREMOR_RAMP_S: f64 = 0.3;
/// The dominant object interacts with the reference from when their centres come this close
/// (metres), or from the start of an interaction action (pour, stir, wipe, assemble),
/// whichever is first, until they part again or the dominant object is released.
pub const APPROACH_DISTANCE_M: f64 = 0.25;
/// Ramp of stirring and wiping amplitudes, seconds.
const PATTERN_RAMP_S: f64 = 0.3;
/// Ramp of the in-hand wander's amplitude, seconds.
pub const WANDER_RAMP_S: f64 = 0.4;
/// Peak shift of an object in the hand during in-hand motion, metres (the real takes wander
/// 0.7–3 cm within a second).
pub const WANDER_SHIFT_M: (f64, f64) = (0.01, 0.025);
/// Peak turn of an object in the hand during in-hand motion, degrees.
pub const WANDER_TURN_DEG: (f64, f64) = (8.0, 20.0);
/// Frequency of the in-hand wander, Hz.
pub const WANDER_FREQUENCY_HZ: (f64, f64) = (0.4, 1.2);
/// Distance from a hand resting beside an object (not holding it) to the object's centre,
/// metres: as far as a holding wrist is in the real takes.
pub const REST_BESIDE_M: (f64, f64) = (0.15, 0.20);
/// Height of the hand's frame above the table top when the hand lies on it, metres.
const HAND_ON_TABLE_M: f64 = 0.03;

/// A motion of one body over one segment.
#[derive(Debug, Clone)]
pub enum Motion {
    /// A fixed pose.
    Still(Pose),
    /// Minimum-jerk from `from` to `to`, ending at time `end`, with a vertical arc of height
    /// `arc` at mid-course.
    Move {
        /// Pose at the segment's start.
        from: Pose,
        /// Pose at `end` and after.
        to: Pose,
        /// Height of the vertical arc, metres.
        arc: f64,
        /// End of the motion, seconds.
        end: f64,
    },
    /// The pose of `parent` times `offset`.
    Attached {
        /// Body index of the parent.
        parent: usize,
        /// This body's pose in the parent's frame.
        offset: Pose,
    },
    /// Circles in the horizontal plane around `centre`.
    Circle {
        /// Pose at the centre of the circles.
        centre: Pose,
        /// Radius, metres.
        radius: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// End of the motion.
        end: f64,
    },
    /// The pose of `parent` times a wandering offset (in-hand motion; see the module
    /// documentation).
    Wander {
        /// Body index of the parent (the hand).
        parent: usize,
        /// This body's pose in the parent's frame when the wander is zero.
        offset: Pose,
        /// Peak shift, in the parent's frame, metres.
        shift: Vector3<f64>,
        /// Axis of the turn, in this body's frame.
        axis: Unit<Vector3<f64>>,
        /// Peak turn, radians.
        angle: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// Phase of the turn after the shift, radians.
        phase: f64,
        /// End of the motion.
        end: f64,
    },
    /// Back and forth along `direction` around `centre`.
    Stroke {
        /// Pose at the middle of the strokes.
        centre: Pose,
        /// Unit direction of the strokes (world frame).
        direction: Vector3<f64>,
        /// Half the stroke length, metres.
        amplitude: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// End of the motion.
        end: f64,
    },
}

/// One segment of a body's timeline.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Start time, seconds; the segment lasts until the next one starts.
    pub start: f64,
    /// What the body does.
    pub motion: Motion,
    /// Tremor level (hands only) at the end of the ramp.
    pub level: f64,
    /// Tremor level at the segment's start (the ramp goes from here to `level`).
    pub from_level: f64,
}

/// One hand's tremor: per axis, three sinusoids (amplitude m, frequency Hz, phase rad).
#[derive(Debug, Clone)]
pub struct Tremor {
    axes: [[(f64, f64, f64); 3]; 3],
}

impl Tremor {
    /// A random tremor: frequencies 1–3 Hz, amplitudes 0.25–0.5 mm per sinusoid.
    pub fn random(rng: &mut Random) -> Self {
        let mut axes = [[(0.0, 0.0, 0.0); 3]; 3];
        for axis in &mut axes {
            for wave in axis.iter_mut() {
                *wave = (
                    rng.uniform(0.25e-3, 0.5e-3),
                    rng.uniform(1.0, 3.0),
                    rng.uniform(0.0, std::f64::consts::TAU),
                );
            }
        }
        Tremor { axes }
    }

    /// The displacement at time `t`, metres.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let mut v = [0.0; 3];
        for (value, axis) in v.iter_mut().zip(&self.axes) {
            *value = axis
                .iter()
                .map(|(a, f, p)| a * (std::f64::consts::TAU * f * t + p).sin())
                .sum();
        }
        Vector3::new(v[0], v[1], v[2])
    }
}

/// Every body's timeline, and the hands' tremor.
#[derive(Debug, Clone)]
pub struct World {
    /// Timelines of the bodies: right hand, left hand, then the objects in script order.
    pub timelines: Vec<Vec<Segment>>,
    /// Tremor of the right and left hand.
    pub tremor: [Tremor; 2],
}

impl World {
    fn segment(&self, body: usize, t: f64) -> &Segment {
        let segments = &self.timelines[body];
        let index = segments.partition_point(|segment| segment.start <= t);
        &segments[index.saturating_sub(1)]
    }

    /// The pose of a body at `t` without tremor.
    pub fn pose(&self, body: usize, t: f64) -> Pose {
        let segment = self.segment(body, t);
        match &segment.motion {
            Motion::Attached { parent, offset } => self.pose(*parent, t) * offset,
            wander @ Motion::Wander { parent, .. } => {
                self.pose(*parent, t) * wandered(wander, segment.start, t)
            }
            other @ (Motion::Still(_)
            | Motion::Move { .. }
            | Motion::Circle { .. }
            | Motion::Stroke { .. }) => evaluate(other, segment.start, t),
        }
    }

    /// The body at the root of the chain of attachments that `body` belongs to at `t`.
    pub fn root(&self, mut body: usize, t: f64) -> usize {
        // Chains are short (hand → object → support); the bound guards against a cycle.
        for _ in 0..16 {
            match &self.segment(body, t).motion {
                Motion::Attached { parent, .. } | Motion::Wander { parent, .. } => body = *parent,
                Motion::Still(_)
                | Motion::Move { .. }
                | Motion::Circle { .. }
                | Motion::Stroke { .. } => return body,
            }
        }
        body
    }

    /// The tremor level of a hand at `t`.
    pub fn level(&self, hand: usize, t: f64) -> f64 {
        let segment = self.segment(hand, t);
        let s = min_jerk((t - segment.start) / TREMOR_RAMP_S);
        segment.from_level + (segment.level - segment.from_level) * s
    }

    /// Every body's pose at `t`, with tremor, into `out` (one slot per body).
    pub fn frame(&self, t: f64, out: &mut Vec<Pose>) {
        let bodies = self.timelines.len();
        let mut sums: [(usize, Vector3<f64>, f64); 2] = [(usize::MAX, Vector3::zeros(), 0.0); 2];
        for hand in [RIGHT, LEFT] {
            let delta = self.tremor[hand].at(t) * self.level(hand, t);
            let root = self.root(hand, t);
            if let Some(slot) = sums.iter_mut().find(|slot| slot.0 == root) {
                slot.1 += delta;
                slot.2 += 1.0;
            } else if let Some(slot) = sums.iter_mut().find(|slot| slot.0 == usize::MAX) {
                *slot = (root, delta, 1.0);
            }
        }
        out.clear();
        for body in 0..bodies {
            out.push(self.pose_with(body, t, &sums));
        }
    }

    fn pose_with(&self, body: usize, t: f64, sums: &[(usize, Vector3<f64>, f64); 2]) -> Pose {
        let segment = self.segment(body, t);
        match &segment.motion {
            Motion::Attached { parent, offset } => self.pose_with(*parent, t, sums) * offset,
            wander @ Motion::Wander { parent, .. } => {
                self.pose_with(*parent, t, sums) * wandered(wander, segment.start, t)
            }
            other @ (Motion::Still(_)
            | Motion::Move { .. }
            | Motion::Circle { .. }
            | Motion::Stroke { .. }) => {
                let base = evaluate(other, segment.start, t);
                match sums.iter().find(|slot| slot.0 == body) {
                    Some((_, sum, count)) => shifted(&base, sum / *count),
                    None => base,
                }
            }
        }
    }
}

fn envelope(elapsed: f64, total: f64) -> f64 {
    min_jerk(elapsed / PATTERN_RAMP_S) * min_jerk((total - elapsed) / PATTERN_RAMP_S)
}

/// The wandering offset of a `Wander` segment that starts at `start`, at `t` (the identity
/// wander for any other motion).
fn wandered(motion: &Motion, start: f64, t: f64) -> Pose {
    let Motion::Wander {
        offset,
        shift,
        axis,
        angle,
        omega,
        phase,
        end,
        ..
    } = motion
    else {
        return Pose::identity();
    };
    let total = end - start;
    let elapsed = (t - start).clamp(0.0, total);
    let e = min_jerk(elapsed / WANDER_RAMP_S) * min_jerk((total - elapsed) / WANDER_RAMP_S);
    let along = e * (omega * elapsed).sin();
    let turn = e * (omega * elapsed + phase).sin();
    let moved = shifted(offset, shift * along);
    Pose::from_parts(
        moved.translation,
        moved.rotation * UnitQuaternion::from_axis_angle(axis, angle * turn),
    )
}

fn evaluate(motion: &Motion, start: f64, t: f64) -> Pose {
    match motion {
        Motion::Still(pose) => *pose,
        Motion::Move { from, to, arc, end } => {
            let span = (end - start).max(1e-9);
            let s = min_jerk((t - start) / span);
            let pose = interpolate(from, to, s);
            shifted(&pose, Vector3::z() * (arc * 4.0 * s * (1.0 - s)))
        }
        Motion::Circle {
            centre,
            radius,
            omega,
            end,
        } => {
            let elapsed = (t - start).clamp(0.0, end - start);
            let r = radius * envelope(elapsed, end - start);
            let angle = omega * elapsed;
            shifted(
                centre,
                Vector3::new(r * angle.cos() - r, r * angle.sin(), 0.0),
            )
        }
        Motion::Stroke {
            centre,
            direction,
            amplitude,
            omega,
            end,
        } => {
            let elapsed = (t - start).clamp(0.0, end - start);
            let a = amplitude * envelope(elapsed, end - start) * (omega * elapsed).sin();
            shifted(centre, direction * a)
        }
        // Attached and Wander are resolved by the caller.
        Motion::Attached { offset, .. } | Motion::Wander { offset, .. } => *offset,
    }
}

/// Kinds of event the simulation records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// The hand closes on the object: its hold starts.
    Grasp,
    /// The object comes within the approach distance of `on` (or an interaction starts).
    Approach,
    /// The object stands on `on` (the hand still holds it).
    Place,
    /// Pouring into `on` starts.
    Pour,
    /// Stirring in `on` starts.
    Stir,
    /// Wiping `on` starts.
    Wipe,
    /// Drinking from the object starts.
    Drink,
    /// The object is fixed to `on`: from now on they are one unity.
    Assemble,
    /// The object moves farther than the approach distance from `on` again.
    Leave,
    /// The hand opens: its hold ends.
    Release,
}

impl Kind {
    /// The name used in truth files.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Grasp => "grasp",
            Kind::Approach => "approach",
            Kind::Place => "place",
            Kind::Pour => "pour",
            Kind::Stir => "stir",
            Kind::Wipe => "wipe",
            Kind::Drink => "drink",
            Kind::Assemble => "assemble",
            Kind::Leave => "leave",
            Kind::Release => "release",
        }
    }
}

/// What an event is about besides its object.
#[derive(Debug, Clone, PartialEq)]
pub enum On {
    /// Nothing.
    Nothing,
    /// Another object (body index).
    Body(usize),
    /// The table.
    Table,
}

/// An event of the simulated demonstration (bodies by index; hands 0 = right, 1 = left).
#[derive(Debug, Clone, PartialEq)]
pub struct RawEvent {
    /// Seconds.
    pub time: f64,
    /// What happened.
    pub kind: Kind,
    /// The hand.
    pub hand: usize,
    /// The object (body index).
    pub object: usize,
    /// The other object or surface.
    pub on: On,
}

/// One hand's hold of one object.
#[derive(Debug, Clone)]
pub struct Hold {
    /// Hand index.
    pub hand: usize,
    /// Object body index.
    pub object: usize,
    /// Grasp time.
    pub start: f64,
    /// Release time.
    pub end: f64,
    /// The object's pose in the hand's frame, constant over the hold (but for in-hand
    /// motion, after which it is the same again).
    pub offset: Pose,
}

/// A stretch of in-hand motion ([`Act::InHand`]).
#[derive(Debug, Clone, PartialEq)]
pub struct InHandMotion {
    /// Hand index.
    pub hand: usize,
    /// Object body index.
    pub object: usize,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// Peak shift of the object in the hand, metres.
    pub shift_m: f64,
    /// Peak turn of the object in the hand, radians.
    pub turn_rad: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
}

/// A hand resting on the table beside an object it does not hold
/// ([`Act::RestBeside`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RestBeside {
    /// Hand index.
    pub hand: usize,
    /// Object body index.
    pub object: usize,
    /// When the hand comes to rest, seconds.
    pub start: f64,
    /// When it leaves, seconds.
    pub end: f64,
}

/// What the interpreter produced.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The motion of every body.
    pub world: World,
    /// Events, sorted by time.
    pub events: Vec<RawEvent>,
    /// Every hold.
    pub holds: Vec<Hold>,
    /// Every stretch of in-hand motion.
    pub in_hand: Vec<InHandMotion>,
    /// Every rest of a hand beside an object it does not hold.
    pub rests: Vec<RestBeside>,
    /// The instant of every signal given, by name.
    pub signals: BTreeMap<&'static str, f64>,
    /// End of the last action.
    pub end: f64,
}

#[derive(Debug, Clone)]
struct Interest {
    hand: usize,
    object: usize,
    on: usize,
    from: f64,
    until: f64,
    windows: Vec<(f64, f64)>,
}

#[derive(Debug, Clone)]
struct HandState {
    next: usize,
    time: f64,
    holding: Option<usize>,
    reached: Option<usize>,
    /// Object, grasp pose and pre-grasp pose after a [`Act::PreReach`].
    pre_reached: Option<(usize, Pose)>,
    planned: Option<(Target, Pose, Option<usize>)>,
    placed_on: Option<usize>,
    hold_start: f64,
    hold_offset: Pose,
    interests: Vec<Interest>,
    /// The object a hand rests beside, and since when.
    resting: Option<(usize, f64)>,
    done: bool,
}

/// Runs a script: both hands' actions, in time order, with durations and positions drawn
/// from `rng`.
pub fn run(script: &Script, rng: &mut Random) -> Result<Simulated, SynthError> {
    let tremor = [Tremor::random(rng), Tremor::random(rng)];
    let mut timelines = Vec::with_capacity(2 + script.objects.len());
    for hand in [RIGHT, LEFT] {
        timelines.push(vec![Segment {
            start: 0.0,
            motion: Motion::Still(script.rest[hand]),
            level: TREMOR_FREE,
            from_level: TREMOR_FREE,
        }]);
    }
    for object in &script.objects {
        let motion = match object.rests_on.as_deref() {
            Some(support) => {
                let index = script.object(support).ok_or_else(|| {
                    SynthError::Script(format!("{} rests on unknown {support}", object.name))
                })?;
                Motion::Attached {
                    parent: index + 2,
                    offset: script.objects[index].pose.inverse() * object.pose,
                }
            }
            None => Motion::Still(object.pose),
        };
        timelines.push(vec![Segment {
            start: 0.0,
            motion,
            level: 0.0,
            from_level: 0.0,
        }]);
    }
    let state = HandState {
        next: 0,
        time: 0.0,
        holding: None,
        reached: None,
        pre_reached: None,
        planned: None,
        placed_on: None,
        hold_start: 0.0,
        hold_offset: Pose::identity(),
        interests: Vec::new(),
        resting: None,
        done: false,
    };
    let mut sim = Interpreter {
        script,
        rng,
        world: World { timelines, tremor },
        hands: [state.clone(), state],
        signals: BTreeMap::new(),
        events: Vec::new(),
        holds: Vec::new(),
        in_hand: Vec::new(),
        rests: Vec::new(),
        interests: Vec::new(),
        joint_planned: None,
        out_of_order: 0,
    };
    sim.run()?;
    if sim.out_of_order > 0 {
        return Err(SynthError::Script(format!(
            "{} motions were planned out of time order",
            sim.out_of_order
        )));
    }
    let end = sim.hands[RIGHT].time.max(sim.hands[LEFT].time);
    sim.scan_interests();
    let Interpreter {
        world,
        mut events,
        holds,
        in_hand,
        rests,
        signals,
        ..
    } = sim;
    events.sort_by(|a, b| {
        a.time
            .total_cmp(&b.time)
            .then(a.hand.cmp(&b.hand))
            .then(a.kind.cmp(&b.kind))
    });
    Ok(Simulated {
        world,
        events,
        holds,
        in_hand,
        rests,
        signals,
        end,
    })
}

struct Interpreter<'a> {
    script: &'a Script,
    rng: &'a mut Random,
    world: World,
    hands: [HandState; 2],
    signals: BTreeMap<&'static str, f64>,
    events: Vec<RawEvent>,
    holds: Vec<Hold>,
    in_hand: Vec<InHandMotion>,
    rests: Vec<RestBeside>,
    interests: Vec<Interest>,
    joint_planned: Option<(Target, Pose, Option<usize>)>,
    out_of_order: usize,
}

fn yaw_of(pose: &Pose) -> f64 {
    pose.rotation.euler_angles().2
}

fn upright(pose: &Pose) -> Pose {
    let p = pose.translation.vector;
    at(p.x, p.y, p.z, yaw_of(pose))
}

impl Interpreter<'_> {
    fn run(&mut self) -> Result<(), SynthError> {
        loop {
            if self.hands.iter().all(|hand| hand.done) {
                return Ok(());
            }
            // Earliest hand first; at a tie, a hand that was waiting goes first, so that it
            // acts at the instant it was released before the other hand plans beyond it.
            let key = |hand: usize| {
                let waiting = matches!(self.current(hand), Some(Act::Wait(_)));
                (self.hands[hand].time, !waiting, hand)
            };
            let order = if key(RIGHT).partial_cmp(&key(LEFT)) != Some(std::cmp::Ordering::Greater) {
                [RIGHT, LEFT]
            } else {
                [LEFT, RIGHT]
            };
            let mut progressed = false;
            for hand in order {
                if self.step(hand)? {
                    progressed = true;
                    break;
                }
            }
            if !progressed {
                let describe = |hand: usize| {
                    let state = &self.hands[hand];
                    format!(
                        "{} at {:?}",
                        ["right", "left"][hand],
                        self.script.hands[hand].get(state.next)
                    )
                };
                return Err(SynthError::Script(format!(
                    "the hands wait for each other: {}, {}",
                    describe(RIGHT),
                    describe(LEFT)
                )));
            }
        }
    }

    fn current(&self, hand: usize) -> Option<&Act> {
        if self.hands[hand].done {
            return None;
        }
        self.script.hands[hand].get(self.hands[hand].next)
    }

    /// Runs the hand's next action if it can run; false when it waits.
    fn step(&mut self, hand: usize) -> Result<bool, SynthError> {
        if self.hands[hand].done {
            return Ok(false);
        }
        let Some(act) = self.current(hand).cloned() else {
            self.hands[hand].done = true;
            let time = self.hands[hand].time;
            self.stop_resting(hand, time);
            if let Some(object) = self.hands[hand].holding {
                return Err(SynthError::Script(format!(
                    "the {} hand still holds {} at the end of its script",
                    ["right", "left"][hand],
                    self.body_name(object)
                )));
            }
            return Ok(true);
        };
        let other = 1 - hand;
        match &act {
            Act::Wait(label) => match self.signals.get(label) {
                Some(&time) => {
                    let state = &mut self.hands[hand];
                    state.time = state.time.max(time);
                }
                None => return Ok(false),
            },
            Act::Signal(label) => {
                self.signals.insert(label, self.hands[hand].time);
            }
            Act::Barrier(label) => {
                if self.current(other) != Some(&Act::Barrier(label)) {
                    return Ok(false);
                }
                let time = self.hands[hand].time.max(self.hands[other].time);
                self.hands[other].time = time;
                self.hands[other].next += 1;
                self.hands[hand].time = time;
            }
            Act::Together(joint) => {
                if !matches!(self.current(other), Some(Act::Together(_))) {
                    return Ok(false);
                }
                let time = self.hands[hand].time.max(self.hands[other].time);
                self.hands[RIGHT].time = time;
                self.hands[LEFT].time = time;
                self.together(joint, time)?;
                self.hands[other].next += 1;
            }
            Act::Checkpoint => {
                if self
                    .script
                    .deadline
                    .is_some_and(|deadline| self.hands[hand].time > deadline)
                {
                    self.hands[hand].next = self.script.hands[hand].len();
                    return Ok(true);
                }
            }
            other_act @ (Act::Pause(..)
            | Act::Reach(_)
            | Act::PreReach(_)
            | Act::Grasp
            | Act::Lift(..)
            | Act::Carry(_)
            | Act::Place(_)
            | Act::Release
            | Act::Retreat
            | Act::Pour(_)
            | Act::Stir(_)
            | Act::Wipe(_)
            | Act::Drink
            | Act::Assemble { .. }
            | Act::RestBeside(_)
            | Act::InHand(..)) => self.act(hand, other_act)?,
        }
        self.hands[hand].next += 1;
        Ok(true)
    }

    fn body_name(&self, body: usize) -> String {
        match body {
            0 => "right_hand".into(),
            1 => "left_hand".into(),
            _ => self.script.objects[body - 2].name.clone(),
        }
    }

    fn object_body(&self, name: &str) -> Result<usize, SynthError> {
        self.script
            .object(name)
            .map(|index| index + 2)
            .ok_or_else(|| SynthError::Script(format!("no object named {name}")))
    }

    fn pose(&self, body: usize, t: f64) -> Pose {
        self.world.pose(body, t)
    }

    /// Starts a new segment of `body` at `t`.
    fn push(&mut self, body: usize, t: f64, motion: Motion, level: f64) {
        let from_level = if body < 2 {
            self.world.level(body, t)
        } else {
            0.0
        };
        let timeline = &mut self.world.timelines[body];
        if timeline.last().is_some_and(|s| s.start > t) {
            // Motion planned from a state that this push changes: a scripting error.
            self.out_of_order += 1;
        }
        // A segment that starts at the same instant replaces the one before.
        if timeline.len() > 1 && timeline.last().is_some_and(|s| s.start == t) {
            timeline.pop();
        } else if timeline.len() == 1 && timeline[0].start == t {
            timeline.clear();
        }
        timeline.push(Segment {
            start: t,
            motion,
            level,
            from_level,
        });
    }

    /// Moves a driver body from its pose at `t` to `to` in `duration`.
    fn move_to(&mut self, body: usize, t: f64, to: Pose, duration: f64, arc: f64) -> f64 {
        let from = self.pose(body, t);
        let end = t + duration;
        self.push(body, t, Motion::Move { from, to, arc, end }, TREMOR_FREE);
        end
    }

    /// Keeps the hand's motion but changes its tremor level from `t`.
    fn relevel(&mut self, hand: usize, t: f64, level: f64) {
        let motion = self.world.segment(hand, t).motion.clone();
        self.push(hand, t, motion, level);
    }

    fn reach_time(&mut self, d: f64) -> f64 {
        ((0.35 + 1.0 * d) * self.rng.uniform(0.85, 1.2)).max(0.3)
    }

    fn carry_time(&mut self, d: f64) -> f64 {
        ((0.45 + 1.1 * d) * self.rng.uniform(0.9, 1.2)).max(0.35)
    }

    fn arc(&mut self, d: f64) -> f64 {
        self.rng.uniform(0.02, 0.05) * ((d - 0.15) / 0.3).clamp(0.0, 1.0)
    }

    fn held(&self, hand: usize) -> Result<usize, SynthError> {
        self.hands[hand].holding.ok_or_else(|| {
            SynthError::Script(format!(
                "the {} hand holds nothing at {:?}",
                ["right", "left"][hand],
                self.current(hand)
            ))
        })
    }

    fn event(&mut self, time: f64, kind: Kind, hand: usize, object: usize, on: On) {
        self.events.push(RawEvent {
            time,
            kind,
            hand,
            object,
            on,
        });
    }

    fn interest(&mut self, hand: usize, object: usize, on: usize, window: Option<(f64, f64)>) {
        if on == object {
            return;
        }
        let from = self.hands[hand].hold_start;
        let interests = &mut self.hands[hand].interests;
        let index = match interests
            .iter()
            .position(|i| i.object == object && i.on == on)
        {
            Some(index) => index,
            None => {
                interests.push(Interest {
                    hand,
                    object,
                    on,
                    from,
                    until: from,
                    windows: Vec::new(),
                });
                interests.len() - 1
            }
        };
        if let Some(window) = window {
            interests[index].windows.push(window);
        }
    }

    /// Where an object would stand on a target, and the object it stands on.
    fn rest_pose(
        &mut self,
        object: usize,
        target: &Target,
        t: f64,
    ) -> Result<(Pose, Option<usize>), SynthError> {
        let spec = &self.script.objects[object - 2];
        let height = spec.size[2];
        let initial = spec.pose;
        let current = self.pose(object, t);
        let yaw = yaw_of(&current);
        let table = self.script.table_z;
        Ok(match target {
            Target::On(name) => {
                let support = self.object_body(name)?;
                let support_pose = self.pose(support, t);
                let support_height = self.script.objects[support - 2].size[2];
                let local = Point3::new(
                    self.rng.jitter(0.01),
                    self.rng.jitter(0.01),
                    support_height / 2.0 + height / 2.0,
                );
                let p = support_pose * local;
                let yaw = yaw + self.rng.jitter(0.08);
                (at(p.x, p.y, p.z, yaw), Some(support))
            }
            Target::Table(x, y) => {
                let pose = at(
                    x + self.rng.jitter(0.015),
                    y + self.rng.jitter(0.015),
                    table + height / 2.0,
                    yaw + self.rng.jitter(0.1),
                );
                (pose, None)
            }
            Target::Home => {
                let p = initial.translation.vector;
                let pose = at(
                    p.x + self.rng.jitter(0.01),
                    p.y + self.rng.jitter(0.01),
                    p.z,
                    yaw_of(&initial) + self.rng.jitter(0.06),
                );
                (pose, None)
            }
            Target::Air(x, y, z) => {
                let pose = at(
                    x + self.rng.jitter(0.02),
                    y + self.rng.jitter(0.02),
                    table + z + self.rng.jitter(0.02),
                    yaw,
                );
                (pose, None)
            }
        })
    }

    fn on_of(&self, target: &Target) -> Result<On, SynthError> {
        Ok(match target {
            Target::On(name) => On::Body(self.object_body(name)?),
            Target::Table(..) | Target::Home => On::Table,
            Target::Air(..) => On::Nothing,
        })
    }

    fn act(&mut self, hand: usize, act: &Act) -> Result<(), SynthError> {
        let t = self.hands[hand].time;
        if !matches!(act, Act::Pause(..)) {
            self.stop_resting(hand, t);
        }
        let end = match act {
            Act::Pause(low, high) => t + self.rng.uniform(*low, *high),
            Act::Reach(name) | Act::PreReach(name) => 'reach: {
                let object = self.object_body(name)?;
                if let Act::Reach(_) = act
                    && let Some((pre_object, grasp)) = self.hands[hand].pre_reached.take()
                    && pre_object == object
                {
                    let second = self.rng.uniform(0.3, 0.45);
                    let end = self.move_to(hand, t, grasp, second, 0.0);
                    self.hands[hand].reached = Some(object);
                    break 'reach end;
                }
                let spec = &self.script.objects[object - 2];
                let site = spec.sites[hand];
                let object_pose = self.pose(object, t);
                let wobble = crate::geometry::rpy(
                    [
                        self.rng.jitter(0.004),
                        self.rng.jitter(0.004),
                        self.rng.jitter(0.003),
                    ],
                    self.rng.jitter(0.05),
                    self.rng.jitter(0.05),
                    self.rng.jitter(0.08),
                );
                let grasp = object_pose * site * wobble;
                let mut back = grasp.translation.vector - object_pose.translation.vector;
                back.z = 0.0;
                let back = if back.norm() > 1e-6 {
                    back.normalize() * 0.03
                } else {
                    Vector3::zeros()
                };
                let pre = shifted(&grasp, back + Vector3::z() * self.rng.uniform(0.06, 0.09));
                let start = self.pose(hand, t);
                let first = self.reach_time(distance(&start, &pre));
                let mid = self.move_to(hand, t, pre, first, 0.0);
                if let Act::PreReach(_) = act {
                    self.hands[hand].pre_reached = Some((object, grasp));
                    break 'reach mid;
                }
                let second = self.rng.uniform(0.3, 0.45);
                let end = self.move_to(hand, mid, grasp, second, 0.0);
                self.hands[hand].reached = Some(object);
                end
            }
            Act::Grasp => {
                let object = self.hands[hand].reached.take().ok_or_else(|| {
                    SynthError::Script("a grasp without a reach before it".into())
                })?;
                let other_holds = self.holds_unity_of(1 - hand, object, t);
                if let Motion::Attached { parent, .. } = self.world.segment(object, t).motion {
                    // Lifted off its support (or taken from the other hand's unity).
                    if parent >= 2 {
                        let pose = self.pose(object, t);
                        self.push(object, t, Motion::Still(pose), 0.0);
                    }
                }
                let object_pose = self.pose(object, t);
                let hand_pose = self.pose(hand, t);
                let offset = object_pose.inverse() * hand_pose;
                let level = if other_holds {
                    TREMOR_FREE
                } else {
                    TREMOR_STEADIED
                };
                self.push(
                    hand,
                    t,
                    Motion::Attached {
                        parent: object,
                        offset,
                    },
                    level,
                );
                let state = &mut self.hands[hand];
                state.holding = Some(object);
                state.hold_start = t;
                state.hold_offset = offset.inverse();
                self.event(t, Kind::Grasp, hand, object, On::Nothing);
                t + self.rng.uniform(0.12, 0.25)
            }
            Act::Lift(low, high) => {
                let root = self.world.root(self.held(hand)?, t);
                let to = shifted(
                    &self.pose(root, t),
                    Vector3::z() * self.rng.uniform(*low, *high),
                );
                let duration = self.rng.uniform(0.35, 0.5);
                self.relevel(hand, t, TREMOR_FREE);
                self.move_to(root, t, to, duration, 0.0)
            }
            Act::Carry(target) => {
                let held = self.held(hand)?;
                let root = self.world.root(held, t);
                let (rest, support) = self.rest_pose(root, target, t)?;
                let pre = match target {
                    Target::Air(..) => rest,
                    Target::On(_) | Target::Table(..) | Target::Home => {
                        shifted(&rest, Vector3::z() * self.rng.uniform(0.04, 0.07))
                    }
                };
                self.hands[hand].planned = Some((target.clone(), rest, support));
                if let Some(support) = support {
                    self.interest(hand, root, support, None);
                }
                let d = distance(&self.pose(root, t), &pre);
                let duration = self.carry_time(d);
                let arc = self.arc(d);
                self.relevel(hand, t, TREMOR_FREE);
                self.move_to(root, t, pre, duration, arc)
            }
            Act::Place(target) => {
                let held = self.held(hand)?;
                let root = self.world.root(held, t);
                let (rest, support) = match self.hands[hand].planned.take() {
                    Some((planned, rest, support)) if &planned == target => (rest, support),
                    _ => self.rest_pose(root, target, t)?,
                };
                if let Some(support) = support {
                    self.interest(hand, root, support, None);
                }
                let duration = self.rng.uniform(0.3, 0.5);
                let end = self.move_to(root, t, rest, duration, 0.0);
                self.relevel(hand, end, TREMOR_STEADIED);
                self.hands[hand].placed_on = support;
                let on = self.on_of(target)?;
                self.event(end, Kind::Place, hand, root, on);
                end
            }
            Act::Release => {
                let held = self.held(hand)?;
                self.release(hand, held, t);
                // The hand leaves as it opens: one resting at the object after letting go
                // could not be told from one still holding it.
                t + self.rng.uniform(0.0, 0.05)
            }
            Act::Retreat => {
                let start = self.pose(hand, t);
                let up = shifted(&start, Vector3::z() * self.rng.uniform(0.05, 0.08));
                let first = self.rng.uniform(0.25, 0.35);
                let mid = self.move_to(hand, t, up, first, 0.0);
                let rest = self.script.rest[hand];
                let p = rest.translation.vector;
                let rest = at(
                    p.x + self.rng.jitter(0.02),
                    p.y + self.rng.jitter(0.02),
                    p.z + self.rng.jitter(0.015),
                    yaw_of(&rest) + self.rng.jitter(0.1),
                );
                let second = self.reach_time(distance(&up, &rest));
                self.move_to(hand, mid, rest, second, 0.0)
            }
            Act::Pour(into) => self.pour(hand, into, t)?,
            Act::Stir(within) => self.stir(hand, within, t)?,
            Act::Wipe(surface) => self.wipe(hand, surface, t)?,
            Act::Drink => self.drink(hand, t)?,
            Act::Assemble {
                onto,
                relative,
                insert,
            } => self.assemble(hand, onto, relative, *insert, t)?,
            Act::RestBeside(name) => self.rest_beside(hand, name, t)?,
            Act::InHand(low, high) => self.in_hand(hand, *low, *high, t)?,
            Act::Wait(_)
            | Act::Signal(_)
            | Act::Barrier(_)
            | Act::Together(_)
            | Act::Checkpoint => t,
        };
        self.hands[hand].time = end;
        Ok(())
    }

    /// Ends the hand's rest beside an object, if it rests, at `t`.
    fn stop_resting(&mut self, hand: usize, t: f64) {
        if let Some((object, start)) = self.hands[hand].resting.take() {
            self.rests.push(RestBeside {
                hand,
                object,
                start,
                end: t,
            });
        }
    }

    /// Lays the free hand on the table beside `name`, on the side facing the hand's rest pose,
    /// [`REST_BESIDE_M`] from the object's centre, fingers towards it.
    fn rest_beside(&mut self, hand: usize, name: &str, t: f64) -> Result<f64, SynthError> {
        if let Some(held) = self.hands[hand].holding {
            return Err(SynthError::Script(format!(
                "the {} hand rests beside {name} while it holds {}",
                ["right", "left"][hand],
                self.body_name(held)
            )));
        }
        let object = self.object_body(name)?;
        let centre = self.pose(object, t).translation.vector;
        let mut side = self.script.rest[hand].translation.vector - centre;
        side.z = 0.0;
        let side = if side.norm() > 1e-6 {
            side.normalize()
        } else {
            -Vector3::x()
        };
        let height = self.script.table_z + HAND_ON_TABLE_M;
        let (low, high) = REST_BESIDE_M;
        let d = self.rng.uniform(low, high);
        let rise = height - centre.z;
        let across = (d * d - rise * rise).max(0.0).sqrt();
        let spot = centre + side * across;
        let on_table = at(spot.x, spot.y, height, (-side.y).atan2(-side.x));
        let above = shifted(&on_table, Vector3::z() * self.rng.uniform(0.05, 0.08));
        let start = self.pose(hand, t);
        let first = self.reach_time(distance(&start, &above));
        let mid = self.move_to(hand, t, above, first, 0.0);
        let second = self.rng.uniform(0.3, 0.45);
        let end = self.move_to(hand, mid, on_table, second, 0.0);
        // The table steadies the hand as a support steadies a holding one.
        self.push(hand, end, Motion::Still(on_table), TREMOR_STEADIED);
        self.hands[hand].resting = Some((object, end));
        Ok(end)
    }

    /// In-hand motion of the held object (the module documentation's `Wander`).
    fn in_hand(&mut self, hand: usize, low: f64, high: f64, t: f64) -> Result<f64, SynthError> {
        let object = self.world.root(self.held(hand)?, t);
        if self.holds_unity_of(1 - hand, object, t) {
            return Err(SynthError::Script(format!(
                "in-hand motion of {}, which both hands hold",
                self.body_name(object)
            )));
        }
        let hand_pose = self.pose(hand, t);
        let offset = hand_pose.inverse() * self.pose(object, t);
        let duration = self.rng.uniform(low, high);
        let shift_m = self.rng.uniform(WANDER_SHIFT_M.0, WANDER_SHIFT_M.1);
        let shift = self.rng.direction() * shift_m;
        let axis = Unit::new_normalize(self.rng.direction());
        let turn_rad = self.rng.uniform(
            WANDER_TURN_DEG.0.to_radians(),
            WANDER_TURN_DEG.1.to_radians(),
        );
        let frequency_hz = self
            .rng
            .uniform(WANDER_FREQUENCY_HZ.0, WANDER_FREQUENCY_HZ.1);
        let phase = self.rng.uniform(0.0, std::f64::consts::TAU);
        let end = t + duration;
        self.push(hand, t, Motion::Still(hand_pose), TREMOR_FREE);
        self.push(
            object,
            t,
            Motion::Wander {
                parent: hand,
                offset,
                shift,
                axis,
                angle: turn_rad,
                omega: std::f64::consts::TAU * frequency_hz,
                phase,
                end,
            },
            0.0,
        );
        // The ramp brings the offset back to the grasp's: the object drives the hand again.
        let settled = hand_pose * offset;
        self.push(object, end, Motion::Still(settled), 0.0);
        self.push(
            hand,
            end,
            Motion::Attached {
                parent: object,
                offset: settled.inverse() * hand_pose,
            },
            TREMOR_FREE,
        );
        self.in_hand.push(InHandMotion {
            hand,
            object,
            start: t,
            end,
            shift_m,
            turn_rad,
            frequency_hz,
        });
        Ok(end)
    }

    /// Whether `hand` holds `object` or an object attached to the same root.
    fn holds_unity_of(&self, hand: usize, object: usize, t: f64) -> bool {
        self.hands[hand]
            .holding
            .is_some_and(|held| self.world.root(held, t) == self.world.root(object, t))
    }

    fn release(&mut self, hand: usize, held: usize, t: f64) {
        let other_holds = self.holds_unity_of(1 - hand, held, t);
        let attached = matches!(
            self.world.segment(held, t).motion,
            Motion::Attached { parent, .. } if parent >= 2
        );
        if !other_holds && !attached {
            let pose = self.pose(held, t);
            match self.hands[hand].placed_on {
                Some(support) => {
                    let offset = self.pose(support, t).inverse() * pose;
                    self.push(
                        held,
                        t,
                        Motion::Attached {
                            parent: support,
                            offset,
                        },
                        0.0,
                    );
                }
                None => self.push(held, t, Motion::Still(pose), 0.0),
            }
        }
        let hand_pose = self.pose(hand, t);
        self.push(hand, t, Motion::Still(hand_pose), TREMOR_FREE);
        if other_holds {
            let other = 1 - hand;
            // The other hand now carries the object alone.
            self.relevel(other, t, TREMOR_FREE);
        }
        let state = &mut self.hands[hand];
        state.holding = None;
        state.placed_on = None;
        state.planned = None;
        let offset = state.hold_offset;
        let start = state.hold_start;
        let interests = std::mem::take(&mut state.interests);
        self.interests
            .extend(interests.into_iter().map(|mut interest| {
                interest.until = t;
                interest
            }));
        self.holds.push(Hold {
            hand,
            object: held,
            start,
            end: t,
            offset,
        });
        self.event(t, Kind::Release, hand, held, On::Nothing);
    }

    fn together(&mut self, joint: &Joint, t: f64) -> Result<(), SynthError> {
        let right = self.held(RIGHT)?;
        let left = self.held(LEFT)?;
        let root = self.world.root(right, t);
        if self.world.root(left, t) != root {
            return Err(SynthError::Script(format!(
                "a joint motion of {} and {}, which are not one unity",
                self.body_name(right),
                self.body_name(left)
            )));
        }
        let end = match joint {
            Joint::Lift(low, high) => {
                let to = shifted(
                    &self.pose(root, t),
                    Vector3::z() * self.rng.uniform(*low, *high),
                );
                let duration = self.rng.uniform(0.4, 0.6);
                for hand in [RIGHT, LEFT] {
                    self.relevel(hand, t, TREMOR_FREE);
                }
                self.move_to(root, t, to, duration, 0.0)
            }
            Joint::Carry(target) => {
                let (rest, support) = self.rest_pose(root, target, t)?;
                let pre = match target {
                    Target::Air(..) => rest,
                    Target::On(_) | Target::Table(..) | Target::Home => {
                        shifted(&rest, Vector3::z() * self.rng.uniform(0.04, 0.07))
                    }
                };
                self.joint_planned = Some((target.clone(), rest, support));
                for hand in [RIGHT, LEFT] {
                    if let Some(support) = support {
                        self.interest(hand, root, support, None);
                    }
                    self.relevel(hand, t, TREMOR_FREE);
                }
                let d = distance(&self.pose(root, t), &pre);
                // Two hands carry a little slower than one.
                let duration = self.carry_time(d) * 1.15;
                let arc = self.arc(d);
                self.move_to(root, t, pre, duration, arc)
            }
            Joint::Place(target) => {
                let (rest, support) = match self.joint_planned.take() {
                    Some((planned, rest, support)) if &planned == target => (rest, support),
                    _ => self.rest_pose(root, target, t)?,
                };
                let duration = self.rng.uniform(0.35, 0.55);
                let end = self.move_to(root, t, rest, duration, 0.0);
                let on = self.on_of(target)?;
                for hand in [RIGHT, LEFT] {
                    if let Some(support) = support {
                        self.interest(hand, root, support, None);
                    }
                    self.relevel(hand, end, TREMOR_STEADIED);
                    self.hands[hand].placed_on = support;
                    self.event(end, Kind::Place, hand, root, on.clone());
                }
                end
            }
        };
        self.hands[RIGHT].time = end;
        self.hands[LEFT].time = end;
        Ok(())
    }

    fn size(&self, body: usize) -> [f64; 3] {
        self.script.objects[body - 2].size
    }

    fn pour(&mut self, hand: usize, into: &str, t: f64) -> Result<f64, SynthError> {
        let bottle = self.world.root(self.held(hand)?, t);
        let cup = self.object_body(into)?;
        let cup_pose = self.pose(cup, t);
        let bottle_pose = self.pose(bottle, t);
        let [_, _, cup_height] = self.size(cup);
        let [_, _, bottle_height] = self.size(bottle);
        let mut away = bottle_pose.translation.vector - cup_pose.translation.vector;
        away.z = 0.0;
        let away = if away.norm() > 1e-6 {
            away.normalize()
        } else {
            Vector3::y()
        };
        let mouth =
            cup_pose.translation.vector + Vector3::z() * (cup_height / 2.0 + 0.03) + away * 0.01;
        let upright_rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_of(&bottle_pose));
        let pre_centre = mouth + away * 0.10 + Vector3::z() * (bottle_height / 2.0 - 0.03);
        let pre = Pose::from_parts(pre_centre.into(), upright_rotation);
        let tilt = self.rng.uniform(95f64.to_radians(), 115f64.to_radians());
        let axis = Unit::new_normalize(away.cross(&Vector3::z()));
        let tilt_rotation = UnitQuaternion::from_axis_angle(&axis, tilt);
        let axis_direction = tilt_rotation * Vector3::z();
        let tilted_centre = mouth - axis_direction * (bottle_height / 2.0);
        let tilted = Pose::from_parts(tilted_centre.into(), tilt_rotation * upright_rotation);

        self.relevel(hand, t, TREMOR_FREE);
        let d = distance(&bottle_pose, &pre);
        let duration = self.carry_time(d);
        let arc = self.arc(d);
        let at_cup = self.move_to(bottle, t, pre, duration, arc);
        let tilt_time = self.rng.uniform(0.7, 1.0);
        let tilted_at = self.move_to(bottle, at_cup, tilted, tilt_time, 0.0);
        let pouring = tilted_at + self.rng.uniform(1.2, 2.0);
        self.push(bottle, tilted_at, Motion::Still(tilted), 0.0);
        let back = self.rng.uniform(0.6, 0.9);
        let end = self.move_to(bottle, pouring, pre, back, 0.0);
        self.event(at_cup, Kind::Pour, hand, bottle, On::Body(cup));
        self.interest(hand, bottle, cup, Some((at_cup, end)));
        Ok(end)
    }

    fn stir(&mut self, hand: usize, within: &str, t: f64) -> Result<f64, SynthError> {
        let spoon = self.world.root(self.held(hand)?, t);
        let cup = self.object_body(within)?;
        let cup_pose = self.pose(cup, t);
        let spoon_pose = self.pose(spoon, t);
        let [spoon_length, _, _] = self.size(spoon);
        let [_, _, cup_height] = self.size(cup);
        let towards = cup_pose.translation.vector - spoon_pose.translation.vector;
        let yaw = towards.y.atan2(towards.x);
        let rotation = UnitQuaternion::from_euler_angles(0.0, 70f64.to_radians(), yaw);
        let tip_local = Vector3::new(spoon_length / 2.0 - 0.01, 0.0, 0.0);
        let tip = cup_pose.translation.vector + Vector3::z() * (-cup_height / 2.0 + 0.03);
        let centre = tip - rotation * tip_local;
        let inside = Pose::from_parts(centre.into(), rotation);
        let above = shifted(&inside, Vector3::z() * 0.10);

        self.relevel(hand, t, TREMOR_FREE);
        let d = distance(&spoon_pose, &above);
        let duration = self.carry_time(d);
        let arc = self.arc(d);
        let over = self.move_to(spoon, t, above, duration, arc);
        let down = self.rng.uniform(0.4, 0.6);
        let in_cup = self.move_to(spoon, over, inside, down, 0.0);
        let stirring = self.rng.uniform(2.0, 3.5);
        let omega = std::f64::consts::TAU * self.rng.uniform(1.2, 1.8);
        let radius = self.rng.uniform(0.012, 0.02);
        self.push(
            spoon,
            in_cup,
            Motion::Circle {
                centre: inside,
                radius,
                omega,
                end: in_cup + stirring,
            },
            0.0,
        );
        let up = self.rng.uniform(0.4, 0.6);
        let end = self.move_to(spoon, in_cup + stirring, above, up, 0.0);
        self.event(in_cup, Kind::Stir, hand, spoon, On::Body(cup));
        self.interest(hand, spoon, cup, Some((over, end)));
        Ok(end)
    }

    fn wipe(&mut self, hand: usize, surface: &str, t: f64) -> Result<f64, SynthError> {
        let sponge = self.world.root(self.held(hand)?, t);
        let board = self.object_body(surface)?;
        let board_pose = self.pose(board, t);
        let sponge_pose = self.pose(sponge, t);
        let [_, _, board_height] = self.size(board);
        let [_, _, sponge_height] = self.size(sponge);
        let p = board_pose.translation.vector;
        let contact = at(
            p.x + self.rng.jitter(0.02),
            p.y + self.rng.jitter(0.02),
            p.z + board_height / 2.0 + sponge_height / 2.0,
            yaw_of(&board_pose) + self.rng.jitter(0.1),
        );
        let above = shifted(&contact, Vector3::z() * 0.06);
        self.relevel(hand, t, TREMOR_FREE);
        let d = distance(&sponge_pose, &above);
        let duration = self.carry_time(d);
        let arc = self.arc(d);
        let over = self.move_to(sponge, t, above, duration, arc);
        let down = self.rng.uniform(0.3, 0.45);
        let on_board = self.move_to(sponge, over, contact, down, 0.0);
        let wiping = self.rng.uniform(3.0, 5.0);
        let direction = board_pose.rotation * Vector3::y();
        let amplitude = self.rng.uniform(0.08, 0.12);
        let omega = std::f64::consts::TAU * self.rng.uniform(0.8, 1.2);
        self.push(
            sponge,
            on_board,
            Motion::Stroke {
                centre: contact,
                direction,
                amplitude,
                omega,
                end: on_board + wiping,
            },
            0.0,
        );
        let up = self.rng.uniform(0.3, 0.45);
        let end = self.move_to(sponge, on_board + wiping, above, up, 0.0);
        self.event(on_board, Kind::Wipe, hand, sponge, On::Body(board));
        self.interest(hand, sponge, board, Some((over, end)));
        Ok(end)
    }

    fn drink(&mut self, hand: usize, t: f64) -> Result<f64, SynthError> {
        let cup = self.world.root(self.held(hand)?, t);
        let cup_pose = self.pose(cup, t);
        let table = self.script.table_z;
        let mouth = Vector3::new(0.12, 0.0, table + 0.42);
        let near = upright(&Pose::from_parts(
            (mouth + Vector3::new(0.06, self.rng.jitter(0.02), -0.03)).into(),
            cup_pose.rotation,
        ));
        let axis = Unit::new_normalize(Vector3::z().cross(&(-Vector3::x())));
        let angle = self.rng.uniform(40f64.to_radians(), 60f64.to_radians());
        let tilted = Pose::from_parts(
            near.translation,
            UnitQuaternion::from_axis_angle(&axis, angle) * near.rotation,
        );
        self.relevel(hand, t, TREMOR_FREE);
        let d = distance(&cup_pose, &near);
        let duration = self.carry_time(d);
        let arc = self.arc(d);
        let at_mouth = self.move_to(cup, t, near, duration, arc);
        let tilt = self.rng.uniform(0.5, 0.7);
        let drinking = self.move_to(cup, at_mouth, tilted, tilt, 0.0);
        let hold = drinking + self.rng.uniform(0.8, 1.5);
        self.push(cup, drinking, Motion::Still(tilted), 0.0);
        let back = self.rng.uniform(0.4, 0.6);
        let end = self.move_to(cup, hold, near, back, 0.0);
        self.event(at_mouth, Kind::Drink, hand, cup, On::Nothing);
        Ok(end)
    }

    fn assemble(
        &mut self,
        hand: usize,
        onto: &str,
        relative: &Pose,
        insert: [f64; 3],
        t: f64,
    ) -> Result<f64, SynthError> {
        let part = self.world.root(self.held(hand)?, t);
        let base = self.object_body(onto)?;
        let base_pose = self.pose(base, t);
        let fitted = base_pose * relative;
        let direction = base_pose.rotation * Vector3::new(insert[0], insert[1], insert[2]);
        let pre = shifted(&fitted, -direction * self.rng.uniform(0.05, 0.07));
        self.relevel(hand, t, TREMOR_FREE);
        let part_pose = self.pose(part, t);
        let d = distance(&part_pose, &pre);
        let duration = self.carry_time(d);
        let arc = self.arc(d);
        let at_pre = self.move_to(part, t, pre, duration, arc);
        let aligned = at_pre + self.rng.uniform(0.1, 0.25);
        let insertion = self.rng.uniform(0.5, 0.8);
        let end = self.move_to(part, aligned, fitted, insertion, 0.0);
        self.push(
            part,
            end,
            Motion::Attached {
                parent: base,
                offset: *relative,
            },
            0.0,
        );
        self.relevel(hand, end, TREMOR_STEADIED);
        self.event(end, Kind::Assemble, hand, part, On::Body(base));
        self.interest(hand, part, base, Some((aligned, end)));
        Ok(end)
    }

    /// Turns each interest (an object that a hand carries to, onto or into another) into
    /// `approach` and `leave` events: inside while the centres are within
    /// [`APPROACH_DISTANCE_M`] or an interaction action is running.
    fn scan_interests(&mut self) {
        const STEP: f64 = 0.005;
        let interests = std::mem::take(&mut self.interests);
        for interest in interests {
            let until = interest.until;
            let windows = &interest.windows;
            let inside = |t: f64| {
                distance(
                    &self.world.pose(interest.object, t),
                    &self.world.pose(interest.on, t),
                ) <= APPROACH_DISTANCE_M
                    || windows.iter().any(|(a, b)| (*a..=*b).contains(&t))
            };
            let mut t = interest.from;
            let mut state = inside(t);
            if state {
                self.events.push(RawEvent {
                    time: t,
                    kind: Kind::Approach,
                    hand: interest.hand,
                    object: interest.object,
                    on: On::Body(interest.on),
                });
            }
            while t < until {
                let next = (t + STEP).min(until);
                let now = inside(next);
                if now != state {
                    let (mut low, mut high) = (t, next);
                    for _ in 0..40 {
                        let mid = 0.5 * (low + high);
                        if inside(mid) == state {
                            low = mid;
                        } else {
                            high = mid;
                        }
                    }
                    // At the release the hold ends anyway: no leave event then.
                    if high < until {
                        self.events.push(RawEvent {
                            time: high,
                            kind: if now { Kind::Approach } else { Kind::Leave },
                            hand: interest.hand,
                            object: interest.object,
                            on: On::Body(interest.on),
                        });
                    }
                    state = now;
                }
                t = next;
            }
        }
    }
}
