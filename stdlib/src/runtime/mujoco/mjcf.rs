//! The scene of a run as MJCF (MuJoCo's model format), generated with no external assets: two
//! Franka Pandas with Franka Hands, the table, and every object as a free body.
//!
//! - **Arms.** Each link is a body written from the runtime's modified DH table
//!   ([`panda::DH`]): body `i` sits at `RotX(α) · TransX(a) · TransZ(d)` in its parent and turns
//!   about its own z axis, exactly the product [`panda::chain`] takes, so the model's TCP and the
//!   runtime's forward kinematics agree (a test checks it to 1e-6 m). Collision geometry is one
//!   capsule per link along the link's centre line (the segments of the runtime's arm distance
//!   check), with the radii of the real links; the masses are Franka's published ones; the
//!   joints have the Panda's limits; one position servo per joint with the Panda's torque limits.
//!   The controller compensates gravity (`gravcomp`), as Franka's does.
//! - **Hands.** A Franka Hand on each flange (turned −45° about z, as [`panda::hand`]), two
//!   prismatic fingers of 0–0.04 m each (0.08 m stroke), coupled like the real hand's, each
//!   driven by a force motor limited to [`Limits::gripper_force`]; the engine closes them with
//!   the plan's `force_n`. Rubber finger pads with friction and torsional friction.
//! - **Table and objects.** A plane at [`Scene::table_z`]; each object a free body at its first
//!   pose with a [`Shape`]: given, or estimated by [`estimate_shapes`].
//!
//! Collision filtering: the links of one arm never collide with each other (the runtime has no
//! self-collision model either); everything else collides with everything.

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;

use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::super::Arm;
use super::super::panda::{self, DH, FLANGE_D, HAND_TCP_D, HAND_YAW, Limits};
use super::super::pose::Pose;
use super::super::world::{GraspRecord, Object, Robots};

/// The physics time step (s).
pub const TIMESTEP_S: f64 = 0.002;

/// One finger's stroke (m): the Franka Hand opens 0.08 m.
pub const FINGER_STROKE_M: f64 = 0.04;

/// Link masses of joints 1–7 (kg): Franka's published dynamic parameters (the inertial values
/// of `franka_description`'s Panda, from C. Gaz et al., "Dynamic Identification of the Franka
/// Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization",
/// IEEE RA-L 2019).
pub const LINK_MASS_KG: [f64; 7] = [
    4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522,
];

/// The Franka Hand's mass (kg, Franka's datasheet: 0.73 kg) and one finger's (kg).
pub const HAND_MASS_KG: f64 = 0.73;
/// See [`HAND_MASS_KG`].
pub const FINGER_MASS_KG: f64 = 0.015;

/// Collision radii of the links of joints 1–7 (m): the FER's housings are about 12 cm across at
/// the shoulder and elbow and 9 cm at the wrist.
pub const LINK_RADIUS_M: [f64; 7] = [0.06, 0.06, 0.06, 0.055, 0.05, 0.045, 0.045];

/// Joint torque limits (N·m): Franka's datasheet (87 N·m joints 1–4, 12 N·m joints 5–7).
pub const TORQUE_LIMIT_NM: [f64; 7] = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];

/// Position gains of the joint servos (N·m/rad) and their damping (N·m·s/rad): the gains of
/// MuJoCo Menagerie's Panda model.
pub const JOINT_KP: [f64; 7] = [4500.0, 4500.0, 3500.0, 3500.0, 2000.0, 2000.0, 2000.0];
/// See [`JOINT_KP`].
pub const JOINT_KV: [f64; 7] = [450.0, 450.0, 350.0, 350.0, 200.0, 200.0, 200.0];

/// Friction of the finger pads (sliding, torsional, rolling): rubber on most materials.
pub const PAD_FRICTION: [f64; 3] = [1.0, 0.02, 0.0001];

/// The hand's palm below the flange: the fingers' base (m, Franka's 0.0584).
pub const FINGER_BASE_M: f64 = 0.0584;
/// Half the pad's extent along the fingers (m): the pads reach from 2 cm above the TCP to
/// 5 mm below it.
pub const PAD_HALF_LENGTH_M: f64 = 0.0125;
/// The pad's centre relative to the TCP along the hand's z (m); see [`PAD_HALF_LENGTH_M`].
pub const PAD_CENTRE_M: f64 = -0.0075;
/// Half the pad's thickness (m) and width (m).
pub const PAD_HALF_THICKNESS_M: f64 = 0.004;
/// See [`PAD_HALF_THICKNESS_M`].
pub const PAD_HALF_WIDTH_M: f64 = 0.01;

