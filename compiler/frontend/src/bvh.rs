//! BVH (Biovision Hierarchy) reader: skeletons and rigid bodies from mocap and hand-tracking
//! tools, one file or a folder of files that share one clock.
//!
//! # Layout as read
//!
//! ```text
//! HIERARCHY
//! ROOT WRIST                      one or more ROOTs, each a tree of joints
//! {
//!     OFFSET 0.0 0.0 0.0          the joint's origin in its parent's frame
//!     CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
//!     JOINT INDEX_MCP
//!     {
//!         OFFSET -1.07 0.26 -0.01
//!         CHANNELS 3 Yrotation Xrotation Zrotation
//!         End Site                a leaf: an OFFSET only, no channels
//!         {
//!             OFFSET 0.0 0.0 -0.3
//!         }
//!     }
//! }
//! MOTION
//! Frames: 4000
//! Frame Time: 0.008333334
//! 1.137 3.518 2.831 -24.46 -0.81 1.09 …    one line per frame: every channel, in hierarchy order
//! ```
//!
//! Tokens are separated by any whitespace; a joint's name is the rest of its `ROOT`/`JOINT`
//! line. `CHANNELS n` is followed by `n` names among `Xposition`, `Yposition`, `Zposition`,
//! `Xrotation`, `Yrotation`, `Zrotation` (any count, any order, any letter case). Every
//! `ROOT` and `JOINT` needs an `OFFSET`. Blank lines between frames are skipped; the number of
//! frame lines must be the `Frames:` count.
//!
//! # Poses
//!
//! Forward kinematics, per frame: `global(joint) = global(parent) · T(offset + position
//! channels) · R`, where `R = R_c1(a1) · R_c2(a2) · …` multiplies the rotation channels in the
//! order written (intrinsic rotations, degrees). Each ROOT is an entity whose pose is the
//! root's global pose; joints named in the manifest's `[bvh] joints` ([`ReadOptions::joints`])
//! are entities too, posed by the same kinematics.
//!
//! # Units, frame and clock
//!
//! * BVH does not state its length unit. It comes from the manifest's `[units] length`;
//!   without it the reader guesses from the bones (the median non-zero `OFFSET` of the
//!   joints and end sites under the roots): a hand's bones (names with thumb, index, middle,
//!   ring, pinky, finger) are about 1–5 cm, a body's about 5–50 cm, and the unit among m, dm,
//!   cm, mm that puts the median nearest the middle of that range is chosen, with a warning
//!   that says how to set it. A take without any bone (root-only objects) is read as metres,
//!   with a warning.
//! * BVH is Y-up by convention. Poses are turned to Duet's Z-up like Motive's
//!   ([`crate::motive::y_up_to_z_up`], `C`: `x' = x, y' = -z, z' = y`): positions become
//!   `C·p` and rotations `C·R·Cᵀ`, so a body's own axes are re-expressed the same way (a root
//!   with zero rotation channels has the identity orientation in Duet too).
//! * `Frame Time` sets the clock: frame `k` is at `k · frame_time` seconds.
//!
//! # Takes
//!
//! * One file ([`read`]): each ROOT is an entity named by the ROOT's name.
//! * A folder of `*.bvh` files ([`read_folder`], e.g. ManipNet's `rightHand.bvh`,
//!   `leftHand.bvh`, `cup1.bvh`): a file with one ROOT is an entity named by the file's name
//!   without `.bvh` (ManipNet's hand roots are all named `WRIST`); a file with several ROOTs
//!   names them by their ROOT names. All files must have the same frame count and frame time;
//!   they share one unit (guessed from all their bones). Other files in the folder are
//!   ignored and counted in a note.
//! * A `[bvh] joints` entry is a joint name, or `entity/joint` when the name occurs in more
//!   than one skeleton of the take (`rightHand/INDEX_MCP`). The entity takes that text as its
//!   name.
//!
//! # Limits
//!
//! Nothing is allocated from the `Frames:` count: values are stored as the lines are read, so
//! memory is bounded by the file's size. The hierarchy is parsed without recursion, so deep
//! nesting cannot overflow the stack.

use duet_ir::{EntityId, Recording, RecordingBuilder, SourceFormat, TimeSource};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::kit::Folder;
use crate::{LengthUnit, Place, ReadError, ReadOptions};

/// A joint the manifest's `[bvh] joints` asks for, with where it was asked (for errors).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointRequest {
    /// `joint` or `entity/joint`.
    pub name: String,
    /// The manifest that asks for it.
    pub file: String,
    /// The manifest line.
    pub line: u64,
}

/// Two frame times closer than this (relative) are the same clock.
const FRAME_TIME_TOLERANCE: f64 = 1e-6;

/// Words in joint names that mark a hand skeleton (lowercase).
const FINGER_WORDS: &[&str] = &[
    "thumb", "index", "middle", "ring", "pinky", "little", "finger", "phalan", "knuckle",
];

