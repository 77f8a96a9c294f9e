//! The transform tree: frames, their parents and their timestamped transforms, and the
//! resolution that expresses every entity in one fixed frame.
//!
//! Rules (documented for users in [`super::read`]):
//!
//! - Frame names lose a leading `/` (`/world` is `world`, as tf2 does). A frame has one parent;
//!   a transform that gives it another is an error, and so is a cycle.
//! - The fixed frame is the one asked for, else the root of the tree; with several roots, the
//!   root of the largest tree (most frames; among equals `world`, `map`, `odom`, `earth` or
//!   `mocap`, then the first by name) with a warning, and frames in the other trees are skipped
//!   with a warning.
//! - Entities are the frames below the fixed frame's root, other than the fixed frame and its
//!   ancestors, that are leaves or move on their own (have dynamic samples). Frames known only
//!   from static transforms that have children are passed through, not entities.
//! - A parent's pose at a child's stamp is interpolated between the parent's two samples around
//!   it (linear in position, slerp in rotation); an exact stamp uses the sample itself. Outside
//!   the parent's time span its first or last sample is held; holding for longer than
//!   [`HOLD_WARNING_NS`] is counted and warned about. Static transforms hold for the whole
//!   recording whatever their stamp, and so does the transform of a frame with children that
//!   was published only once.
//! - An entity is sampled at its own stamps; one without samples of its own (a static leaf) at
//!   the stamps of its nearest moving ancestor, else of the fixed frame's chain, else of the
//!   track with the most samples, so that later passes see it observed throughout.

use std::collections::{BTreeMap, HashMap, HashSet};

use duet_ir::{Pose, RecordingBuilder};

use super::{Problem, Stamp};
use crate::{Place, ReadError, suggest};

/// Holding a parent's pose for longer than this (50 ms) outside its time span is worth a
/// warning: it is more than a few frames of the recording.
pub(super) const HOLD_WARNING_NS: i64 = 50_000_000;

/// Index of a frame in the store.
pub(super) type FrameId = u32;

/// Where a frame comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    /// A frame named in transforms (or as a pose message's reference frame).
    Tf,
    /// The entity of a pose topic: index in its `PosesInFrame`, `None` for a single pose.
    Topic { channel: u16, index: Option<usize> },
}

#[derive(Debug)]
struct Frame {
    /// Name as shown; topic entities are named in [`Store::resolve`].
    name: String,
    origin: Origin,
    parent: Option<FrameId>,
    /// Dynamic samples: pose in the parent frame at a stamp.
    samples: Vec<(Stamp, Pose)>,
    /// The latest static transform, held for the whole recording.
    fixed: Option<Pose>,
    /// The channel message number of the first sample, for [`ReserveHint`].
    first_message: u64,
    /// Whether a sample came with an earlier stamp than the one before it.
    unsorted: bool,
}

/// What [`Store::add`] needs to reserve a frame's samples from its first two: the number of
/// the message (within its channel) the sample is in, the channel's message count from the
/// summary (0 when unknown), and a bound on any reservation.
#[derive(Debug, Clone, Copy)]
pub(super) struct ReserveHint {
    /// 1-based number of the message in its channel.
    pub message: u64,
    /// Messages the channel has, by the summary; 0 when unknown.
    pub channel_messages: u64,
    /// The most samples to reserve.
    pub most: u64,
}

/// Why a transform does not fit the tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Conflict {
    /// The child is its own parent.
    OwnParent,
    /// The child already has this other parent.
    OtherParent(FrameId),
}

/// All frames and transforms read so far.
#[derive(Debug, Default)]
pub(super) struct Store {
    frames: Vec<Frame>,
    by_name: HashMap<String, FrameId>,
}

/// The outcome of [`Store::resolve`].
pub(super) struct Resolved {
    /// The fixed frame.
    pub frame: String,
    /// Stamp of t = 0 (the earliest dynamic stamp of the tree), if there is one.
    pub origin: Option<Stamp>,
    /// The latest dynamic stamp of the tree.
    pub last: Option<Stamp>,
}