/// The density estimated objects are given (kg/m³: between wood and filled plastic ware).
pub const ESTIMATED_DENSITY: f64 = 400.0;
/// The friction of objects and of the table (sliding).
pub const OBJECT_FRICTION: f64 = 0.8;

/// The solid of an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// A box of these half extents (m) along the object's x, y, z.
    Box {
        /// Half extents (m).
        half_m: [f64; 3],
    },
    /// A cylinder about the object's z axis.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Half its height (m).
        half_height_m: f64,
    },
}

/// What physics needs to know of an object: its solid, where the solid's centre is in the
/// object's frame, its mass and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// The solid.
    pub solid: Solid,
    /// The solid's centre in the object's frame (m).
    pub centre_m: [f64; 3],
    /// Mass (kg).
    pub mass_kg: f64,
    /// Sliding friction.
    pub friction: f64,
    /// True when [`estimate_shapes`] made it up (the printout says so).
    pub estimated: bool,
}

impl Shape {
    /// The solid's half extents along the object's axes (a cylinder's bounding box).
    pub fn half_extents(&self) -> [f64; 3] {
        match self.solid {
            Solid::Box { half_m } => half_m,
            Solid::Cylinder {
                radius_m,
                half_height_m,
            } => [radius_m, radius_m, half_height_m],
        }
    }

    /// The world's axis-aligned bounds of the solid at `pose`: (lowest, highest) corner.
    pub fn world_bounds(&self, pose: &Pose) -> ([f64; 3], [f64; 3]) {
        let half = self.half_extents();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for corner in 0..8 {
            let sign = |bit: usize| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
            let local = Point3::new(
                self.centre_m[0] + sign(0) * half[0],
                self.centre_m[1] + sign(1) * half[1],
                self.centre_m[2] + sign(2) * half[2],
            );
            let world = pose * local;
            for axis in 0..3 {
                lo[axis] = lo[axis].min(world[axis]);
                hi[axis] = hi[axis].max(world[axis]);
            }
        }
        (lo, hi)
    }
}

/// Everything physics simulates: the robots, the table, the objects.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Where the arms stand and how they start.
    pub robots: Robots,
    /// The table top's height (m).
    pub table_z: f64,
    /// Every object: its name, first pose and shape, in the world's order.
    pub objects: Vec<(String, Pose, Shape)>,
}

/// The smallest half height an estimated object gets (m).
const MIN_HALF_M: f64 = 0.005;
/// An estimated object without grasps is a box of this half extent (m).
const DEFAULT_HALF_M: f64 = 0.025;
/// An object no hand grasps extends this far about its origin across (m).
const SUPPORT_HALF_M: f64 = 0.05;
/// An estimated object extends this far about each grasp's TCP across the fingers (m).
const AROUND_TCP_M: f64 = 0.015;

/// The table's height when the world does not say: the robots' bases (the compiler stands them
/// on the table, the lowest object's centre), but at least 5 mm under every object's centre, so
/// that the lowest object has a body to stand on: the lowest objects are mostly flat (a board, a
/// coaster, a marker), and a table guessed too low makes them thick, so that what is put on
/// them lands too high and is pushed up into the hand.
pub fn table_height(robots: &Robots, objects: &[(String, Object)]) -> f64 {
    let base = robots.bases[0]
        .translation
        .vector
        .z
        .min(robots.bases[1].translation.vector.z);
    objects
        .iter()
        .map(|(_, object)| object.pose.translation.vector.z - MIN_HALF_M)
        .fold(base, f64::min)
}

/// Estimates a box for every object from what the run knows (the world has no shapes):
///
/// - across each grasp's fingers (the object axis closest to the TCP's y, the fingers' line)
///   the box is the grasp's width wide about the TCP, so the fingers close on its faces where
///   the kinematic world says they do;
/// - along the other axes it reaches at least [`AROUND_TCP_M`] beyond every grasp's TCP (and
///   2.5 cm from the origin in any case), so that the pads meet it;
/// - downwards (the object axis closest to the world's −z) it reaches the support under it:
///   the highest estimated object below whose footprint holds its origin, else the table, so it
///   stands where it stood. An object's origin is its centre, so an object no grasp touches
///   reaches as far above it (a coaster is as thin as it stands high).
///
/// The mass is the box's volume × [`ESTIMATED_DENSITY`] within 0.05–1.5 kg. Objects are taken
/// lowest first (supports before what stands on them); the result is in the input's order.
pub fn estimate_shapes(
    objects: &[(String, Object)],
    grasps: &[GraspRecord],
    table_z: f64,
) -> Vec<Shape> {
    shapes_of(objects, grasps, table_z, &BTreeMap::new(), &[])
}