/// Typical bone length (metres) of a hand skeleton: the geometric middle of 1–5 cm.
const HAND_BONE_M: f64 = 0.022;
/// Typical bone length (metres) of a body skeleton: the geometric middle of 5–50 cm.
const BODY_BONE_M: f64 = 0.158;

/// The units a guess chooses among, largest first.
const GUESSABLE_UNITS: [LengthUnit; 4] = [
    LengthUnit::Metres,
    LengthUnit::Decimetres,
    LengthUnit::Centimetres,
    LengthUnit::Millimetres,
];

/// A channel of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Channel {
    Position(usize),
    Rotation(usize),
}

impl Channel {
    fn parse(token: &str) -> Option<Channel> {
        let lower = token.to_ascii_lowercase();
        let axis = match lower.as_bytes().first()? {
            b'x' => 0,
            b'y' => 1,
            b'z' => 2,
            _ => return None,
        };
        match &lower[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Channel::Position(axis) => ["Xposition", "Yposition", "Zposition"][axis],
            Channel::Rotation(axis) => ["Xrotation", "Yrotation", "Zrotation"][axis],
        }
    }
}

/// A ROOT or JOINT.
#[derive(Debug)]
struct Joint {
    name: String,
    parent: Option<usize>,
    line: u64,
    offset: Option<[f64; 3]>,
    channels: Vec<Channel>,
    /// Index of the joint's first channel on a frame line.
    first_channel: usize,
}

/// One parsed file.
#[derive(Debug)]
struct Parsed {
    file: String,
    joints: Vec<Joint>,
    roots: Vec<usize>,
    /// Non-zero offsets of joints and end sites below a root, in the file's unit.
    bones: Vec<f64>,
    channel_count: usize,
    frames: usize,
    frames_line: u64,
    frame_time: f64,
    frame_time_line: u64,
    /// `frames × channel_count` values, frame after frame.
    values: Vec<f64>,
}

impl Parsed {
    fn looks_like_a_hand(&self) -> bool {
        let below_roots: Vec<&Joint> = self.joints.iter().filter(|j| j.parent.is_some()).collect();
        let fingers = below_roots
            .iter()
            .filter(|joint| {
                let lower = joint.name.to_ascii_lowercase();
                FINGER_WORDS.iter().any(|word| lower.contains(word))
            })
            .count();
        !below_roots.is_empty() && 2 * fingers >= below_roots.len()
    }
}

/// The lines of a file, 1-based, without their terminators.
struct Lines<'a> {
    bytes: &'a [u8],
    position: usize,
    line: u64,
}

impl<'a> Lines<'a> {
    fn next_line(&mut self) -> Option<(u64, &'a [u8])> {
        if self.position >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.position..];
        let end = memchr::memchr(b'\n', rest).unwrap_or(rest.len());
        self.position += (end + 1).min(rest.len());
        self.line += 1;
        let text = &rest[..end];
        Some((self.line, text.strip_suffix(b"\r").unwrap_or(text)))
    }

    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.position)
    }
}

/// Whitespace-separated tokens of the hierarchy, with their lines.
struct Tokens<'a> {
    lines: Lines<'a>,
    current: Vec<&'a [u8]>,
    next_index: usize,
    line: u64,
}

impl<'a> Tokens<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Tokens {
            lines: Lines {
                bytes,
                position: 0,
                line: 0,
            },
            current: Vec::new(),
            next_index: 0,
            line: 0,
        }
    }

    fn next(&mut self) -> Option<(u64, String)> {
        while self.next_index >= self.current.len() {
            let (line, text) = self.lines.next_line()?;
            self.line = line;
            self.current = text
                .split(|byte| byte.is_ascii_whitespace())
                .filter(|token| !token.is_empty())
                .collect();
            self.next_index = 0;
        }
        let token = self.current[self.next_index];
        self.next_index += 1;
        Some((self.line, String::from_utf8_lossy(token).into_owned()))
    }

    /// The tokens left on the current line (consumed).
    fn rest_of_line(&mut self) -> Vec<String> {
        let rest = self.current[self.next_index.min(self.current.len())..]
            .iter()
            .map(|token| String::from_utf8_lossy(token).into_owned())
            .collect();
        self.next_index = self.current.len();
        rest
    }
}

fn shown(token: &str) -> String {
    let mut text: String = token.chars().take(40).collect();
    if token.chars().count() > 40 {
        text.push('…');
    }
    text.escape_debug().to_string()
}

fn number(
    file: &str,
    line: u64,
    token: Option<(u64, String)>,
    what: &str,
) -> Result<f64, ReadError> {
    let Some((token_line, token)) = token else {
        return Err(ReadError::new(
            file,
            Place::Line(line),
            format!("the file ends before {what}"),
        )
        .expected("a number"));
    };
    match token.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(ReadError::new(
            file,
            Place::Line(token_line),
            format!("{what} '{}' is not a finite number", shown(&token)),
        )
        .expected("a finite decimal number")),
        Err(_) => Err(ReadError::new(
            file,
            Place::Line(token_line),
            format!("{what}: '{}' is not a number", shown(&token)),
        )
        .expected("a decimal number")),
    }
}

