//! The scenarios: each a scene and one action list per hand.
//!
//! Geometry (before mirroring): the demonstrator stands at the origin facing +x, right hand
//! on the −y side; the table top is at a height drawn in 0.75–0.80 m; objects stand 0.35–0.8 m
//! in front of the demonstrator. Every object's position is jittered by ±2 cm and its yaw by
//! ±6° per seed. Each scenario has two or three distractors that never move.
//!
//! [`SCENARIOS`] are the standard set: the examples, the golden files and the accuracy bars
//! are made from them, so their output for a seed never changes. [`EXTENDED`] are situations
//! the real takes (ManipNet, optical mocap) show and the standard set lacks: still holds in
//! the air, in-hand motion, two-hand holds of a still object, a hand resting beside an object
//! it does not hold, handovers with long overlaps, and takes cut mid-hold. Their hands hold
//! small objects 15–20 cm from the object's centre and the big box about 30 cm from it, as
//! the real wrists do.

use std::f64::consts::FRAC_PI_2;

use crate::SynthError;
use crate::geometry::{Pose, at, rpy};
use crate::random::Random;
use crate::script::{Act, Cut, Joint, ObjectSpec, Script, Target};
use crate::truth::Mode;

/// A scenario of the catalogue.
#[derive(Debug, Clone, Copy)]
pub struct ScenarioInfo {
    /// The name used on the command line.
    pub name: &'static str,
    /// One line for `duet synth --list`.
    pub description: &'static str,
    /// The collapsed mode sequence its truth has (unmirrored; see [`crate::truth::collapsed`]).
    pub expected: &'static [Mode],
    build: fn(&mut Random) -> Script,
}

impl ScenarioInfo {
    /// The script, with positions drawn from `rng`.
    pub fn script(&self, rng: &mut Random) -> Script {
        (self.build)(rng)
    }
}

use Mode::{OneArm as O, Sequential as Q, Synchronous as S, Uncoordinated as U};

/// Every scenario, in the order `--list` prints them.
pub const SCENARIOS: [ScenarioInfo; 11] = [
    ScenarioInfo {
        name: "cups",
        description: "one hand puts cup_1 on plate_1, then the other hand cup_2 on plate_2 (HANDSOME kitchen 1)",
        expected: &[O, O],
        build: cups,
    },
    ScenarioInfo {
        name: "profiles",
        description: "both hands at once put profile_b1 on ink_blue and profile_c on ink_yellow (HANDSOME workshop 1)",
        expected: &[U],
        build: profiles,
    },
    ScenarioInfo {
        name: "pan_cotransport",
        description: "both hands carry the pan onto the cooker, grasping and releasing together (HANDSOME kitchen 2)",
        expected: &[S],
        build: pan_cotransport,
    },
    ScenarioInfo {
        name: "box_cotransport",
        description: "both hands carry the box onto the workstation, grasping and releasing 0.3–0.6 s apart (HANDSOME workshop 2)",
        expected: &[O, S, O],
        build: box_cotransport,
    },
    ScenarioInfo {
        name: "pan_cover",
        description: "one hand puts the pan on the cooker and holds it; the other puts the cover on the pan (HANDSOME kitchen 3)",
        expected: &[O, U, Q, O],
        build: pan_cover,
    },
    ScenarioInfo {
        name: "assembly",
        description: "one hand holds the joint on the workstation, the other fits profile_a to it; both carry the assembly onto the scale (HANDSOME workshop 3)",
        expected: &[O, U, Q, S, O],
        build: assembly,
    },
    ScenarioInfo {
        name: "pour",
        description: "one hand pours from the bottle into the cup the other holds and puts the bottle back; the cup is drunk from (KIT pouring)",
        expected: &[Q, U, O],
        build: pour,
    },
    ScenarioInfo {
        name: "stir",
        description: "one hand holds the cup still, the other stirs in it with the spoon",
        expected: &[O, U, Q, U, O],
        build: stir,
    },
    ScenarioInfo {
        name: "handover",
        description: "the mug passes from one hand to the other, which puts it on the coaster",
        expected: &[O, S, O],
        build: handover,
    },
    ScenarioInfo {
        name: "tray",
        description: "one hand carries the tray with the mug and the jug standing on it (a unity of three)",
        expected: &[O],
        build: tray,
    },
    ScenarioInfo {
        name: "wipe",
        description: "one hand wipes the board with the sponge, back and forth",
        expected: &[O],
        build: wipe,
    },
];