/// The member of a unity that stands lowest, the one the others rest on, with its pose
/// (`pose_of` gives a member's); `None` when no member has a pose.
pub fn lowest_member(
    members: &[String],
    pose_of: impl Fn(&str) -> Option<Pose>,
) -> Option<(&String, Pose)> {
    members
        .iter()
        .filter_map(|member| pose_of(member).map(|pose| (member, pose)))
        .min_by(|a, b| {
            a.1.translation
                .vector
                .z
                .total_cmp(&b.1.translation.vector.z)
        })
}

/// A box of `size_m` (its full extents along the object's x, y, z) about the object's origin,
/// as a manifest or the generator gives it; without a mass, [`ESTIMATED_DENSITY`]'s (within
/// 0.05–1.5 kg).
pub fn given_box(size_m: [f64; 3], mass_kg: Option<f64>) -> Shape {
    let half = size_m.map(|extent| (extent / 2.0).max(MIN_HALF_M / 5.0));
    let volume = 8.0 * half[0] * half[1] * half[2];
    Shape {
        solid: Solid::Box { half_m: half },
        centre_m: [0.0; 3],
        mass_kg: mass_kg.unwrap_or_else(|| (volume * ESTIMATED_DENSITY).clamp(0.05, 1.5)),
        friction: OBJECT_FRICTION,
        estimated: false,
    }
}

/// The table's height when some shapes are known: the lowest bottom of a known object (it
/// stands on the table), and at least [`MIN_HALF_M`] under every other object's origin;
/// without known shapes, [`table_height`]'s guess.
pub fn table_of(
    robots: &Robots,
    objects: &[(String, Object)],
    known: &BTreeMap<String, Shape>,
) -> f64 {
    let bottoms: Vec<f64> = objects
        .iter()
        .filter_map(|(name, object)| {
            known
                .get(name)
                .map(|shape| shape.world_bounds(&object.pose).0[2])
        })
        .collect();
    match bottoms.iter().copied().reduce(f64::min) {
        Some(lowest) => objects
            .iter()
            .filter(|(name, _)| !known.contains_key(name))
            .map(|(_, object)| object.pose.translation.vector.z - MIN_HALF_M)
            .fold(lowest, f64::min),
        None => table_height(robots, objects),
    }
}