/// Parses one BVH file: hierarchy and motion values.
fn parse(file: &str, bytes: &[u8]) -> Result<Parsed, ReadError> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let mut tokens = Tokens::new(bytes);
    let not_bvh = "a BVH file: HIERARCHY, ROOT joints, then MOTION with Frames: and Frame Time:";
    match tokens.next() {
        None => {
            return Err(ReadError::new(file, Place::File, "the file is empty").expected(not_bvh));
        }
        Some((_, token)) if token.eq_ignore_ascii_case("HIERARCHY") => {}
        Some((line, token)) => {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                format!(
                    "the file starts with '{}', not HIERARCHY: it is not BVH",
                    shown(&token)
                ),
            )
            .expected(not_bvh));
        }
    }

    let mut joints: Vec<Joint> = Vec::new();
    let mut roots = Vec::new();
    let mut bones = Vec::new();
    let mut channel_count = 0usize;
    // Open braces: a joint's body, or an end site's (None).
    let mut open: Vec<Option<usize>> = Vec::new();
    let unclosed = |open: &[Option<usize>], joints: &[Joint]| -> String {
        match open.iter().rev().find_map(|entry| *entry) {
            Some(joint) => format!(
                "joint '{}' (line {}) is not closed",
                joints[joint].name, joints[joint].line
            ),
            None => "an End Site is not closed".to_owned(),
        }
    };
    let motion_line = loop {
        let Some((line, token)) = tokens.next() else {
            let message = if open.is_empty() {
                "the file ends without a MOTION section".to_owned()
            } else {
                format!(
                    "the file ends inside the hierarchy: {}",
                    unclosed(&open, &joints)
                )
            };
            return Err(
                ReadError::new(file, Place::Line(tokens.line.max(1)), message)
                    .expected("'}' for every '{', then MOTION, Frames: and Frame Time:"),
            );
        };
        let keyword = token.to_ascii_uppercase();
        match keyword.as_str() {
            "ROOT" | "JOINT" => {
                let parent = match (keyword.as_str(), open.last()) {
                    ("ROOT", None) => None,
                    ("JOINT", Some(Some(parent))) => Some(*parent),
                    ("ROOT", Some(_)) => {
                        return Err(ReadError::new(
                            file,
                            Place::Line(line),
                            format!("ROOT inside a joint: {}", unclosed(&open, &joints)),
                        )
                        .expected("'}' to close the joint before the next ROOT"));
                    }
                    _ => {
                        return Err(ReadError::new(
                            file,
                            Place::Line(line),
                            "JOINT outside a ROOT or JOINT body",
                        )
                        .expected("JOINT between the braces of a ROOT or JOINT"));
                    }
                };
                let mut words = tokens.rest_of_line();
                let brace_on_line = words.last().is_some_and(|word| word == "{");
                if brace_on_line {
                    words.pop();
                }
                let name = words.join(" ");
                if name.is_empty() {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        format!("{keyword} without a name"),
                    )
                    .expected(format!("{keyword} <name>")));
                }
                if !brace_on_line {
                    expect_brace(file, &mut tokens, line, &name)?;
                }
                let index = joints.len();
                joints.push(Joint {
                    name,
                    parent,
                    line,
                    offset: None,
                    channels: Vec::new(),
                    first_channel: channel_count,
                });
                if parent.is_none() {
                    roots.push(index);
                }
                open.push(Some(index));
            }
            "END" => {
                if !matches!(open.last(), Some(Some(_))) {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        "End Site outside a ROOT or JOINT body",
                    )
                    .expected("End Site between the braces of a joint"));
                }
                let words = tokens.rest_of_line();
                let brace_on_line = words.last().is_some_and(|word| word == "{");
                if !words
                    .first()
                    .is_some_and(|word| word.eq_ignore_ascii_case("Site"))
                {
                    return Err(
                        ReadError::new(file, Place::Line(line), "'End' without 'Site'")
                            .expected("End Site"),
                    );
                }
                if !brace_on_line {
                    expect_brace(file, &mut tokens, line, "End Site")?;
                }
                open.push(None);
            }
            "OFFSET" => {
                let mut offset = [0.0; 3];
                for (axis, slot) in offset.iter_mut().enumerate() {
                    *slot = number(
                        file,
                        line,
                        tokens.next(),
                        &format!("OFFSET {}", ["X", "Y", "Z"][axis]),
                    )?;
                }
                let length = Vector3::from(offset).norm();
                match open.last() {
                    Some(Some(joint)) => {
                        let joint = &mut joints[*joint];
                        if joint.offset.is_some() {
                            return Err(ReadError::new(
                                file,
                                Place::Line(line),
                                format!("a second OFFSET for joint '{}'", joint.name),
                            )
                            .expected("one OFFSET per joint"));
                        }
                        joint.offset = Some(offset);
                        if joint.parent.is_some() && length > 0.0 {
                            bones.push(length);
                        }
                    }
                    Some(None) => {
                        if length > 0.0 {
                            bones.push(length);
                        }
                    }
                    None => {
                        return Err(ReadError::new(
                            file,
                            Place::Line(line),
                            "OFFSET outside a joint",
                        )
                        .expected("OFFSET between the braces of a joint"));
                    }
                }
            }
            "CHANNELS" => {
                let Some(Some(joint)) = open.last().copied() else {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        "CHANNELS outside a ROOT or JOINT body",
                    )
                    .expected("CHANNELS between the braces of a ROOT or JOINT"));
                };
                let count = match tokens.next() {
                    Some((_, text)) => text.parse::<usize>().map_err(|_| {
                        ReadError::new(
                            file,
                            Place::Line(line),
                            format!("CHANNELS count '{}' is not a whole number", shown(&text)),
                        )
                        .expected("CHANNELS <count> <names…>, e.g. CHANNELS 3 Zrotation Xrotation Yrotation")
                    })?,
                    None => {
                        return Err(ReadError::new(file, Place::Line(line), "the file ends after CHANNELS")
                            .expected("CHANNELS <count> <names…>"));
                    }
                };
                if !joints[joint].channels.is_empty()
                    || joints[joint].first_channel != channel_count
                {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        format!("a second CHANNELS for joint '{}'", joints[joint].name),
                    )
                    .expected("one CHANNELS line per joint, before its child joints"));
                }
                for _ in 0..count {
                    let Some((channel_line, name)) = tokens.next() else {
                        return Err(ReadError::new(
                            file,
                            Place::Line(line),
                            format!("the file ends before the {count} channel names"),
                        )
                        .expected("CHANNELS <count> <names…>"));
                    };
                    let channel = Channel::parse(&name).ok_or_else(|| {
                        ReadError::new(
                            file,
                            Place::Line(channel_line),
                            format!(
                                "unknown channel '{}' of joint '{}' (CHANNELS {count} at line {line})",
                                shown(&name),
                                joints[joint].name
                            ),
                        )
                        .expected("Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation, as many as the count")
                    })?;
                    joints[joint].channels.push(channel);
                }
                channel_count += count;
            }
            "}" => match open.pop() {
                Some(Some(joint)) if joints[joint].offset.is_none() => {
                    return Err(ReadError::new(
                        file,
                        Place::Line(joints[joint].line),
                        format!("joint '{}' has no OFFSET", joints[joint].name),
                    )
                    .expected("OFFSET x y z in every ROOT and JOINT"));
                }
                Some(_) => {}
                None => {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        "'}' without a matching '{'",
                    )
                    .expected("ROOT, JOINT or MOTION"));
                }
            },
            "MOTION" => {
                if !open.is_empty() {
                    return Err(ReadError::new(
                        file,
                        Place::Line(line),
                        format!("MOTION inside the hierarchy: {}", unclosed(&open, &joints)),
                    )
                    .expected("'}' for every '{' before MOTION"));
                }
                break line;
            }
            _ => {
                return Err(ReadError::new(
                    file,
                    Place::Line(line),
                    format!("unexpected '{}' in the hierarchy", shown(&token)),
                )
                .expected(if open.is_empty() {
                    "ROOT or MOTION"
                } else {
                    "OFFSET, CHANNELS, JOINT, End Site or '}'"
                }));
            }
        }
    };
    if roots.is_empty() {
        return Err(
            ReadError::new(file, Place::Line(motion_line), "the hierarchy has no ROOT")
                .expected("ROOT <name> { OFFSET … CHANNELS … } before MOTION"),
        );
    }
    if channel_count == 0 {
        return Err(ReadError::new(
            file,
            Place::Line(motion_line),
            "no joint has CHANNELS: there is no motion to read",
        )
        .expected("CHANNELS in at least the ROOT"));
    }
    if !tokens.rest_of_line().is_empty() {
        return Err(ReadError::new(
            file,
            Place::Line(motion_line),
            "text after MOTION on its line",
        )
        .expected("MOTION alone on its line"));
    }

    // MOTION header: `Frames: n` and `Frame Time: t`, one per line.
    let (frames_line, frames_text) =
        header_value(file, &mut tokens, &["frames:"], "Frames: <count>")?;
    let frames = frames_text.parse::<usize>().map_err(|_| {
        ReadError::new(
            file,
            Place::Line(frames_line),
            format!("Frames: '{}' is not a whole number", shown(&frames_text)),
        )
        .expected("Frames: <count>, e.g. Frames: 4000")
    })?;
    let (frame_time_line, frame_time_text) = header_value(
        file,
        &mut tokens,
        &["frame", "time:"],
        "Frame Time: <seconds>",
    )?;
    let frame_time = match frame_time_text.parse::<f64>() {
        Ok(value) if value.is_finite() && value > 0.0 => value,
        _ => {
            return Err(ReadError::new(
                file,
                Place::Line(frame_time_line),
                format!(
                    "Frame Time '{}' is not a positive number of seconds",
                    shown(&frame_time_text)
                ),
            )
            .expected("Frame Time: <seconds>, e.g. Frame Time: 0.008333"));
        }
    };

    // Frame lines. Each value takes at least two bytes (a digit and a separator), so the
    // bytes left bound what is reserved, whatever `Frames:` claims.
    let mut lines = tokens.lines;
    let reserve = frames
        .saturating_mul(channel_count)
        .min(lines.remaining() / 2 + 1);
    let mut values: Vec<f64> = Vec::with_capacity(reserve);
    let mut frame_lines = 0usize;
    while let Some((line, text)) = lines.next_line() {
        if text.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        if frame_lines == frames {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                format!("a frame line beyond the {frames} frames that Frames: (line {frames_line}) declares"),
            )
            .expected(format!("exactly {frames} frame lines")));
        }
        frame_lines += 1;
        let mut count = 0usize;
        for token in text
            .split(|byte| byte.is_ascii_whitespace())
            .filter(|token| !token.is_empty())
        {
            if count == channel_count {
                let found = text
                    .split(|byte| byte.is_ascii_whitespace())
                    .filter(|token| !token.is_empty())
                    .count();
                return Err(ReadError::new(
                    file,
                    Place::Line(line),
                    format!("the frame line has {found} values"),
                )
                .expected(format!(
                    "{channel_count} values, one per channel of the hierarchy"
                )));
            }
            let label = || channel_label(&joints, count);
            let text = String::from_utf8_lossy(token);
            let value = match text.parse::<f64>() {
                Ok(value) if value.is_finite() => value,
                Ok(_) => {
                    return Err(ReadError::new(
                        file,
                        Place::Field {
                            line,
                            column: label(),
                        },
                        format!("'{}' is not a finite number", shown(&text)),
                    )
                    .expected("a finite decimal number"));
                }
                Err(_) => {
                    return Err(ReadError::new(
                        file,
                        Place::Field {
                            line,
                            column: label(),
                        },
                        format!("'{}' is not a number", shown(&text)),
                    )
                    .expected("a decimal number"));
                }
            };
            values.push(value);
            count += 1;
        }
        if count < channel_count {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line,
                    column: channel_label(&joints, count),
                },
                format!("the frame line ends after {count} values"),
            )
            .expected(format!(
                "{channel_count} values, one per channel of the hierarchy"
            )));
        }
    }
    if frame_lines != frames {
        return Err(ReadError::new(
            file,
            Place::Line(frames_line),
            format!("Frames: {frames}, but the file has {frame_lines} frame lines"),
        )
        .expected("as many frame lines as Frames: says"));
    }
    if frames == 0 {
        return Err(
            ReadError::new(file, Place::Line(frames_line), "the file has no frames")
                .expected("Frames: 1 or more, and a line of values per frame"),
        );
    }
    Ok(Parsed {
        file: file.to_owned(),
        joints,
        roots,
        bones,
        channel_count,
        frames,
        frames_line,
        frame_time,
        frame_time_line,
        values,
    })
}