/// The situations learned from the real takes, in the order `--list` prints them (after
/// [`SCENARIOS`]). Not in the accuracy bars yet.
pub const EXTENDED: [ScenarioInfo; 7] = [
    ScenarioInfo {
        name: "still_hold",
        description: "one hand lifts the cup to chest height, holds it still for 2–3.5 s (tremor only) and puts it back",
        expected: &[O],
        build: still_hold,
    },
    ScenarioInfo {
        name: "in_hand",
        description: "one hand lifts the mug to chest height, the fingers shift and turn it in the hand for 3.5–5 s, and puts it back",
        expected: &[O],
        build: in_hand,
    },
    ScenarioInfo {
        name: "two_hand_still",
        description: "both hands lift the box, hold it still in the air for 2–3.5 s and put it on the workstation",
        expected: &[S],
        build: two_hand_still,
    },
    ScenarioInfo {
        name: "rest_beside",
        description: "one hand rests on the table beside the cup, not holding it, while the other moves the bottle; then it moves the cup",
        expected: &[O, O],
        build: rest_beside,
    },
    ScenarioInfo {
        name: "long_handover",
        description: "the mug passes from one hand to the other with both holding it for 1–2 s; it is put on the coaster",
        expected: &[O, S, O],
        build: long_handover,
    },
    ScenarioInfo {
        name: "cut_start",
        description: "the take starts while one hand carries the cup (a hold open at t = 0); then the other moves the mug",
        expected: &[O, O],
        build: cut_start,
    },
    ScenarioInfo {
        name: "cut_end",
        description: "one hand moves the cup; the take ends while the other carries the bottle (a hold open at the end)",
        expected: &[O, O],
        build: cut_end,
    },
];

/// Every scenario: the standard set, then the extended one.
pub fn all() -> impl Iterator<Item = &'static ScenarioInfo> {
    SCENARIOS.iter().chain(EXTENDED.iter())
}

/// Whether the scenario is one of [`EXTENDED`].
pub fn is_extended(name: &str) -> bool {
    EXTENDED.iter().any(|scenario| scenario.name == name)
}

/// The scenario with this name, or an error that suggests the closest.
pub fn find(name: &str) -> Result<&'static ScenarioInfo, SynthError> {
    all()
        .find(|scenario| scenario.name == name)
        .ok_or_else(|| SynthError::UnknownScenario {
            name: name.to_owned(),
            suggestion: crate::error::closest(name, all().map(|s| s.name).chain(["bench"])),
        })
}

/// Builds a scene: the table, the objects and the hands' rest poses.
pub(crate) struct Scene<'a> {
    pub rng: &'a mut Random,
    pub table: f64,
    pub objects: Vec<ObjectSpec>,
}

/// Hand pose in the object frame: above the top, palm down, turned by `yaw`.
pub(crate) fn top(size: [f64; 3], along: f64, yaw: f64) -> Pose {
    rpy([along, 0.0, size[2] / 2.0 + 0.025], 0.0, 0.0, yaw)
}

/// Hand pose in the object frame: on the side facing the demonstrator, fingers pitched down.
pub(crate) fn near(size: [f64; 3]) -> Pose {
    rpy([-size[0] / 2.0 - 0.03, 0.0, 0.0], 0.0, 0.4, 0.0)
}

/// Hand pose in the object frame: on the ±y side (a handle), fingers towards the centre.
pub(crate) fn side(size: [f64; 3], sign: f64, reach: f64) -> Pose {
    rpy(
        [0.0, sign * (size[1] / 2.0 + reach), 0.0],
        0.0,
        0.0,
        -sign * FRAC_PI_2,
    )
}

impl<'a> Scene<'a> {
    pub fn new(rng: &'a mut Random) -> Self {
        let table = rng.uniform(0.75, 0.80);
        Scene {
            rng,
            table,
            objects: Vec::new(),
        }
    }

    /// An object standing on the table at about (x, y).
    pub fn object(
        &mut self,
        name: &str,
        size: [f64; 3],
        x: f64,
        y: f64,
        yaw: f64,
        sites: [Pose; 2],
    ) {
        let pose = at(
            x + self.rng.jitter(0.02),
            y + self.rng.jitter(0.02),
            self.table + size[2] / 2.0,
            yaw + self.rng.jitter(0.1),
        );
        self.objects.push(ObjectSpec {
            name: name.into(),
            size,
            pose,
            rests_on: None,
            sites,
            distractor: false,
        });
    }

    /// An object standing on another at (dx, dy) in the support's frame.
    pub fn on(
        &mut self,
        name: &str,
        size: [f64; 3],
        support: &str,
        dx: f64,
        dy: f64,
        sites: [Pose; 2],
    ) {
        let Some(base) = self.objects.iter().find(|o| o.name == support) else {
            return;
        };
        let local = nalgebra::Point3::new(
            dx + self.rng.jitter(0.01),
            dy + self.rng.jitter(0.01),
            base.size[2] / 2.0 + size[2] / 2.0,
        );
        let p = base.pose * local;
        let yaw = base.pose.rotation.euler_angles().2 + self.rng.jitter(0.1);
        self.objects.push(ObjectSpec {
            name: name.into(),
            size,
            pose: at(p.x, p.y, p.z, yaw),
            rests_on: Some(support.into()),
            sites,
            distractor: false,
        });
    }