/// [`estimate_shapes`] where the shapes in `known` (by object name) are given: those are
/// taken as they are, and the others estimated around them. For each of `unities` (a name and
/// its members), the lowest member is what the others stand on (a tray): its footprint reaches
/// under every other member.
pub fn shapes_of(
    objects: &[(String, Object)],
    grasps: &[GraspRecord],
    table_z: f64,
    known: &BTreeMap<String, Shape>,
    unities: &[(String, Vec<String>)],
) -> Vec<Shape> {
    let pose_of = |name: &str| {
        objects
            .iter()
            .find(|(object, _)| object == name)
            .map(|(_, object)| object.pose)
    };
    // Per supporting member, the origins of what stands on it.
    let mut carried: BTreeMap<&str, Vec<Point3<f64>>> = BTreeMap::new();
    let mut passengers: Vec<&str> = Vec::new();
    for (_, members) in unities {
        if let Some((support, _)) = lowest_member(members, pose_of) {
            for member in members.iter().filter(|member| *member != support) {
                passengers.push(member);
                if let Some(pose) = pose_of(member) {
                    carried
                        .entry(support.as_str())
                        .or_default()
                        .push(Point3::from(pose.translation.vector));
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..objects.len()).collect();
    order.sort_by(|&a, &b| {
        let z = |i: usize| objects[i].1.pose.translation.vector.z;
        z(a).total_cmp(&z(b)).then(a.cmp(&b))
    });
    let mut shapes: Vec<Option<Shape>> = vec![None; objects.len()];
    for &index in &order {
        let (name, object) = &objects[index];
        if let Some(shape) = known.get(name) {
            shapes[index] = Some(*shape);
            continue;
        }
        let pose = object.pose;
        // An object no hand grasps is mostly a support (a plate, a coaster, a board): wider,
        // so that what is put on it off its centre does not tip over its edge. Not what rides
        // on a tray: the fingers that take the tray's edge must not meet it.
        let grasped = grasps.iter().any(|grasp| &grasp.object == name);
        let around = if grasped || passengers.contains(&name.as_str()) {
            DEFAULT_HALF_M
        } else {
            SUPPORT_HALF_M
        };
        let mut lo = [-around; 3];
        let mut hi = [around; 3];
        // Vertically, an object no hand grasps is as high above its origin as below it (the
        // origin is its centre): a flat marker or coaster is no 5 cm cube, and what is put on
        // it must not land 2 cm too high. A grasped one reaches as high as its grasps say.
        let up = pose.rotation.inverse() * Vector3::z();
        let vertical = dominant_axis(&up);
        if up[vertical].abs() > 0.9 && !grasped {
            let drop = ((pose.translation.vector.z
                - support_under(&order, &shapes, objects, &pose, table_z))
                / up[vertical].abs())
            .max(MIN_HALF_M);
            lo[vertical] = -drop;
            hi[vertical] = drop;
        }
        let mut closing: [Option<(f64, f64)>; 3] = [None; 3];
        for grasp in grasps.iter().filter(|grasp| &grasp.object == name) {
            let p = grasp.tcp_in_object.translation.vector;
            let across = grasp.tcp_in_object.rotation * Vector3::y();
            let axis = dominant_axis(&across);
            let half_width = (grasp.width_m / 2.0).max(MIN_HALF_M);
            let span = (p[axis] - half_width, p[axis] + half_width);
            closing[axis] = Some(match closing[axis] {
                Some((a, b)) => (a.min(span.0), b.max(span.1)),
                None => span,
            });
            for other in (0..3).filter(|&other| other != axis) {
                lo[other] = lo[other].min(p[other] - AROUND_TCP_M);
                hi[other] = hi[other].max(p[other] + AROUND_TCP_M);
            }
        }
        for axis in 0..3 {
            if let Some((a, b)) = closing[axis] {
                lo[axis] = a;
                hi[axis] = b;
            }
        }
        // Under what stands on it, across (not where the fingers close, nor vertically).
        for point in carried.get(name.as_str()).into_iter().flatten() {
            let p = pose.inverse_transform_point(point);
            for axis in (0..3).filter(|&axis| axis != vertical && closing[axis].is_none()) {
                lo[axis] = lo[axis].min(p[axis] - AROUND_TCP_M);
                hi[axis] = hi[axis].max(p[axis] + AROUND_TCP_M);
            }
        }
        // Down to the support, along the object axis nearest the world's vertical.
        if up[vertical].abs() > 0.9 && closing[vertical].is_none() {
            let origin = pose.translation.vector;
            let support = support_under(&order, &shapes, objects, &pose, table_z);
            let drop = ((origin.z - support) / up[vertical].abs()).max(MIN_HALF_M);
            if up[vertical] > 0.0 {
                lo[vertical] = -drop;
                hi[vertical] = hi[vertical].max(MIN_HALF_M - drop);
            } else {
                hi[vertical] = drop;
                lo[vertical] = lo[vertical].min(drop - MIN_HALF_M);
            }
        }
        let half = [0, 1, 2].map(|axis| ((hi[axis] - lo[axis]) / 2.0).max(MIN_HALF_M));
        let centre = [0, 1, 2].map(|axis| (hi[axis] + lo[axis]) / 2.0);
        let volume = 8.0 * half[0] * half[1] * half[2];
        shapes[index] = Some(Shape {
            solid: Solid::Box { half_m: half },
            centre_m: centre,
            mass_kg: (volume * ESTIMATED_DENSITY).clamp(0.05, 1.5),
            friction: OBJECT_FRICTION,
            estimated: true,
        });
    }
    shapes
        .into_iter()
        .map(|shape| {
            shape.unwrap_or(Shape {
                solid: Solid::Box {
                    half_m: [DEFAULT_HALF_M; 3],
                },
                centre_m: [0.0; 3],
                mass_kg: 0.05,
                friction: OBJECT_FRICTION,
                estimated: true,
            })
        })
        .collect()
}

/// The top of what stands under the origin of `pose`: the highest estimated object whose
/// footprint holds it and whose top is below it, else the table.
fn support_under(
    order: &[usize],
    shapes: &[Option<Shape>],
    objects: &[(String, Object)],
    pose: &Pose,
    table_z: f64,
) -> f64 {
    let origin = pose.translation.vector;
    order
        .iter()
        .filter_map(|&other| shapes[other].map(|shape| (other, shape)))
        .filter_map(|(other, shape)| {
            let (low, high) = shape.world_bounds(&objects[other].1.pose);
            let under = origin.x >= low[0]
                && origin.x <= high[0]
                && origin.y >= low[1]
                && origin.y <= high[1]
                && high[2] < origin.z - MIN_HALF_M;
            under.then_some(high[2])
        })
        .fold(table_z, f64::max)
}

/// The index of the largest component of `v` in magnitude (the first of equals).
fn dominant_axis(v: &Vector3<f64>) -> usize {
    let mut best = 0;
    for axis in 1..3 {
        if v[axis].abs() > v[best].abs() {
            best = axis;
        }
    }
    best
}

/// What a geom of the model belongs to, for the rules about contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Owner {
    /// The table.
    Table,
    /// A link of an arm: 0 the base, 1–7 the links of joints 1–7, 8 the hand.
    Link(Arm, usize),
    /// A finger of an arm (0 or 1), pad or body.
    Finger(Arm, usize),
    /// The object of this index in [`Scene::objects`].
    Object(usize),
}

/// The generated model: its MJCF text and the owner of every named geom.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The MJCF document.
    pub xml: String,
    /// Every geom's name with its owner, in the document's order.
    pub geoms: Vec<(String, Owner)>,
}

/// The prefix of an arm's names in the model.
pub fn prefix(arm: Arm) -> &'static str {
    match arm {
        Arm::X => "arm_x_",
        Arm::Y => "arm_y_",
    }
}