impl Store {
    /// The frame with this name (a leading `/` dropped), created on first use.
    pub(super) fn frame(&mut self, raw: &[u8], what: &str) -> Result<FrameId, Problem> {
        let raw = std::str::from_utf8(raw).map_err(|_| {
            Problem::new(format!(
                "{what} is not UTF-8: {:?}",
                String::from_utf8_lossy(raw)
            ))
        })?;
        let name = raw.strip_prefix('/').unwrap_or(raw);
        if name.is_empty() {
            return Err(Problem::new(format!("{what} is empty"))
                .expected("a frame name (tf2 rejects empty frame ids)"));
        }
        if let Some(&id) = self.by_name.get(name) {
            return Ok(id);
        }
        let id = self.push(name.to_owned(), Origin::Tf);
        self.by_name.insert(name.to_owned(), id);
        Ok(id)
    }

    /// A new frame for the entity of a pose topic (named when the tree is resolved).
    pub(super) fn topic_entity(&mut self, channel: u16, index: Option<usize>) -> FrameId {
        self.push(String::new(), Origin::Topic { channel, index })
    }

    fn push(&mut self, name: String, origin: Origin) -> FrameId {
        let id = self.frames.len() as FrameId;
        self.frames.push(Frame {
            name,
            origin,
            parent: None,
            samples: Vec::new(),
            fixed: None,
            first_message: 0,
            unsorted: false,
        });
        id
    }

    /// Number of frames, including topic entities.
    pub(super) fn len(&self) -> usize {
        self.frames.len()
    }

    /// Adds the pose of `child` in `parent` at `stamp`; static transforms hold for the whole
    /// recording. `hint` serves to reserve the frame's samples when its second one arrives.
    pub(super) fn add(
        &mut self,
        child: FrameId,
        parent: FrameId,
        stamp: Stamp,
        pose: Pose,
        is_static: bool,
        hint: ReserveHint,
    ) -> Result<(), Conflict> {
        if child == parent {
            return Err(Conflict::OwnParent);
        }
        let frame = &mut self.frames[child as usize];
        match frame.parent {
            None => frame.parent = Some(parent),
            Some(known) if known == parent => {}
            Some(known) => return Err(Conflict::OtherParent(known)),
        }
        if is_static {
            frame.fixed = Some(pose);
        } else {
            match frame.samples.len() {
                0 => frame.first_message = hint.message,
                1 => {
                    // The frame came once in `every` messages of its channel so far: expect as
                    // many samples in the rest of the channel.
                    let every = hint.message.saturating_sub(frame.first_message).max(1);
                    let expected = (hint.channel_messages / every).min(hint.most);
                    frame
                        .samples
                        .reserve_exact(usize::try_from(expected).unwrap_or(0));
                }
                _ => {}
            }
            if frame.samples.last().is_some_and(|last| last.0 > stamp) {
                frame.unsorted = true;
            }
            frame.samples.push((stamp, pose));
        }
        Ok(())
    }

    /// The name of a frame (empty for a topic entity before [`Store::resolve`]).
    pub(super) fn name(&self, id: FrameId) -> &str {
        &self.frames[id as usize].name
    }