    /// A distractor: an object that never moves.
    pub fn distractor(&mut self, name: &str, size: [f64; 3], x: f64, y: f64) {
        let sites = [top(size, 0.0, 0.0), top(size, 0.0, 0.0)];
        self.object(name, size, x, y, 0.0, sites);
        if let Some(last) = self.objects.last_mut() {
            last.distractor = true;
        }
    }

    /// The script, with the hands resting 10 cm above the table near the body.
    pub fn script(self, right: Vec<Act>, left: Vec<Act>) -> Script {
        let rest_height = self.table + 0.10;
        let rest = [
            at(
                0.28 + self.rng.jitter(0.02),
                -0.24 + self.rng.jitter(0.02),
                rest_height,
                0.25,
            ),
            at(
                0.28 + self.rng.jitter(0.02),
                0.24 + self.rng.jitter(0.02),
                rest_height,
                -0.25,
            ),
        ];
        Script {
            table_z: self.table,
            objects: self.objects,
            rest,
            hands: [right, left],
            deadline: None,
            duration: None,
            cut: [None, None],
        }
    }
}

fn on(name: &str) -> Target {
    Target::On(name.into())
}

fn reach(name: &str) -> Act {
    Act::Reach(name.into())
}

/// To the pre-grasp pose only: both hands wait there, then close in together, so that a
/// synchronised grasp is also a synchronised arrival (a hand cannot be seen to wait at an
/// object without holding it).
fn pre_reach(name: &str) -> Act {
    Act::PreReach(name.into())
}

/// Reach, grasp and lift: the start of every pick.
fn pick(name: &str) -> Vec<Act> {
    vec![reach(name), Act::Grasp, Act::Lift(0.05, 0.09)]
}

/// Carry to the target, put down, settle and let go.
fn put(target: Target) -> Vec<Act> {
    vec![
        Act::Carry(target.clone()),
        Act::Place(target),
        Act::Pause(0.05, 0.2),
        Act::Release,
    ]
}

fn seq(parts: Vec<Vec<Act>>) -> Vec<Act> {
    parts.into_iter().flatten().collect()
}

const CUP: [f64; 3] = [0.08, 0.08, 0.10];
const PLATE: [f64; 3] = [0.22, 0.22, 0.02];
const SALT: [f64; 3] = [0.04, 0.04, 0.09];
const KETTLE: [f64; 3] = [0.18, 0.15, 0.22];
const SCREWDRIVER: [f64; 3] = [0.18, 0.03, 0.03];
const TAPE: [f64; 3] = [0.10, 0.10, 0.05];

fn kitchen_distractors(scene: &mut Scene<'_>) {
    scene.distractor("salt", SALT, 0.74, -0.40);
    scene.distractor("kettle", KETTLE, 0.80, 0.42);
}

fn workshop_distractors(scene: &mut Scene<'_>) {
    scene.distractor("screwdriver", SCREWDRIVER, 0.80, -0.42);
    scene.distractor("tape", TAPE, 0.34, 0.46);
}

fn cups(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let cup_sites = [near(CUP), near(CUP)];
    scene.object("cup_1", CUP, 0.45, -0.26, 0.0, cup_sites);
    scene.object("plate_1", PLATE, 0.62, -0.12, 0.0, cup_sites);
    scene.object("cup_2", CUP, 0.45, 0.26, 0.0, cup_sites);
    scene.object("plate_2", PLATE, 0.62, 0.12, 0.0, cup_sites);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.6, 1.2)],
        pick("cup_1"),
        put(on("plate_1")),
        vec![Act::Signal("cup_1_down"), Act::Retreat],
    ]);
    let left = seq(vec![
        vec![Act::Wait("cup_1_down"), Act::Pause(0.0, 0.3)],
        pick("cup_2"),
        put(on("plate_2")),
        vec![Act::Retreat],
    ]);
    scene.script(right, left)
}

const PROFILE: [f64; 3] = [0.30, 0.03, 0.03];
const INK: [f64; 3] = [0.12, 0.12, 0.015];