fn channel_label(joints: &[Joint], index: usize) -> String {
    for joint in joints {
        if index >= joint.first_channel && index < joint.first_channel + joint.channels.len() {
            return format!(
                "{} {}",
                joint.name,
                joint.channels[index - joint.first_channel].name()
            );
        }
    }
    format!("channel {}", index + 1)
}

fn expect_brace(
    file: &str,
    tokens: &mut Tokens<'_>,
    line: u64,
    what: &str,
) -> Result<(), ReadError> {
    match tokens.next() {
        Some((_, token)) if token == "{" => Ok(()),
        Some((found_line, token)) => Err(ReadError::new(
            file,
            Place::Line(found_line),
            format!("'{}' after '{what}' (line {line}), not '{{'", shown(&token)),
        )
        .expected(format!("'{{' to open '{what}'"))),
        None => Err(ReadError::new(
            file,
            Place::Line(line),
            format!("the file ends after '{what}'"),
        )
        .expected(format!("'{{' to open '{what}'"))),
    }
}

/// A MOTION header line: `words` (lowercase), then one value, alone on a line.
fn header_value(
    file: &str,
    tokens: &mut Tokens<'_>,
    words: &[&str],
    shape: &str,
) -> Result<(u64, String), ReadError> {
    let mut line = tokens.line.max(1);
    for word in words {
        match tokens.next() {
            Some((found_line, token)) if token.eq_ignore_ascii_case(word) => line = found_line,
            Some((found_line, token)) => {
                return Err(ReadError::new(
                    file,
                    Place::Line(found_line),
                    format!("'{}' where the MOTION header needs {shape}", shown(&token)),
                )
                .expected(shape.to_owned()));
            }
            None => {
                return Err(ReadError::new(
                    file,
                    Place::Line(line),
                    format!("the file ends before {shape}"),
                )
                .expected(shape.to_owned()));
            }
        }
    }
    let value = match tokens.next() {
        Some((value_line, value)) if value_line == line => value,
        _ => {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                format!("no value after {}", words.join(" ")),
            )
            .expected(shape.to_owned()));
        }
    };
    if !tokens.rest_of_line().is_empty() {
        return Err(
            ReadError::new(file, Place::Line(line), format!("text after {shape}"))
                .expected(format!("{shape} alone on its line")),
        );
    }
    Ok((line, value))
}