    /// Expresses every entity in the fixed frame and pushes its samples into `builder`.
    ///
    /// `topic_of(channel)` gives the topic of a pose channel, for naming its entities.
    pub(super) fn resolve(
        mut self,
        file: &str,
        requested: Option<&str>,
        topic_of: impl Fn(u16) -> String,
        builder: &mut RecordingBuilder,
    ) -> Result<Resolved, ReadError> {
        let count = self.frames.len();
        let mut has_child = vec![false; count];
        for frame in &self.frames {
            if let Some(parent) = frame.parent {
                has_child[parent as usize] = true;
            }
        }
        for (index, frame) in self.frames.iter_mut().enumerate() {
            if frame.unsorted {
                frame.samples.sort_by_key(|sample| sample.0);
            }
            if !frame.samples.is_empty() && frame.fixed.take().is_some() {
                builder.warn(format!(
                    "frame '{}' has both static and dynamic transforms; the dynamic ones are used",
                    frame.name
                ));
            }
            // A frame with children whose transform was published once (a Foxglove habit for
            // fixed frames) is held for the whole recording, like a static transform.
            if has_child[index] && frame.samples.len() == 1 {
                frame.fixed = frame.samples.pop().map(|sample| sample.1);
            }
        }
        self.name_topic_entities(&topic_of);
        let roots = self.roots(file)?;

        // The fixed frame.
        let fixed = match requested {
            Some(wanted) => {
                let wanted = wanted.strip_prefix('/').unwrap_or(wanted);
                match self.frames.iter().position(|frame| frame.name == wanted) {
                    Some(index) => index as FrameId,
                    None => {
                        let names: Vec<&str> = self
                            .frames
                            .iter()
                            .map(|frame| frame.name.as_str())
                            .collect();
                        let ranked = suggest::ranked(wanted, names.iter().copied(), 12);
                        return Err(ReadError::new(
                            file,
                            Place::File,
                            format!("frame '{wanted}' is not in the transform tree"),
                        )
                        .expected(format!(
                            "one of its frames: {}",
                            quoted_list(&ranked, names.len())
                        )));
                    }
                }
            }
            None => {
                let mut tree_sizes: BTreeMap<FrameId, usize> = BTreeMap::new();
                for &root in &roots {
                    *tree_sizes.entry(root).or_default() += 1;
                }
                let mut candidates: Vec<(FrameId, usize)> = tree_sizes.into_iter().collect();
                // The largest tree; among equals a conventional fixed-frame name, then by name.
                let conventional = |root: FrameId| {
                    !matches!(
                        self.frames[root as usize].name.as_str(),
                        "world" | "map" | "odom" | "earth" | "mocap"
                    )
                };
                candidates.sort_by(|a, b| {
                    b.1.cmp(&a.1)
                        .then_with(|| conventional(a.0).cmp(&conventional(b.0)))
                        .then_with(|| {
                            self.frames[a.0 as usize]
                                .name
                                .cmp(&self.frames[b.0 as usize].name)
                        })
                });
                let Some(&(chosen, _)) = candidates.first() else {
                    return Err(ReadError::new(
                        file,
                        Place::File,
                        "the pose channels hold no poses",
                    ));
                };
                if candidates.len() > 1 {
                    let others: Vec<&str> = candidates[1..]
                        .iter()
                        .map(|(root, _)| self.frames[*root as usize].name.as_str())
                        .collect();
                    builder.warn(format!(
                        "the transforms form {} separate trees (roots '{}', {}); using '{}', the root of the largest, as the fixed frame (choose another with --frame)",
                        candidates.len(),
                        self.frames[chosen as usize].name,
                        quoted_list(&others, others.len()),
                        self.frames[chosen as usize].name
                    ));
                }
                chosen
            }
        };
        let tree = roots[fixed as usize];
        let fixed_chain = self.chain(fixed);
        let ancestors: HashSet<FrameId> = fixed_chain.iter().copied().collect();

        // Entities, in the order the frames first appeared in the file.
        let mut entities = Vec::new();
        let mut passed_through = Vec::new();
        let mut unreachable = Vec::new();
        for (index, frame) in self.frames.iter().enumerate() {
            let id = index as FrameId;
            let is_entity_kind = !has_child[index] || !frame.samples.is_empty();
            if id == fixed || ancestors.contains(&id) || id == tree {
                continue;
            }
            if roots[index] != tree {
                if is_entity_kind {
                    unreachable.push(frame.name.as_str());
                }
            } else if is_entity_kind {
                entities.push(id);
            } else {
                passed_through.push(frame.name.as_str());
            }
        }
        if !unreachable.is_empty() {
            builder.warn(format!(
                "{} cannot be expressed in the fixed frame '{}' (no chain of transforms joins them) and {} skipped",
                plural_frames(&unreachable),
                self.frames[fixed as usize].name,
                if unreachable.len() == 1 { "is" } else { "are" }
            ));
        }
        if !passed_through.is_empty() {
            builder.note(format!(
                "frames only passed through (static, with children; not entities): {}",
                quoted_list(&passed_through, passed_through.len())
            ));
        }

        // The time span of the tree.
        let mut origin: Option<Stamp> = None;
        let mut last: Option<Stamp> = None;
        for (index, frame) in self.frames.iter().enumerate() {
            if roots[index] != tree {
                continue;
            }
            if let (Some(first), Some(end)) = (frame.samples.first(), frame.samples.last()) {
                origin = Some(origin.map_or(first.0, |o| o.min(first.0)));
                last = Some(last.map_or(end.0, |l| l.max(end.0)));
            }
        }
        let zero = origin.unwrap_or(Stamp(0));
        let seconds = |stamp: Stamp| (stamp.0.saturating_sub(zero.0)) as f64 * 1e-9;

        // The stamps of the track with the most samples (the first such): the clock of static
        // entities that hang from no moving frame. Copied, as leaves are freed below.
        let densest: Vec<Stamp> = self
            .frames
            .iter()
            .enumerate()
            .filter(|(index, _)| roots[*index] == tree)
            .max_by_key(|(index, frame)| (frame.samples.len(), std::cmp::Reverse(*index)))
            .map(|(_, frame)| frame.samples.iter().map(|sample| sample.0).collect())
            .unwrap_or_default();
        let mut static_entities = Vec::new();
        for &entity in &entities {
            let chain = self.chain(entity);
            let id = builder.entity(&self.frames[entity as usize].name);
            let mut holds = Holds::default();
            let frame = &self.frames[entity as usize];
            if !frame.samples.is_empty() {
                for (stamp, local) in &frame.samples {
                    let pose = self.in_fixed(*local, &chain[1..], &fixed_chain, *stamp, &mut holds);
                    builder.push(id, seconds(*stamp), pose);
                }
            } else {
                let times = self.times_for(&chain, &fixed_chain, &densest);
                static_entities.push(entity);
                for stamp in times {
                    let local = self.local(entity, stamp, &mut holds);
                    let pose = self.in_fixed(local, &chain[1..], &fixed_chain, stamp, &mut holds);
                    builder.push(id, seconds(stamp), pose);
                }
            }
            if holds.count > 0 {
                builder.warn(format!(
                    "entity '{}': {} samples lie outside the time span of a frame it is expressed through (by up to {:.3} s); that frame's nearest pose was held",
                    frame.name,
                    holds.count,
                    holds.longest as f64 * 1e-9
                ));
            }
            // A leaf's samples are needed by no other entity: free them for the builder.
            if !has_child[entity as usize] && !ancestors.contains(&entity) {
                self.frames[entity as usize].samples = Vec::new();
            }
        }
        let static_entities: Vec<&str> = static_entities
            .iter()
            .map(|&entity| self.frames[entity as usize].name.as_str())
            .collect();
        if !static_entities.is_empty() {
            builder.note(format!(
                "entities known from static transforms only (sampled at the stamps of the moving frames above them, else at those of the densest track): {}",
                quoted_list(&static_entities, static_entities.len())
            ));
        }
        Ok(Resolved {
            frame: self.frames[fixed as usize].name.clone(),
            origin,
            last,
        })
    }