/// The name of an arm's joint `j` (0–6) in the model.
pub fn joint_name(arm: Arm, j: usize) -> String {
    format!("{}joint{}", prefix(arm), j + 1)
}

/// The name of an arm's finger joint `f` (0 or 1).
pub fn finger_joint_name(arm: Arm, f: usize) -> String {
    format!("{}finger_joint{}", prefix(arm), f + 1)
}

/// The name of the site at an arm's TCP.
pub fn tcp_site_name(arm: Arm) -> String {
    format!("{}tcp", prefix(arm))
}

/// The body name of the object of index `k` (recordings' names are not trusted in XML).
pub fn object_body_name(k: usize) -> String {
    format!("object_{k}")
}

/// Fixed-point text of a number, so the document is the same on every machine.
fn num(x: f64) -> String {
    let text = format!("{x:.9}");
    let trimmed = text.trim_end_matches('0').trim_end_matches('.');
    match trimmed {
        "" | "-" | "-0" => "0".to_owned(),
        other => other.to_owned(),
    }
}

fn vec3(v: [f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

fn quat(q: &UnitQuaternion<f64>) -> String {
    format!("{} {} {} {}", num(q.w), num(q.i), num(q.j), num(q.k))
}

/// The MJCF text of a scene and the owner of every geom.
pub fn scene_xml(scene: &Scene) -> Model {
    let mut xml = String::new();
    let mut geoms = Vec::new();
    let limits = Limits::PANDA;
    let _ = writeln!(xml, "<mujoco model=\"duet\">");
    let _ = writeln!(
        xml,
        "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"true\"/>"
    );
    // An elliptic friction cone with a high impedance ratio keeps grasps from creeping.
    let _ = writeln!(
        xml,
        "  <option timestep=\"{}\" integrator=\"implicitfast\" cone=\"elliptic\" impratio=\"10\"/>",
        num(TIMESTEP_S)
    );
    let _ = writeln!(xml, "  <worldbody>");
    let _ = writeln!(
        xml,
        "    <geom name=\"table\" type=\"plane\" pos=\"0 0 {}\" size=\"5 5 0.1\" friction=\"{} 0.005 0.0001\" contype=\"4\" conaffinity=\"7\"/>",
        num(scene.table_z),
        num(OBJECT_FRICTION)
    );
    geoms.push(("table".to_owned(), Owner::Table));
    for arm in Arm::BOTH {
        write_arm(&mut xml, &mut geoms, arm, scene.robots.base(arm), &limits);
    }
    for (k, (_, pose, shape)) in scene.objects.iter().enumerate() {
        let name = object_body_name(k);
        let _ = writeln!(
            xml,
            "    <body name=\"{name}\" pos=\"{}\" quat=\"{}\">",
            vec3(pose.translation.vector.into()),
            quat(&pose.rotation)
        );
        let _ = writeln!(xml, "      <freejoint name=\"{name}_free\"/>");
        let (kind, size) = match shape.solid {
            Solid::Box { half_m } => ("box", vec3(half_m)),
            Solid::Cylinder {
                radius_m,
                half_height_m,
            } => (
                "cylinder",
                format!("{} {}", num(radius_m), num(half_height_m)),
            ),
        };
        let _ = writeln!(
            xml,
            "      <geom name=\"{name}\" type=\"{kind}\" size=\"{size}\" pos=\"{}\" mass=\"{}\" friction=\"{} 0.005 0.0001\" condim=\"4\" contype=\"4\" conaffinity=\"7\"/>",
            vec3(shape.centre_m),
            num(shape.mass_kg),
            num(shape.friction)
        );
        geoms.push((name, Owner::Object(k)));
        let _ = writeln!(xml, "    </body>");
    }
    let _ = writeln!(xml, "  </worldbody>");
    // The real hand's fingers are coupled by its mechanism: each moves as the other does.
    let _ = writeln!(xml, "  <equality>");
    for arm in Arm::BOTH {
        let _ = writeln!(
            xml,
            "    <joint joint1=\"{}\" joint2=\"{}\" polycoef=\"0 1 0 0 0\" solref=\"0.005 1\"/>",
            finger_joint_name(arm, 1),
            finger_joint_name(arm, 0)
        );
    }
    let _ = writeln!(xml, "  </equality>");
    let _ = writeln!(xml, "  <actuator>");
    for arm in Arm::BOTH {
        for j in 0..7 {
            // force = kp·(ctrl − q) − kv·q̇; the engine puts the reference velocity into ctrl.
            let _ = writeln!(
                xml,
                "    <general name=\"{0}\" joint=\"{0}\" gaintype=\"fixed\" biastype=\"affine\" gainprm=\"{1}\" biasprm=\"0 -{1} -{2}\" forcerange=\"-{3} {3}\"/>",
                joint_name(arm, j),
                num(JOINT_KP[j]),
                num(JOINT_KV[j]),
                num(TORQUE_LIMIT_NM[j])
            );
        }
        for f in 0..2 {
            let _ = writeln!(
                xml,
                "    <motor name=\"{0}\" joint=\"{0}\" ctrlrange=\"-{1} {1}\"/>",
                finger_joint_name(arm, f),
                num(limits.gripper_force)
            );
        }
    }
    let _ = writeln!(xml, "  </actuator>");
    let _ = writeln!(xml, "</mujoco>");
    Model { xml, geoms }
}

/// One arm: the base, seven links, the hand with its fingers and the TCP site.
fn write_arm(
    xml: &mut String,
    geoms: &mut Vec<(String, Owner)>,
    arm: Arm,
    base: &Pose,
    limits: &Limits,
) {
    let p = prefix(arm);
    // Arm x's geoms collide with arm y's and with the world, never with arm x's own.
    let (contype, conaffinity) = match arm {
        Arm::X => (1, 6),
        Arm::Y => (2, 5),
    };
    let filter = format!("contype=\"{contype}\" conaffinity=\"{conaffinity}\"");
    let _ = writeln!(
        xml,
        "    <body name=\"{p}base\" pos=\"{}\" quat=\"{}\">",
        vec3(base.translation.vector.into()),
        quat(&base.rotation)
    );
    let shoulder = DH[0].1;
    let _ = writeln!(
        xml,
        "      <geom name=\"{p}link0\" type=\"capsule\" fromto=\"0 0 0 0 0 {}\" size=\"{}\" {filter}/>",
        num(shoulder - LINK_RADIUS_M[0]),
        num(LINK_RADIUS_M[0])
    );
    geoms.push((format!("{p}link0"), Owner::Link(arm, 0)));
    let mut indent = String::from("      ");
    for (i, &(a, d, alpha)) in DH.iter().enumerate() {
        // Body i at RotX(α)·TransX(a)·TransZ(d) in its parent, turning about its z.
        let (sa, ca) = alpha.sin_cos();
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
        let _ = writeln!(
            xml,
            "{indent}<body name=\"{p}link{}\" pos=\"{}\" quat=\"{}\" gravcomp=\"1\">",
            i + 1,
            vec3([a, -sa * d, ca * d]),
            quat(&rotation)
        );
        indent.push_str("  ");
        let _ = writeln!(
            xml,
            "{indent}<joint name=\"{}\" type=\"hinge\" axis=\"0 0 1\" range=\"{} {}\" armature=\"0.1\" damping=\"1\"/>",
            joint_name(arm, i),
            num(limits.q_min[i]),
            num(limits.q_max[i])
        );
        // The link runs from this joint's origin to the next one's (the flange after joint 7).
        let next = match DH.get(i + 1) {
            Some(&(a, d, alpha)) => {
                let (sa, ca) = alpha.sin_cos();
                [a, -sa * d, ca * d]
            }
            None => [0.0, 0.0, FLANGE_D],
        };
        let length = (next[0].powi(2) + next[1].powi(2) + next[2].powi(2)).sqrt();
        let name = format!("{p}link{}", i + 1);
        if length < 1e-9 {
            let _ = writeln!(
                xml,
                "{indent}<geom name=\"{name}\" type=\"sphere\" size=\"{}\" mass=\"{}\" {filter}/>",
                num(LINK_RADIUS_M[i]),
                num(LINK_MASS_KG[i])
            );
        } else {
            let _ = writeln!(
                xml,
                "{indent}<geom name=\"{name}\" type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" mass=\"{}\" {filter}/>",
                vec3(next),
                num(LINK_RADIUS_M[i]),
                num(LINK_MASS_KG[i])
            );
        }
        geoms.push((name, Owner::Link(arm, i + 1)));
    }
    // The hand on the flange.
    let hand = panda::hand();
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), HAND_YAW);
    let _ = writeln!(
        xml,
        "{indent}<body name=\"{p}hand\" pos=\"0 0 {}\" quat=\"{}\" gravcomp=\"1\">",
        num(FLANGE_D),
        quat(&yaw)
    );
    indent.push_str("  ");
    let _ = writeln!(
        xml,
        "{indent}<geom name=\"{p}hand\" type=\"box\" size=\"0.03 0.1 {half}\" pos=\"0 0 {half}\" mass=\"{}\" {filter}/>",
        num(HAND_MASS_KG),
        half = num(FINGER_BASE_M / 2.0)
    );
    geoms.push((format!("{p}hand"), Owner::Link(arm, 8)));
    let _ = writeln!(
        xml,
        "{indent}<site name=\"{}\" pos=\"0 0 {}\" size=\"0.005\"/>",
        tcp_site_name(arm),
        num(hand.translation.vector.z)
    );
    let pad_z = HAND_TCP_D + PAD_CENTRE_M - FINGER_BASE_M;
    let stem_top = pad_z - PAD_HALF_LENGTH_M;
    for f in 0..2 {
        // Finger 1 opens along the hand's +y, finger 2 (turned a half turn) along −y; at 0 the
        // pads touch.
        let rotation = if f == 0 {
            UnitQuaternion::identity()
        } else {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 2.0 * FRAC_PI_2)
        };
        let _ = writeln!(
            xml,
            "{indent}<body name=\"{p}finger{}\" pos=\"0 0 {}\" quat=\"{}\" gravcomp=\"1\">",
            f + 1,
            num(FINGER_BASE_M),
            quat(&rotation)
        );
        let inner = format!("{indent}  ");
        let _ = writeln!(
            xml,
            "{inner}<joint name=\"{}\" type=\"slide\" axis=\"0 1 0\" range=\"0 {}\" armature=\"0.01\" damping=\"2\"/>",
            finger_joint_name(arm, f),
            num(FINGER_STROKE_M)
        );
        let pad = format!("{p}finger{}_pad", f + 1);
        let _ = writeln!(
            xml,
            "{inner}<geom name=\"{pad}\" type=\"box\" size=\"{} {} {}\" pos=\"0 {} {}\" mass=\"{}\" friction=\"{} {} {}\" condim=\"4\" {filter}/>",
            num(PAD_HALF_WIDTH_M),
            num(PAD_HALF_THICKNESS_M),
            num(PAD_HALF_LENGTH_M),
            num(PAD_HALF_THICKNESS_M),
            num(pad_z),
            num(FINGER_MASS_KG / 2.0),
            num(PAD_FRICTION[0]),
            num(PAD_FRICTION[1]),
            num(PAD_FRICTION[2])
        );
        geoms.push((pad, Owner::Finger(arm, f)));
        // The finger behind the pad, set back 4 mm so that only the pad grips.
        let body = format!("{p}finger{}", f + 1);
        let _ = writeln!(
            xml,
            "{inner}<geom name=\"{body}\" type=\"box\" size=\"{} 0.006 {}\" pos=\"0 {} {}\" mass=\"{}\" {filter}/>",
            num(PAD_HALF_WIDTH_M),
            num(stem_top / 2.0),
            num(2.0 * PAD_HALF_THICKNESS_M + 0.006 + 0.004),
            num(stem_top / 2.0),
            num(FINGER_MASS_KG / 2.0)
        );
        geoms.push((body, Owner::Finger(arm, f)));
        let _ = writeln!(xml, "{indent}</body>");
    }
    indent.truncate(indent.len() - 2);
    let _ = writeln!(xml, "{indent}</body>");
    for _ in 0..7 {
        indent.truncate(indent.len() - 2);
        let _ = writeln!(xml, "{indent}</body>");
    }
    let _ = writeln!(xml, "    </body>");
}