/// An entity to pose: a joint of a file, and the entity's name.
#[derive(Debug)]
struct Target {
    file: usize,
    joint: usize,
    name: String,
}

/// Reads one BVH file: each ROOT is an entity named by its ROOT name (see the module
/// documentation for poses, units and the clock).
pub fn read(file: &str, bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let parsed = parse(file, bytes)?;
    let mut targets = Vec::new();
    for &root in &parsed.roots {
        let name = parsed.joints[root].name.clone();
        if let Some(other) = targets.iter().find(|target: &&Target| target.name == name) {
            return Err(ReadError::new(
                file,
                Place::Line(parsed.joints[root].line),
                format!(
                    "a second ROOT named '{name}' (the first is at line {})",
                    parsed.joints[other.joint].line
                ),
            )
            .expected("ROOTs with different names: each is an entity"));
        }
        targets.push(Target {
            file: 0,
            joint: root,
            name,
        });
    }
    build(file, &[parsed], targets, options, 0)
}

/// Whether a file name is a BVH file's (`*.bvh`, any letter case).
pub fn is_bvh_name(name: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".bvh")
}

/// Reads a folder of BVH files that share one clock: a file with one ROOT is an entity named
/// by the file's name without `.bvh`; a file with several ROOTs names them by their ROOT names.
pub fn read_folder(folder: &dyn Folder, options: &ReadOptions) -> Result<Recording, ReadError> {
    let display = folder.display();
    let io_error = |path: &str, error: std::io::Error| {
        ReadError::error(
            duet_ir::Code::Io,
            path,
            Place::File,
            format!("cannot read: {error}"),
        )
    };
    let names = folder
        .list("")
        .map_err(|error| io_error(&display, error))?
        .unwrap_or_default();
    let total = names.len();
    let mut names: Vec<String> = names.into_iter().filter(|name| is_bvh_name(name)).collect();
    names.sort();
    if names.is_empty() {
        return Err(
            ReadError::new(display, Place::File, "the folder holds no .bvh files").expected(
                "a folder of BVH files that share one clock (rightHand.bvh, leftHand.bvh, cup.bvh)",
            ),
        );
    }
    let ignored = total - names.len();
    let mut files = Vec::with_capacity(names.len());
    for name in &names {
        let path = joined(&display, name);
        let bytes = folder
            .read("", name)
            .map_err(|error| io_error(&path, error))?;
        files.push(parse(&path, &bytes)?);
    }
    let first = &files[0];
    for other in &files[1..] {
        if other.frames != first.frames {
            return Err(ReadError::new(
                &other.file,
                Place::Line(other.frames_line),
                format!(
                    "Frames: {}, but {} has Frames: {}",
                    other.frames, first.file, first.frames
                ),
            )
            .expected("the same frame count in every file of one take (they share one clock)"));
        }
        if ((other.frame_time - first.frame_time) / first.frame_time).abs() > FRAME_TIME_TOLERANCE {
            return Err(ReadError::new(
                &other.file,
                Place::Line(other.frame_time_line),
                format!(
                    "Frame Time {} s, but {} has {} s",
                    other.frame_time, first.file, first.frame_time
                ),
            )
            .expected("the same Frame Time in every file of one take (they share one clock)"));
        }
    }
    let mut targets: Vec<Target> = Vec::new();
    for (index, (parsed, name)) in files.iter().zip(&names).enumerate() {
        let stem = &name[..name.len() - ".bvh".len()];
        for &root in &parsed.roots {
            let entity = if parsed.roots.len() == 1 {
                stem.to_owned()
            } else {
                parsed.joints[root].name.clone()
            };
            if let Some(other) = targets.iter().find(|target| target.name == entity) {
                return Err(ReadError::new(
                    &parsed.file,
                    Place::Line(parsed.joints[root].line),
                    format!(
                        "ROOT '{}' would be the entity '{entity}', which {} already is",
                        parsed.joints[root].name, files[other.file].file
                    ),
                )
                .expected("entity names that differ across the files of a take"));
            }
            targets.push(Target {
                file: index,
                joint: root,
                name: entity,
            });
        }
    }
    build(&display, &files, targets, options, ignored)
}