    /// Names the entities of pose topics: the topic's last segment (a final `pose` segment
    /// dropped), or the whole topic without its leading `/` when that is taken by a frame or
    /// another topic; `PosesInFrame` entities add `/<index>`.
    fn name_topic_entities(&mut self, topic_of: &impl Fn(u16) -> String) {
        let mut short_users: HashMap<String, HashSet<u16>> = HashMap::new();
        for frame in &self.frames {
            if let Origin::Topic { channel, .. } = frame.origin {
                let topic = topic_of(channel);
                short_users
                    .entry(short_topic_name(&topic).to_owned())
                    .or_default()
                    .insert(channel);
            }
        }
        let mut taken: HashSet<String> = self.by_name.keys().cloned().collect();
        for index in 0..self.frames.len() {
            let Origin::Topic {
                channel,
                index: pose_index,
            } = self.frames[index].origin
            else {
                continue;
            };
            let topic = topic_of(channel);
            let short = short_topic_name(&topic);
            let unique = short_users.get(short).is_some_and(|users| users.len() == 1)
                && !self.by_name.contains_key(short);
            let base = if unique {
                short.to_owned()
            } else {
                long_topic_name(&topic).to_owned()
            };
            let mut name = match pose_index {
                Some(i) => format!("{base}/{i}"),
                None => base,
            };
            if taken.contains(&name) {
                let stem = name.clone();
                let mut n = 2;
                while taken.contains(&name) {
                    name = format!("{stem} ({n})");
                    n += 1;
                }
            }
            taken.insert(name.clone());
            self.frames[index].name = name;
        }
    }