fn profiles(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = [top(PROFILE, 0.0, FRAC_PI_2), top(PROFILE, 0.0, -FRAC_PI_2)];
    scene.object("profile_b1", PROFILE, 0.45, -0.22, 0.0, sites);
    scene.object("ink_blue", INK, 0.66, -0.32, 0.0, sites);
    scene.object("profile_c", PROFILE, 0.45, 0.22, 0.0, sites);
    scene.object("ink_yellow", INK, 0.66, 0.32, 0.0, sites);
    workshop_distractors(&mut scene);
    let hand = |profile: &str, ink: &str| {
        seq(vec![
            vec![
                Act::Pause(0.5, 1.0),
                pre_reach(profile),
                Act::Barrier("approach"),
                reach(profile),
                Act::Barrier("grasp"),
            ],
            vec![Act::Grasp, Act::Lift(0.05, 0.09)],
            vec![
                Act::Carry(on(ink)),
                Act::Place(on(ink)),
                Act::Pause(0.2, 0.5),
            ],
            vec![Act::Barrier("release"), Act::Release, Act::Retreat],
        ])
    };
    let right = hand("profile_b1", "ink_blue");
    let left = hand("profile_c", "ink_yellow");
    scene.script(right, left)
}

const POT: [f64; 3] = [0.26, 0.26, 0.10];
const COOKER: [f64; 3] = [0.36, 0.36, 0.02];

fn pan_cotransport(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = [side(POT, -1.0, 0.04), side(POT, 1.0, 0.04)];
    scene.object("pan", POT, 0.40, 0.02, 0.0, sites);
    scene.object("cooker", COOKER, 0.70, -0.02, 0.0, sites);
    kitchen_distractors(&mut scene);
    let hand = || {
        vec![
            Act::Pause(0.5, 1.0),
            pre_reach("pan"),
            Act::Barrier("approach"),
            reach("pan"),
            Act::Barrier("grasp"),
            Act::Grasp,
            Act::Together(Joint::Lift(0.06, 0.1)),
            Act::Together(Joint::Carry(on("cooker"))),
            Act::Together(Joint::Place(on("cooker"))),
            Act::Pause(0.1, 0.3),
            Act::Barrier("release"),
            Act::Release,
            Act::Retreat,
        ]
    };
    scene.script(hand(), hand())
}

const BOX: [f64; 3] = [0.34, 0.24, 0.18];
const WORKSTATION: [f64; 3] = [0.50, 0.40, 0.04];

fn box_cotransport(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = [side(BOX, -1.0, 0.03), side(BOX, 1.0, 0.03)];
    scene.object("box", BOX, 0.40, 0.0, 0.0, sites);
    scene.object("workstation", WORKSTATION, 0.78, 0.0, 0.0, sites);
    workshop_distractors(&mut scene);
    let joint = vec![
        Act::Together(Joint::Lift(0.06, 0.1)),
        Act::Together(Joint::Carry(on("workstation"))),
        Act::Together(Joint::Place(on("workstation"))),
    ];
    let right = seq(vec![
        vec![
            Act::Pause(0.4, 0.8),
            reach("box"),
            Act::Grasp,
            Act::Signal("right_grasped"),
        ],
        joint.clone(),
        vec![
            Act::Wait("left_released"),
            Act::Pause(0.3, 0.6),
            Act::Release,
            Act::Retreat,
        ],
    ]);
    let left = seq(vec![
        vec![
            Act::Pause(0.4, 0.8),
            pre_reach("box"),
            Act::Wait("right_grasped"),
        ],
        vec![Act::Pause(0.1, 0.3), reach("box"), Act::Grasp],
        joint,
        vec![
            Act::Pause(0.1, 0.3),
            Act::Release,
            Act::Signal("left_released"),
            Act::Retreat,
        ],
    ]);
    scene.script(right, left)
}

const PAN: [f64; 3] = [0.26, 0.26, 0.08];
const COVER: [f64; 3] = [0.26, 0.26, 0.025];

fn pan_cover(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    // The pan's long handle sticks out on its +y side, towards the left hand.
    scene.object(
        "pan",
        PAN,
        0.42,
        0.30,
        0.0,
        [side(PAN, -1.0, 0.10), side(PAN, 1.0, 0.10)],
    );
    scene.object(
        "cooker",
        COOKER,
        0.66,
        0.06,
        0.0,
        [near(COOKER), near(COOKER)],
    );
    scene.object(
        "cover",
        COVER,
        0.40,
        -0.38,
        0.0,
        [top(COVER, 0.0, 0.0), top(COVER, 0.0, 0.0)],
    );
    scene.distractor("salt", SALT, 0.76, -0.42);
    scene.distractor("ladle", [0.30, 0.06, 0.04], 0.34, 0.52);
    let left = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("pan"),
        vec![Act::Carry(on("cooker")), Act::Place(on("cooker"))],
        vec![
            Act::Signal("pan_down"),
            Act::Wait("cover_on"),
            Act::Pause(0.3, 0.7),
        ],
        vec![Act::Release, Act::Retreat],
    ]);
    let right = seq(vec![
        vec![Act::Wait("pan_down"), Act::Pause(0.2, 0.5)],
        pick("cover"),
        put(on("pan")),
        vec![Act::Signal("cover_on"), Act::Retreat],
    ]);
    scene.script(right, left)
}

