//! Coordination inference and segmentation: from the scene graphs to Interaction Units.
//!
//! Per frame, G_B = G_R ∪ G_L and its topology give the mode (the paper's Table "G_B features
//! and relative coordination mode"):
//!
//! - no HO edge: **idle**; one: **one arm**;
//! - both hands' objects share a member (γ): **synchronous**;
//! - the object one hand manipulates rests on (OO) what the other manipulates (δ/η):
//!   **sequential**, dominant the object that rests on the other, reference the other; when
//!   both rest on each other, the dominant one is that of the hand whose motion carries more
//!   information (the paper: o_dom on the hand of higher hand–object MI), measured over the run;
//! - otherwise (α/β): **uncoordinated**.
//!
//! A sequential interaction starts before the dominant object comes to rest: it extends back
//! (and forward) over the stretch where the two objects' centres stay within
//! `approach_distance_m` while the hands keep the same objects — the approach of a cover to a
//! pan is part of putting it on. Units are then the maximal runs of equal labels; a unit
//! shorter than `min_unit_s` is absorbed by its longer neighbour, so that modes do not flicker
//! at boundaries.

use duet_ir::{
    Coordination, EntityId, HandGraph, InteractionUnit, Mode, Node, PairSeries, Relation,
    SampledRecording, SceneGraphs, Side,
};

duet_stdlib::declare_parameters! {
    /// Parameters of coordination inference, in physical units.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct CoordinationParams {
        /// A sequential interaction includes the approach from this centre distance (m).
        pub approach_distance_m: f64 = 0.25, unit "m";
        /// Shortest unit kept (s); shorter ones are absorbed by a neighbour.
        pub min_unit_s: f64 = 0.2, unit "s";
        /// A sequential unit's reference object that travels farther than this from where it
        /// was at the unit's start (for a tenth of the unit) moves (m): the plan then tracks it.
        pub moving_reference_m: f64 = 0.05, unit "m";
    }
}

/// One frame's coordination.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Label {
    mode: Mode,
    right: Option<Node>,
    left: Option<Node>,
    dominant: Option<Node>,
    reference: Option<Node>,
}

/// Infers the coordination of every frame and cuts the recording into Interaction Units.
pub fn infer_coordination(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &CoordinationParams,
) -> Coordination {
    let mut labels: Vec<Label> = Vec::with_capacity(scene.frames);
    for run in &scene.runs {
        let label = label_of(run.start, run.end, &run.right, &run.left, scene);
        labels.extend(std::iter::repeat_n(label, run.end - run.start));
    }
    extend_sequential(&mut labels, sampled, scene, params);
    assembly_approaches(&mut labels, sampled, scene, params);
    let min_frames = ((params.min_unit_s * scene.rate_hz).round() as usize).max(1);
    let mut units = absorb_short(runs_of(&labels), min_frames);
    mark_handovers(&mut units, scene);
    mark_moving_references(&mut units, sampled, scene, params);
    Coordination {
        rate_hz: scene.rate_hz,
        units,
        primitives: Vec::new(),
    }
}

/// A sequential unit whose reference object travels (the cup is carried while the bottle pours
/// into it) is marked, so that the plan has the dominant arm track the reference in a loop.
/// It moves when the 90th percentile of its distance from where it was in the unit's first
/// 0.2 s exceeds `moving_reference_m`, so that noise and outliers alone do not move it.
fn mark_moving_references(
    units: &mut [InteractionUnit],
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &CoordinationParams,
) {
    let start_frames = ((0.2 * scene.rate_hz).round() as usize).max(1);
    for unit in units.iter_mut() {
        let Some(reference) = unit.reference.filter(|_| unit.mode == Mode::Sequential) else {
            continue;
        };
        let Some(&id) = members(reference, scene).first() else {
            continue;
        };
        let track = &sampled.tracks[id.index()];
        let positions: Vec<_> = (unit.start..unit.end.min(track.poses.len()))
            .filter_map(|k| track.pose(k).map(|pose| pose.translation.vector))
            .collect();
        let opening: Vec<Option<_>> = positions
            .iter()
            .take(start_frames)
            .map(|p| Some(*p))
            .collect();
        let Some(origin) = crate::interactions::signals::median_of(&opening) else {
            continue;
        };
        let mut distances: Vec<f64> = positions.iter().map(|p| (p - origin).norm()).collect();
        distances.sort_by(f64::total_cmp);
        let high = distances
            .get(distances.len() * 9 / 10)
            .copied()
            .unwrap_or(0.0);
        unit.reference_moves = high > params.moving_reference_m;
    }
}