    /// The root of every frame's tree; an error on a cycle.
    fn roots(&self, file: &str) -> Result<Vec<FrameId>, ReadError> {
        const UNSEEN: FrameId = FrameId::MAX;
        let count = self.frames.len();
        let mut root = vec![UNSEEN; count];
        let mut on_path = vec![false; count];
        for start in 0..count {
            if root[start] != UNSEEN {
                continue;
            }
            let mut path = Vec::new();
            let mut at = start as FrameId;
            let found = loop {
                if root[at as usize] != UNSEEN {
                    break root[at as usize];
                }
                if on_path[at as usize] {
                    let from = path.iter().position(|&p| p == at).unwrap_or(0);
                    let mut names: Vec<&str> = path[from..]
                        .iter()
                        .map(|&p: &FrameId| self.frames[p as usize].name.as_str())
                        .collect();
                    names.push(&self.frames[at as usize].name);
                    return Err(ReadError::new(
                        file,
                        Place::File,
                        format!("the transforms form a cycle: {} (each frame is the parent of the next)", names.join(" ← ")),
                    )
                    .expected("a tree: every frame has one parent and the chain of parents ends at a root"));
                }
                on_path[at as usize] = true;
                path.push(at);
                match self.frames[at as usize].parent {
                    Some(parent) => at = parent,
                    None => break at,
                }
            };
            for p in path {
                root[p as usize] = found;
                on_path[p as usize] = false;
            }
        }
        Ok(root)
    }

    /// The frame and its ancestors below the root, nearest first (empty for a root).
    fn chain(&self, frame: FrameId) -> Vec<FrameId> {
        let mut chain = Vec::new();
        let mut at = frame;
        while let Some(parent) = self.frames[at as usize].parent {
            chain.push(at);
            at = parent;
        }
        chain
    }

    /// The stamps to sample an entity without samples of its own at.
    fn times_for(
        &self,
        chain: &[FrameId],
        fixed_chain: &[FrameId],
        densest: &[Stamp],
    ) -> Vec<Stamp> {
        for &frame in chain.iter().chain(fixed_chain) {
            let samples = &self.frames[frame as usize].samples;
            if !samples.is_empty() {
                return samples.iter().map(|sample| sample.0).collect();
            }
        }
        if densest.is_empty() {
            vec![Stamp(0)]
        } else {
            densest.to_vec()
        }
    }

    /// The pose in the fixed frame of an entity whose pose in its parent is `local`, with
    /// `above` the ancestors of the entity below the root, nearest first.
    fn in_fixed(
        &self,
        local: Pose,
        above: &[FrameId],
        fixed_chain: &[FrameId],
        stamp: Stamp,
        holds: &mut Holds,
    ) -> Pose {
        let mut pose = local;
        for &frame in above {
            pose = self.local(frame, stamp, holds) * pose;
        }
        if fixed_chain.is_empty() {
            return pose;
        }
        let mut fixed = Pose::identity();
        for &frame in fixed_chain {
            fixed = self.local(frame, stamp, holds) * fixed;
        }
        fixed.inverse() * pose
    }