const JOINT: [f64; 3] = [0.06, 0.06, 0.06];
const PROFILE_A: [f64; 3] = [0.25, 0.03, 0.03];
const SCALE: [f64; 3] = [0.26, 0.26, 0.04];

fn assembly(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object(
        "joint",
        JOINT,
        0.42,
        0.26,
        0.0,
        [top(JOINT, 0.0, 0.0), top(JOINT, 0.0, 0.0)],
    );
    scene.object(
        "workstation",
        WORKSTATION,
        0.66,
        0.0,
        0.0,
        [near(WORKSTATION), near(WORKSTATION)],
    );
    // Lying along the world y axis; the right hand holds its outer (−y) half.
    scene.object(
        "profile_a",
        PROFILE_A,
        0.44,
        -0.32,
        FRAC_PI_2,
        [
            top(PROFILE_A, -0.06, -FRAC_PI_2),
            top(PROFILE_A, 0.06, -FRAC_PI_2),
        ],
    );
    scene.object("scale", SCALE, 0.60, 0.44, 0.0, [near(SCALE), near(SCALE)]);
    workshop_distractors(&mut scene);
    let fitted = at(0.0, -(JOINT[1] / 2.0 + PROFILE_A[0] / 2.0), 0.0, FRAC_PI_2);
    let joint = vec![
        Act::Together(Joint::Lift(0.05, 0.08)),
        Act::Together(Joint::Carry(on("scale"))),
        Act::Together(Joint::Place(on("scale"))),
    ];
    let left = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("joint"),
        vec![Act::Carry(on("workstation")), Act::Place(on("workstation"))],
        vec![Act::Signal("joint_down"), Act::Wait("assembled")],
        joint.clone(),
        vec![
            Act::Wait("right_released"),
            Act::Pause(0.3, 0.6),
            Act::Release,
            Act::Retreat,
        ],
    ]);
    let right = seq(vec![
        vec![Act::Wait("joint_down"), Act::Pause(0.1, 0.4)],
        pick("profile_a"),
        vec![
            Act::Assemble {
                onto: "joint".into(),
                relative: fitted,
                insert: [0.0, 1.0, 0.0],
            },
            Act::Signal("assembled"),
            Act::Pause(0.2, 0.5),
        ],
        joint,
        vec![
            Act::Pause(0.1, 0.3),
            Act::Release,
            Act::Signal("right_released"),
            Act::Retreat,
        ],
    ]);
    scene.script(right, left)
}

const BOTTLE: [f64; 3] = [0.07, 0.07, 0.25];

fn pour(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object("cup", CUP, 0.46, -0.10, 0.0, [near(CUP), near(CUP)]);
    scene.object(
        "bottle",
        BOTTLE,
        0.47,
        0.06,
        0.0,
        [near(BOTTLE), near(BOTTLE)],
    );
    scene.distractor("salt", SALT, 0.74, -0.40);
    scene.distractor("sugar_bowl", [0.10, 0.10, 0.08], 0.80, 0.44);
    let right = seq(vec![
        vec![
            Act::Pause(0.5, 1.0),
            pre_reach("cup"),
            Act::Barrier("approach"),
            reach("cup"),
            Act::Barrier("grasp"),
        ],
        vec![Act::Grasp, Act::Lift(0.05, 0.08), Act::Signal("cup_up")],
        vec![Act::Wait("bottle_down"), Act::Pause(0.1, 0.3), Act::Drink],
        put(Target::Home),
        vec![Act::Retreat],
    ]);
    let left = seq(vec![
        vec![
            Act::Pause(0.5, 1.0),
            pre_reach("bottle"),
            Act::Barrier("approach"),
            reach("bottle"),
            Act::Barrier("grasp"),
        ],
        vec![Act::Grasp, Act::Lift(0.05, 0.08), Act::Wait("cup_up")],
        vec![Act::Pour("cup".into())],
        put(Target::Table(0.52, 0.34)),
        vec![Act::Signal("bottle_down"), Act::Retreat],
    ]);
    scene.script(right, left)
}

const SPOON: [f64; 3] = [0.15, 0.02, 0.01];