fn joined(base: &str, name: &str) -> String {
    let base = base.trim_end_matches(['/', '\\']);
    if base.is_empty() {
        name.to_owned()
    } else {
        format!("{base}/{name}")
    }
}

/// The root entity of the skeleton a joint belongs to.
fn root_entity<'a>(targets: &'a [Target], files: &[Parsed], file: usize, joint: usize) -> &'a str {
    let joints = &files[file].joints;
    let mut root = joint;
    while let Some(parent) = joints[root].parent {
        root = parent;
    }
    targets
        .iter()
        .find(|target| target.file == file && target.joint == root)
        .map_or("", |target| target.name.as_str())
}

/// The joint a `[bvh] joints` entry names.
fn resolve(
    request: &JointRequest,
    files: &[Parsed],
    roots: &[Target],
) -> Result<Target, ReadError> {
    let mut every_name: Vec<String> = Vec::new();
    let mut matches: Vec<(usize, usize, String)> = Vec::new();
    let (entity, joint_name) = match request.name.rsplit_once('/') {
        Some((entity, joint)) => (Some(entity), joint),
        None => (None, request.name.as_str()),
    };
    for (file, parsed) in files.iter().enumerate() {
        for (joint, candidate) in parsed.joints.iter().enumerate() {
            let owner = root_entity(roots, files, file, joint);
            let qualified = format!("{owner}/{}", candidate.name);
            if candidate.name == joint_name && entity.is_none_or(|entity| entity == owner) {
                matches.push((file, joint, qualified.clone()));
            }
            every_name.push(candidate.name.clone());
            every_name.push(qualified);
        }
    }
    let error = |message: String| ReadError::new(&request.file, Place::Line(request.line), message);
    match matches.len() {
        1 => {
            let (file, joint, _) = matches.remove(0);
            Ok(Target {
                file,
                joint,
                name: request.name.clone(),
            })
        }
        0 => {
            every_name.sort();
            every_name.dedup();
            let closest =
                crate::suggest::ranked(&request.name, every_name.iter().map(String::as_str), 3);
            let closest: Vec<String> = closest.iter().map(|name| format!("'{name}'")).collect();
            Err(error(format!(
                "[bvh] joints: '{}' is not a joint of the recording",
                request.name
            ))
            .expected(format!(
                "a joint name or entity/joint; the closest are {}",
                closest.join(", ")
            )))
        }
        _ => {
            let names: Vec<&str> = matches.iter().map(|(_, _, name)| name.as_str()).collect();
            Err(error(format!(
                "[bvh] joints: '{}' is a joint of several skeletons",
                request.name
            ))
            .expected(format!("one of {} (entity/joint)", names.join(", "))))
        }
    }
}