/// A synchronous unit between one hand holding an object and the other hand holding it is a
/// handover from the first hand.
fn mark_handovers(units: &mut [InteractionUnit], scene: &SceneGraphs) {
    for index in 1..units.len().saturating_sub(1) {
        let (before, after) = (&units[index - 1], &units[index + 1]);
        if units[index].mode != Mode::Synchronous
            || before.mode != Mode::OneArm
            || after.mode != Mode::OneArm
        {
            continue;
        }
        let shares = |a: Option<Node>, b: Option<Node>| match (a, b) {
            (Some(a), Some(b)) => members(a, scene)
                .iter()
                .any(|member| members(b, scene).contains(member)),
            _ => false,
        };
        let giver = if before.right.is_some()
            && after.left.is_some()
            && shares(before.right, after.left)
        {
            Some(Side::Right)
        } else if before.left.is_some() && after.right.is_some() && shares(before.left, after.right)
        {
            Some(Side::Left)
        } else {
            None
        };
        units[index].handover_from = giver;
    }
}

fn manipulated(graph: &HandGraph, side: Side) -> Option<Node> {
    graph
        .edges(Node::Hand(side))
        .find(|(_, _, edge)| edge.relation.is_hand_object())
        .map(|(_, to, _)| to)
}

pub(crate) fn members(node: Node, scene: &SceneGraphs) -> Vec<EntityId> {
    match node {
        Node::Object(id) => vec![id],
        Node::Unity(unity) => scene.unities[unity.0 as usize].members.clone(),
        Node::Hand(_) => Vec::new(),
    }
}

/// Whether `graph`'s object rests on a member of `other`.
fn rests_on(graph: &HandGraph, object: Node, other: &[EntityId]) -> bool {
    graph.edges(object).any(|(_, to, edge)| {
        edge.relation == Relation::RestsOn && matches!(to, Node::Object(id) if other.contains(&id))
    })
}

/// Mean MI of a hand with its object (the best member of a unity) over frames `start..end`.
fn mean_mi(
    series: &[PairSeries],
    side: Side,
    object: &[EntityId],
    start: usize,
    end: usize,
) -> f64 {
    series
        .iter()
        .filter(|pair| pair.hand == side && object.contains(&pair.object))
        .map(|pair| {
            let values: Vec<f64> = pair.mi_bits[start..end]
                .iter()
                .filter(|mi| mi.is_finite())
                .map(|&mi| f64::from(mi))
                .collect();
            if values.is_empty() {
                0.0
            } else {
                values.iter().sum::<f64>() / values.len() as f64
            }
        })
        .fold(0.0, f64::max)
}

fn label_of(
    start: usize,
    end: usize,
    right: &HandGraph,
    left: &HandGraph,
    scene: &SceneGraphs,
) -> Label {
    let (r, l) = (
        manipulated(right, Side::Right),
        manipulated(left, Side::Left),
    );
    let mut label = Label {
        mode: Mode::Idle,
        right: r,
        left: l,
        dominant: None,
        reference: None,
    };
    let (Some(r), Some(l)) = (r, l) else {
        label.mode = if r.is_some() || l.is_some() {
            Mode::OneArm
        } else {
            Mode::Idle
        };
        return label;
    };
    let (right_members, left_members) = (members(r, scene), members(l, scene));
    if right_members
        .iter()
        .any(|member| left_members.contains(member))
    {
        label.mode = Mode::Synchronous;
        return label;
    }
    let right_on_left = rests_on(right, r, &left_members);
    let left_on_right = rests_on(left, l, &right_members);
    let right_dominant = match (right_on_left, left_on_right) {
        (false, false) => {
            label.mode = Mode::Uncoordinated;
            return label;
        }
        (true, false) => true,
        (false, true) => false,
        (true, true) => {
            mean_mi(&scene.series, Side::Right, &right_members, start, end)
                >= mean_mi(&scene.series, Side::Left, &left_members, start, end)
        }
    };
    label.mode = Mode::Sequential;
    (label.dominant, label.reference) = if right_dominant {
        (Some(r), Some(l))
    } else {
        (Some(l), Some(r))
    };
    label
}