fn stir(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object("cup", CUP, 0.52, 0.12, 0.0, [near(CUP), near(CUP)]);
    scene.object(
        "spoon",
        SPOON,
        0.45,
        -0.26,
        0.0,
        [top(SPOON, -0.04, 0.0), top(SPOON, -0.04, 0.0)],
    );
    kitchen_distractors(&mut scene);
    let left = vec![
        Act::Pause(0.4, 0.9),
        reach("cup"),
        Act::Grasp,
        Act::Signal("cup_held"),
        Act::Wait("spoon_down"),
        Act::Pause(0.2, 0.5),
        Act::Release,
        Act::Retreat,
    ];
    let right = seq(vec![
        vec![Act::Wait("cup_held"), Act::Pause(0.1, 0.4)],
        pick("spoon"),
        vec![Act::Stir("cup".into())],
        put(Target::Table(0.45, -0.24)),
        vec![Act::Signal("spoon_down"), Act::Retreat],
    ]);
    scene.script(right, left)
}

const MUG: [f64; 3] = [0.08, 0.08, 0.10];
const COASTER: [f64; 3] = [0.11, 0.11, 0.01];

fn handover(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object(
        "mug",
        MUG,
        0.46,
        -0.28,
        0.0,
        [side(MUG, -1.0, 0.03), side(MUG, 1.0, 0.03)],
    );
    scene.object(
        "coaster",
        COASTER,
        0.56,
        0.34,
        0.0,
        [near(COASTER), near(COASTER)],
    );
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("mug"),
        vec![
            Act::Carry(Target::Air(0.42, 0.0, 0.20)),
            Act::Signal("offered"),
        ],
        vec![Act::Wait("taken"), Act::Release, Act::Retreat],
    ]);
    let left = seq(vec![
        vec![
            Act::Wait("offered"),
            reach("mug"),
            Act::Grasp,
            Act::Pause(0.15, 0.35),
        ],
        vec![Act::Signal("taken"), Act::Pause(0.15, 0.3)],
        put(on("coaster")),
        vec![Act::Retreat],
    ]);
    scene.script(right, left)
}

const TRAY: [f64; 3] = [0.40, 0.30, 0.02];
const JUG: [f64; 3] = [0.10, 0.10, 0.18];

fn tray(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object("tray", TRAY, 0.48, -0.06, 0.0, [near(TRAY), near(TRAY)]);
    scene.on("mug", MUG, "tray", -0.08, -0.06, [near(MUG), near(MUG)]);
    scene.on("jug", JUG, "tray", 0.08, 0.06, [near(JUG), near(JUG)]);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![
            Act::Pause(0.5, 1.0),
            reach("tray"),
            Act::Grasp,
            Act::Lift(0.04, 0.07),
        ],
        put(Target::Table(0.58, 0.26)),
        vec![Act::Retreat],
    ]);
    let left = vec![Act::Pause(0.5, 1.0)];
    scene.script(right, left)
}

const SPONGE: [f64; 3] = [0.10, 0.07, 0.04];
const BOARD: [f64; 3] = [0.40, 0.30, 0.02];

fn wipe(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    scene.object(
        "sponge",
        SPONGE,
        0.40,
        -0.32,
        0.0,
        [top(SPONGE, 0.0, 0.0), top(SPONGE, 0.0, 0.0)],
    );
    scene.object("board", BOARD, 0.64, -0.04, 0.0, [near(BOARD), near(BOARD)]);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("sponge"),
        vec![Act::Wipe("board".into())],
        put(Target::Home),
        vec![Act::Retreat],
    ]);
    let left = vec![Act::Pause(0.5, 1.0)];
    scene.script(right, left)
}

/// Hand pose in the object frame as the real takes hold a small object: the wrist `reach`
/// metres from the object's centre on the side facing the demonstrator, fingers pitched down.
fn wrist(reach: f64) -> Pose {
    rpy([-reach, 0.0, 0.0], 0.0, 0.4, 0.0)
}

/// A small object's grasp sites (the same for both hands) at a wrist distance drawn in
/// 15–20 cm.
fn wrist_sites(scene: &mut Scene<'_>) -> [Pose; 2] {
    let site = wrist(scene.rng.uniform(0.15, 0.20));
    [site, site]
}

/// Chest height above the table, metres: where the real takes hold objects still.
const CHEST: f64 = 0.30;

fn still_hold(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = wrist_sites(&mut scene);
    scene.object("cup", CUP, 0.48, -0.20, 0.0, sites);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("cup"),
        vec![
            Act::Carry(Target::Air(0.36, -0.10, CHEST)),
            Act::Pause(2.0, 3.5),
        ],
        put(Target::Home),
        vec![Act::Retreat],
    ]);
    let left = vec![Act::Pause(0.5, 1.0)];
    scene.script(right, left)
}