/// The scene of a world: the objects with `shapes` (one per object, in order), the table at
/// `table_z`.
pub fn scene(
    robots: &Robots,
    objects: &[(String, Object)],
    shapes: &[Shape],
    table_z: f64,
) -> Scene {
    Scene {
        robots: *robots,
        table_z,
        objects: objects
            .iter()
            .zip(shapes)
            .map(|((name, object), shape)| (name.clone(), object.pose, *shape))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::pose::parse_pose;

    fn object(text: &str) -> Object {
        Object::at(parse_pose(text).unwrap())
    }

    #[test]
    fn an_object_without_grasps_stands_on_the_table() {
        let objects = vec![("cup".to_owned(), object("0.5;0;0.80;0;0;0;1"))];
        let shapes = estimate_shapes(&objects, &[], 0.75);
        let (lo, hi) = shapes[0].world_bounds(&objects[0].1.pose);
        assert!((lo[2] - 0.75).abs() < 1e-9, "bottom at {}", lo[2]);
        assert!(hi[2] > 0.80, "top at {}", hi[2]);
    }

    #[test]
    fn a_grasped_object_spans_the_fingers_and_the_tcp() {
        // TCP 7 cm behind the centre, fingers closing along the object's y.
        let objects = vec![("cup".to_owned(), object("0.5;0;0.80;0;0;0;1"))];
        let grasp = GraspRecord {
            arm: Arm::X,
            object: "cup".into(),
            at_s: 1.0,
            tcp_in_object: parse_pose("-0.07;0;0;1;0;0;0").unwrap(),
            width_m: 0.04,
        };
        let shape = estimate_shapes(&objects, &[grasp], 0.75)[0];
        let half = shape.half_extents();
        assert!(
            (2.0 * half[1] - 0.04).abs() < 1e-9,
            "width {}",
            2.0 * half[1]
        );
        assert!(shape.centre_m[0] - half[0] <= -0.07 - AROUND_TCP_M + 1e-9);
    }

    #[test]
    fn a_stacked_object_stands_on_the_one_below() {
        let objects = vec![
            ("plate".to_owned(), object("0.5;0;0.76;0;0;0;1")),
            ("cup".to_owned(), object("0.5;0;0.82;0;0;0;1")),
        ];
        let shapes = estimate_shapes(&objects, &[], 0.75);
        let (_, plate_top) = shapes[0].world_bounds(&objects[0].1.pose);
        let (cup_bottom, _) = shapes[1].world_bounds(&objects[1].1.pose);
        assert!((cup_bottom[2] - plate_top[2]).abs() < 1e-9);
    }

    #[test]
    fn the_document_names_every_geom_once() {
        let objects = vec![("cup".to_owned(), object("0.5;0;0.80;0;0;0;1"))];
        let shapes = estimate_shapes(&objects, &[], 0.75);
        let model = scene_xml(&scene(&Robots::default(), &objects, &shapes, 0.0));
        let mut names: Vec<&str> = model.geoms.iter().map(|(n, _)| n.as_str()).collect();
        names.sort_unstable();
        let before = names.len();
        names.dedup();
        assert_eq!(before, names.len());
        assert_eq!(model.xml.matches("<geom ").count(), before);
        assert_eq!(
            model.xml.matches("<body ").count(),
            model.xml.matches("</body>").count()
        );
    }
}