    /// A frame's pose in its parent at a stamp.
    fn local(&self, frame: FrameId, stamp: Stamp, holds: &mut Holds) -> Pose {
        let frame = &self.frames[frame as usize];
        if let Some(fixed) = frame.fixed {
            return fixed;
        }
        let samples = &frame.samples;
        let after = samples.partition_point(|sample| sample.0 <= stamp);
        if after == 0 {
            return match samples.first() {
                Some((first, pose)) => {
                    holds.note(first.0.saturating_sub(stamp.0));
                    *pose
                }
                None => Pose::identity(),
            };
        }
        let (before_stamp, before) = samples[after - 1];
        if before_stamp == stamp {
            return before;
        }
        let Some(&(after_stamp, next)) = samples.get(after) else {
            holds.note(stamp.0.saturating_sub(before_stamp.0));
            return before;
        };
        // In i128: stamps may span more than i64 allows between them.
        let alpha = (i128::from(stamp.0) - i128::from(before_stamp.0)) as f64
            / (i128::from(after_stamp.0) - i128::from(before_stamp.0)) as f64;
        let translation = before
            .translation
            .vector
            .lerp(&next.translation.vector, alpha);
        let rotation = before
            .rotation
            .try_slerp(&next.rotation, alpha, 1e-12)
            .unwrap_or(if alpha < 0.5 {
                before.rotation
            } else {
                next.rotation
            });
        Pose::from_parts(translation.into(), rotation)
    }
}

/// Parent poses held outside their time span.
#[derive(Default)]
struct Holds {
    count: usize,
    longest: i64,
}

impl Holds {
    fn note(&mut self, gap_ns: i64) {
        if gap_ns > HOLD_WARNING_NS {
            self.count += 1;
            self.longest = self.longest.max(gap_ns);
        }
    }
}

/// A topic's entity name when it is unambiguous: the last segment, a final `pose` (or
/// `pose_stamped`) segment dropped: `/vrpn_client_node/RightHand/pose` → `RightHand`.
pub(super) fn short_topic_name(topic: &str) -> &str {
    let path = long_topic_name(topic);
    let path = match path.rsplit_once('/') {
        Some((head, last))
            if last.eq_ignore_ascii_case("pose") || last.eq_ignore_ascii_case("pose_stamped") =>
        {
            head
        }
        _ => path,
    };
    match path.rsplit_once('/') {
        Some((_, last)) if !last.is_empty() => last,
        _ if !path.is_empty() => path,
        _ => long_topic_name(topic),
    }
}

/// The whole topic without its leading and trailing `/`.
fn long_topic_name(topic: &str) -> &str {
    let path = topic.trim_matches('/');
    if path.is_empty() { topic } else { path }
}

fn quoted_list(names: &[&str], total: usize) -> String {
    let mut text = names
        .iter()
        .take(12)
        .map(|name| format!("'{name}'"))
        .collect::<Vec<_>>()
        .join(", ");
    if total > names.len().min(12) {
        text.push_str(&format!(" and {} more", total - names.len().min(12)));
    }
    text
}

fn plural_frames(names: &[&str]) -> String {
    if names.len() == 1 {
        format!("frame '{}'", names[0])
    } else {
        format!(
            "{} frames ({})",
            names.len(),
            quoted_list(names, names.len())
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topic_entity_names() {
        assert_eq!(
            short_topic_name("/vrpn_client_node/RightHand/pose"),
            "RightHand"
        );
        assert_eq!(short_topic_name("/right_hand"), "right_hand");
        assert_eq!(short_topic_name("/cup_pose"), "cup_pose");
        assert_eq!(short_topic_name("/pose"), "pose");
        assert_eq!(short_topic_name("/"), "/");
        assert_eq!(short_topic_name("objects/poses"), "poses");
    }
}