fn in_hand(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = wrist_sites(&mut scene);
    scene.object("mug", MUG, 0.48, -0.20, 0.0, sites);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("mug"),
        vec![
            Act::Carry(Target::Air(0.36, -0.10, CHEST)),
            Act::InHand(3.5, 5.0),
        ],
        put(Target::Home),
        vec![Act::Retreat],
    ]);
    let left = vec![Act::Pause(0.5, 1.0)];
    scene.script(right, left)
}

fn two_hand_still(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    // The real wrists hold a big box about 30 cm from its centre.
    let sites = [side(BOX, -1.0, 0.18), side(BOX, 1.0, 0.18)];
    scene.object("box", BOX, 0.42, 0.0, 0.0, sites);
    scene.object("workstation", WORKSTATION, 0.80, 0.0, 0.0, sites);
    workshop_distractors(&mut scene);
    let hand = |still: bool| {
        let mut acts = vec![
            Act::Pause(0.5, 1.0),
            pre_reach("box"),
            Act::Barrier("approach"),
            reach("box"),
            Act::Barrier("grasp"),
            Act::Grasp,
            Act::Together(Joint::Lift(0.06, 0.1)),
            Act::Together(Joint::Carry(Target::Air(0.40, 0.0, CHEST))),
        ];
        // One hand's pause holds both: the other waits for it at the next joint motion.
        if still {
            acts.push(Act::Pause(2.0, 3.5));
        }
        acts.extend([
            Act::Together(Joint::Carry(on("workstation"))),
            Act::Together(Joint::Place(on("workstation"))),
            Act::Pause(0.1, 0.3),
            Act::Barrier("release"),
            Act::Release,
            Act::Retreat,
        ]);
        acts
    };
    scene.script(hand(true), hand(false))
}

fn rest_beside(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    let sites = wrist_sites(&mut scene);
    scene.object("cup", CUP, 0.46, -0.18, 0.0, sites);
    let sites = wrist_sites(&mut scene);
    scene.object("bottle", BOTTLE, 0.46, 0.18, 0.0, sites);
    scene.object("plate", PLATE, 0.70, -0.10, 0.0, sites);
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![
            Act::Pause(0.3, 0.6),
            Act::RestBeside("cup".into()),
            Act::Signal("resting"),
            Act::Wait("bottle_down"),
            Act::Pause(0.5, 1.0),
        ],
        pick("cup"),
        put(on("plate")),
        vec![Act::Retreat],
    ]);
    let left = seq(vec![
        vec![Act::Wait("resting"), Act::Pause(0.3, 0.6)],
        pick("bottle"),
        put(Target::Table(0.58, 0.32)),
        vec![Act::Signal("bottle_down"), Act::Retreat],
    ]);
    scene.script(right, left)
}

fn long_handover(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    // The handles on either side, the wrists 17 cm from the mug's centre.
    scene.object(
        "mug",
        MUG,
        0.46,
        -0.28,
        0.0,
        [side(MUG, -1.0, 0.13), side(MUG, 1.0, 0.13)],
    );
    scene.object(
        "coaster",
        COASTER,
        0.56,
        0.34,
        0.0,
        [near(COASTER), near(COASTER)],
    );
    kitchen_distractors(&mut scene);
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("mug"),
        vec![
            Act::Carry(Target::Air(0.42, 0.0, 0.20)),
            Act::Signal("offered"),
        ],
        vec![Act::Wait("taken"), Act::Release, Act::Retreat],
    ]);
    // Closing the hand (0.12–0.25 s) and this pause: both hands hold for 1–2 s.
    let left = seq(vec![
        vec![
            Act::Wait("offered"),
            reach("mug"),
            Act::Grasp,
            Act::Pause(0.9, 1.75),
        ],
        vec![Act::Signal("taken"), Act::Pause(0.15, 0.3)],
        put(on("coaster")),
        vec![Act::Retreat],
    ]);
    scene.script(right, left)
}

/// The scene of the cut takes: the cup and the plate on the right, the mug and the coaster
/// (or the bottle) on the left.
fn cut_scene(scene: &mut Scene<'_>, left_object: (&str, [f64; 3])) {
    let sites = wrist_sites(scene);
    scene.object("cup", CUP, 0.46, -0.22, 0.0, sites);
    scene.object("plate", PLATE, 0.68, -0.14, 0.0, sites);
    let sites = wrist_sites(scene);
    scene.object(left_object.0, left_object.1, 0.46, 0.22, 0.0, sites);
    scene.object("coaster", COASTER, 0.66, 0.16, 0.0, sites);
    kitchen_distractors(scene);
}