/// Closest centre distance between the members of two nodes at frame `k`.
fn distance(
    a: Node,
    b: Node,
    k: usize,
    sampled: &SampledRecording,
    scene: &SceneGraphs,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    for x in members(a, scene) {
        for y in members(b, scene) {
            let (Some(p), Some(q)) = (
                sampled.tracks[x.index()].pose(k),
                sampled.tracks[y.index()].pose(k),
            ) else {
                continue;
            };
            let d = (p.translation.vector - q.translation.vector).norm();
            best = Some(best.map_or(d, |best: f64| best.min(d)));
        }
    }
    best
}

/// Extends every sequential stretch over the neighbouring uncoordinated frames with the same
/// objects where the dominant object is within approach distance of the reference.
fn extend_sequential(
    labels: &mut [Label],
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &CoordinationParams,
) {
    let frames = labels.len();
    let mut k = 0;
    while k < frames {
        if labels[k].mode != Mode::Sequential {
            k += 1;
            continue;
        }
        let label = labels[k];
        let start = k;
        while k < frames && labels[k] == label {
            k += 1;
        }
        let (Some(dominant), Some(reference)) = (label.dominant, label.reference) else {
            continue;
        };
        let within = |frame: usize| {
            distance(dominant, reference, frame, sampled, scene)
                .is_some_and(|d| d <= params.approach_distance_m)
        };
        let same_hands = |other: &Label| {
            other.mode == Mode::Uncoordinated
                && other.right == label.right
                && other.left == label.left
        };
        let mut back = start;
        while back > 0 && same_hands(&labels[back - 1]) && within(back - 1) {
            back -= 1;
            labels[back] = label;
        }
        let mut forward = k;
        while forward < frames && same_hands(&labels[forward]) && within(forward) {
            labels[forward] = label;
            forward += 1;
        }
        k = forward;
    }
}

/// An assembly is sequential before it is synchronous: where the two hands' objects become
/// one unity (uncoordinated, then synchronous on a unity holding both), the approach before
/// is sequential, the dominant object the one whose hand's motion carries more information
/// over it. Between the two there may be a flicker shorter than `min_unit_s` (one hand's
/// graph sees the unity a few frames before the other's): it is part of the approach.
fn assembly_approaches(
    labels: &mut [Label],
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &CoordinationParams,
) {
    let flicker = ((params.min_unit_s * scene.rate_hz).round() as usize).max(1);
    for k in 1..labels.len() {
        let after = labels[k];
        let Some(joined) = after.right else { continue };
        if after.mode != Mode::Synchronous || labels[k - 1].mode == Mode::Synchronous {
            continue;
        }
        let united = members(joined, scene);
        let parts_of = |label: &Label| match (label.right, label.left) {
            (Some(r), Some(l))
                if label.mode == Mode::Uncoordinated
                    && members(r, scene).iter().all(|m| united.contains(m))
                    && members(l, scene).iter().all(|m| united.contains(m)) =>
            {
                Some((r, l))
            }
            _ => None,
        };
        // The last uncoordinated frame on the two parts, at most a flicker before `k`.
        let Some(last) = (k.saturating_sub(flicker + 1)..k)
            .rev()
            .find(|&j| parts_of(&labels[j]).is_some())
        else {
            continue;
        };
        let before = labels[last];
        let Some((r, l)) = parts_of(&before) else {
            continue;
        };
        let mut start = last + 1;
        while start > 0
            && labels[start - 1] == before
            && distance(r, l, start - 1, sampled, scene)
                .is_some_and(|d| d <= params.approach_distance_m)
        {
            start -= 1;
        }
        if start == last + 1 {
            continue;
        }
        let right_mi = mean_mi(&scene.series, Side::Right, &members(r, scene), start, k);
        let left_mi = mean_mi(&scene.series, Side::Left, &members(l, scene), start, k);
        let (dominant, reference) = if right_mi >= left_mi { (r, l) } else { (l, r) };
        for label in &mut labels[start..k] {
            *label = Label {
                mode: Mode::Sequential,
                right: Some(r),
                left: Some(l),
                dominant: Some(dominant),
                reference: Some(reference),
            };
        }
    }
}