/// The unit a take's bones suggest: the median non-zero offset, read as a hand's bones when
/// most joint names are finger names, else a body's.
fn guess_unit(files: &[Parsed]) -> Option<(LengthUnit, f64, bool)> {
    let mut bones: Vec<f64> = files
        .iter()
        .flat_map(|parsed| parsed.bones.iter().copied())
        .collect();
    if bones.is_empty() {
        return None;
    }
    bones.sort_by(f64::total_cmp);
    let median = bones[bones.len() / 2];
    let skeletons: Vec<&Parsed> = files
        .iter()
        .filter(|parsed| !parsed.bones.is_empty())
        .collect();
    let hands = skeletons
        .iter()
        .filter(|parsed| parsed.looks_like_a_hand())
        .count();
    let hand = 2 * hands >= skeletons.len();
    let typical = if hand { HAND_BONE_M } else { BODY_BONE_M };
    let unit = GUESSABLE_UNITS
        .iter()
        .copied()
        .min_by(|a, b| {
            let distance = |unit: &LengthUnit| (median * unit.metres() / typical).ln().abs();
            distance(a).total_cmp(&distance(b))
        })
        .unwrap_or(LengthUnit::Metres);
    Some((unit, median, hand))
}

fn axis(index: usize) -> nalgebra::Unit<Vector3<f64>> {
    match index {
        0 => Vector3::x_axis(),
        1 => Vector3::y_axis(),
        _ => Vector3::z_axis(),
    }
}