fn cut_start(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    cut_scene(&mut scene, ("mug", MUG));
    let right = seq(vec![
        vec![Act::Pause(0.3, 0.6)],
        pick("cup"),
        vec![Act::Signal("carrying")],
        put(on("plate")),
        vec![Act::Retreat, Act::Signal("cup_down")],
    ]);
    let left = seq(vec![
        vec![Act::Wait("cup_down"), Act::Pause(0.1, 0.4)],
        pick("mug"),
        put(on("coaster")),
        vec![Act::Retreat],
    ]);
    let mut script = scene.script(right, left);
    // Mid-carry: a carry of the cup lasts 0.5 s or more.
    script.cut[0] = Some(Cut {
        signal: "carrying",
        delay: (0.1, 0.35),
    });
    script
}

fn cut_end(rng: &mut Random) -> Script {
    let mut scene = Scene::new(rng);
    cut_scene(&mut scene, ("bottle", BOTTLE));
    let right = seq(vec![
        vec![Act::Pause(0.5, 1.0)],
        pick("cup"),
        put(on("plate")),
        vec![Act::Retreat, Act::Signal("cup_down")],
    ]);
    let left = seq(vec![
        vec![Act::Wait("cup_down"), Act::Pause(0.1, 0.4)],
        pick("bottle"),
        vec![Act::Signal("carrying")],
        put(on("coaster")),
        vec![Act::Retreat],
    ]);
    let mut script = scene.script(right, left);
    script.cut[1] = Some(Cut {
        signal: "carrying",
        delay: (0.1, 0.35),
    });
    script
}

/// The benchmark script: `objects` small blocks, the right hand moving those on its side of
/// the table and the left hand those on its side, one pick-and-place after another, until
/// `duration` seconds.
pub fn bench(rng: &mut Random, duration: f64, objects: usize) -> Result<Script, SynthError> {
    const BLOCK: [f64; 3] = [0.05, 0.05, 0.05];
    let xs = [0.30, 0.40, 0.50, 0.60, 0.70, 0.80];
    let ys = [0.08, 0.18, 0.28, 0.38, 0.48, 0.58];
    let per_side = xs.len() * ys.len();
    if objects > 2 * (per_side - 2) {
        return Err(SynthError::BadParameter(format!(
            "--objects {objects} is more than the table holds; expected at most {}",
            2 * (per_side - 2)
        )));
    }
    let mut scene = Scene::new(rng);
    let spots = |sign: f64| -> Vec<(f64, f64)> {
        xs.iter()
            .flat_map(|x| ys.iter().map(move |y| (*x, sign * y)))
            .collect()
    };
    // Each side: its objects on the first spots, the rest free.
    // Per side: the spots, the spot each owned object stands on, the owned objects.
    type Side = (Vec<(f64, f64)>, Vec<usize>, Vec<usize>);
    let mut sides: [Side; 2] = [
        (spots(-1.0), Vec::new(), Vec::new()),
        (spots(1.0), Vec::new(), Vec::new()),
    ];
    let sites = [top(BLOCK, 0.0, 0.0), top(BLOCK, 0.0, 0.0)];
    for index in 0..objects {
        let hand = index % 2;
        let slot = index / 2;
        let (x, y) = sides[hand].0[slot];
        let name = format!("object_{:02}", index + 1);
        let pose = at(x, y, scene.table + BLOCK[2] / 2.0, scene.rng.jitter(0.3));
        scene.objects.push(ObjectSpec {
            name,
            size: BLOCK,
            pose,
            rests_on: None,
            sites,
            distractor: false,
        });
        sides[hand].1.push(slot);
        sides[hand].2.push(index);
    }
    let mut hands: [Vec<Act>; 2] = [Vec::new(), Vec::new()];
    // A pick-and-place takes at least about 2.5 s: this many always covers the duration.
    let tasks = (duration / 2.0).ceil() as usize + 2;
    for (hand, acts) in hands.iter_mut().enumerate() {
        let (spots, occupied, owned) = &mut sides[hand];
        acts.push(Act::Pause(0.3, 1.0));
        if owned.is_empty() {
            continue;
        }
        for _ in 0..tasks {
            acts.push(Act::Checkpoint);
            let which = scene.rng.index(owned.len());
            let object = owned[which];
            let from = occupied[which];
            let free: Vec<usize> = (0..spots.len()).filter(|s| !occupied.contains(s)).collect();
            let to = free[scene.rng.index(free.len())];
            occupied[which] = to;
            let (x, y) = spots[to];
            let name = scene.objects[object].name.clone();
            let target = Target::Table(x, y);
            acts.extend(pick(&name));
            acts.extend(put(target));
            acts.push(Act::Retreat);
            acts.push(Act::Pause(0.2, 1.5));
            let _ = from;
        }
    }
    let [right, left] = hands;
    let mut script = scene.script(right, left);
    // A task lasts at most about 5 s: none starts later than this.
    script.deadline = Some((duration - 6.0).max(0.0));
    script.duration = Some(duration);
    Ok(script)
}