fn runs_of(labels: &[Label]) -> Vec<InteractionUnit> {
    let mut units: Vec<InteractionUnit> = Vec::new();
    for (k, label) in labels.iter().enumerate() {
        match units.last_mut() {
            Some(unit) if same(unit, label) => unit.end = k + 1,
            _ => units.push(InteractionUnit {
                start: k,
                end: k + 1,
                mode: label.mode,
                right: label.right,
                left: label.left,
                dominant: label.dominant,
                reference: label.reference,
                handover_from: None,
                reference_moves: false,
            }),
        }
    }
    units
}

fn same(unit: &InteractionUnit, label: &Label) -> bool {
    unit.mode == label.mode
        && unit.right == label.right
        && unit.left == label.left
        && unit.dominant == label.dominant
        && unit.reference == label.reference
}

fn same_unit(a: &InteractionUnit, b: &InteractionUnit) -> bool {
    a.mode == b.mode
        && a.right == b.right
        && a.left == b.left
        && a.dominant == b.dominant
        && a.reference == b.reference
}

/// Absorbs units shorter than `min_frames` into their longer neighbour, shortest first, and
/// merges neighbours that became equal.
fn absorb_short(mut units: Vec<InteractionUnit>, min_frames: usize) -> Vec<InteractionUnit> {
    loop {
        let short = units
            .iter()
            .enumerate()
            .filter(|(_, unit)| unit.end - unit.start < min_frames)
            .min_by_key(|(index, unit)| (unit.end - unit.start, *index))
            .map(|(index, _)| index);
        let Some(index) = short else { break };
        if units.len() == 1 {
            break;
        }
        let length = |i: usize| {
            units
                .get(i)
                .map_or(0, |unit: &InteractionUnit| unit.end - unit.start)
        };
        let into_previous =
            index > 0 && (index + 1 >= units.len() || length(index - 1) >= length(index + 1));
        let removed = units.remove(index);
        if into_previous {
            units[index - 1].end = removed.end;
        } else {
            units[index].start = removed.start;
        }
        let mut merged: Vec<InteractionUnit> = Vec::with_capacity(units.len());
        for unit in units {
            match merged.last_mut() {
                Some(last) if same_unit(last, &unit) => last.end = unit.end,
                _ => merged.push(unit),
            }
        }
        units = merged;
    }
    units
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(start: usize, end: usize, mode: Mode) -> InteractionUnit {
        InteractionUnit {
            start,
            end,
            mode,
            right: None,
            left: None,
            dominant: None,
            reference: None,
            handover_from: None,
            reference_moves: false,
        }
    }

    #[test]
    fn a_flicker_is_absorbed_and_its_neighbours_merge() {
        let units = vec![
            unit(0, 50, Mode::OneArm),
            unit(50, 53, Mode::Uncoordinated),
            unit(53, 100, Mode::OneArm),
        ];
        let units = absorb_short(units, 12);
        assert_eq!(units, vec![unit(0, 100, Mode::OneArm)]);
    }

    #[test]
    fn a_long_enough_unit_stays() {
        let units = vec![
            unit(0, 50, Mode::OneArm),
            unit(50, 70, Mode::Synchronous),
            unit(70, 100, Mode::OneArm),
        ];
        assert_eq!(absorb_short(units.clone(), 12), units);
    }
}