/// Forward kinematics of every file, the targets' poses pushed into one recording.
fn build(
    take: &str,
    files: &[Parsed],
    mut targets: Vec<Target>,
    options: &ReadOptions,
    ignored_files: usize,
) -> Result<Recording, ReadError> {
    let root_count = targets.len();
    for request in &options.joints {
        let target = resolve(request, files, &targets[..root_count])?;
        if targets.iter().any(|existing| existing.name == target.name) {
            return Err(ReadError::new(
                &request.file,
                Place::Line(request.line),
                format!(
                    "[bvh] joints: '{}' is already an entity of the recording",
                    request.name
                ),
            )
            .expected("each joint once, and not a name of a ROOT's entity"));
        }
        targets.push(target);
    }

    let mut builder = RecordingBuilder::new();
    let (unit, unit_origin) = match options.length_unit {
        Some(unit) => (unit, "from the manifest".to_owned()),
        None => match guess_unit(files) {
            Some((unit, median, hand)) => {
                builder.warn(format!(
                    "BVH does not state its length unit: guessed {} from the bones (median bone {median:.4} units = {:.1} cm, plausible for a {}); if that is wrong, set [units] length = \"m\", \"dm\", \"cm\" or \"mm\" in the manifest",
                    unit.name(),
                    median * unit.metres() * 100.0,
                    if hand { "hand" } else { "body" }
                ));
                (unit, "guessed from the bones".to_owned())
            }
            None => {
                builder.warn(
                    "BVH does not state its length unit and no skeleton has bones to guess it from: read as metres; set [units] length in the manifest if that is wrong",
                );
                (LengthUnit::Metres, "assumed".to_owned())
            }
        },
    };
    let scale = unit.metres();
    let conversion = crate::motive::y_up_to_z_up();
    let ids: Vec<EntityId> = targets
        .iter()
        .map(|target| builder.entity(&target.name))
        .collect();
    let frame_time = files[0].frame_time;
    for (index, parsed) in files.iter().enumerate() {
        let mine: Vec<(usize, EntityId)> = targets
            .iter()
            .zip(&ids)
            .filter(|(target, _)| target.file == index)
            .map(|(target, id)| (target.joint, *id))
            .collect();
        // Only the targets and their ancestors need poses.
        let mut needed = vec![false; parsed.joints.len()];
        for &(joint, _) in &mine {
            let mut cursor = Some(joint);
            while let Some(joint) = cursor {
                needed[joint] = true;
                cursor = parsed.joints[joint].parent;
            }
        }
        let mut globals = vec![Isometry3::identity(); parsed.joints.len()];
        let mut frame_line = parsed.frame_time_line;
        for (frame, row) in parsed.values.chunks_exact(parsed.channel_count).enumerate() {
            frame_line += 1;
            for (joint_index, joint) in parsed.joints.iter().enumerate() {
                if !needed[joint_index] {
                    continue;
                }
                let mut translation = Vector3::from(joint.offset.unwrap_or_default());
                let mut rotation = UnitQuaternion::identity();
                for (slot, channel) in joint.channels.iter().enumerate() {
                    let value = row[joint.first_channel + slot];
                    match *channel {
                        Channel::Position(axis) => translation[axis] += value,
                        Channel::Rotation(index) => {
                            rotation *=
                                UnitQuaternion::from_axis_angle(&axis(index), value.to_radians());
                        }
                    }
                }
                let local =
                    Isometry3::from_parts(Translation3::from(translation * scale), rotation);
                globals[joint_index] = match joint.parent {
                    Some(parent) => globals[parent] * local,
                    None => local,
                };
            }
            for &(joint, id) in &mine {
                let global = &globals[joint];
                let position = conversion * global.translation.vector;
                let rotation = conversion * global.rotation * conversion.inverse();
                if !(position.iter().all(|v| v.is_finite())
                    && rotation.coords.iter().all(|v| v.is_finite()))
                {
                    return Err(ReadError::new(
                        &parsed.file,
                        Place::Line(frame_line),
                        format!(
                            "frame {} gives joint '{}' a pose that is not finite (values too large)",
                            frame + 1,
                            parsed.joints[joint].name
                        ),
                    )
                    .expected("positions and angles of a real motion"));
                }
                builder.push(
                    id,
                    frame as f64 * frame_time,
                    Isometry3::from_parts(Translation3::from(position), rotation),
                );
            }
        }
    }

    let rate = 1.0 / frame_time;
    for parsed in files {
        let roots: Vec<&str> = parsed
            .roots
            .iter()
            .map(|&root| parsed.joints[root].name.as_str())
            .collect();
        builder.note(format!(
            "{}: ROOT {} ({} joint{}, {} channels)",
            parsed.file,
            roots.join(", "),
            parsed.joints.len(),
            if parsed.joints.len() == 1 { "" } else { "s" },
            parsed.channel_count
        ));
    }
    builder.note(format!(
        "{} frames at {rate:.3} Hz (Frame Time {frame_time} s); lengths in {} ({unit_origin}) converted to metres; BVH's Y-up rotated to Z-up (+90° about X)",
        files[0].frames,
        unit.name()
    ));
    if targets.len() > root_count {
        let joints: Vec<&str> = targets[root_count..]
            .iter()
            .map(|target| target.name.as_str())
            .collect();
        builder.note(format!(
            "joints read as entities ([bvh] joints): {}",
            joints.join(", ")
        ));
    }
    if ignored_files > 0 {
        builder.note(format!(
            "{ignored_files} files that are not .bvh were ignored in {take}"
        ));
    }
    builder
        .finish(
            SourceFormat::Bvh,
            "bvh".to_owned(),
            TimeSource::FrameTime,
            Some(rate),
        )
        .ok_or_else(|| {
            ReadError::new(take, Place::File, "no frame to read").expected("at least one frame")
        })
}
