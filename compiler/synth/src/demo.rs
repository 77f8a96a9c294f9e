//! A generated demonstration: its parameters, its motion, its frames (with noise) and its
//! ground truth.
//!
//! A script may cut its take mid-hold ([`Script::cut`]): the recording then starts or ends at
//! a signal's instant, its clock starts at 0 there, and the truth says what is open at the
//! cut: a hold that began before the first frame has its `grasp` at t = 0 (with its `place`
//! and `approach` if they still hold), a hold still open at the last frame has its `release`
//! at the recording's end. Nothing else of the cut-away part is in the truth.

use std::collections::BTreeMap;

use duet_ir::{Recording, RecordingBuilder, Role, SourceFormat, TimeSource};

use crate::SynthError;
use crate::geometry::{Pose, components, mirror};
use crate::noise::{Noise, Noiser};
use crate::random::{Random, Stream};
use crate::scenarios;
use crate::script::{Cut, LEFT, RIGHT, Script};
use crate::sim::{self, Hold, InHandMotion, Kind, On, RawEvent, RestBeside, Simulated, World};
use crate::truth::{Event, Hands, Side, Truth, derive_units, round};

/// Event kinds in the order they happen at one instant.
const KIND_ORDER: [&str; 10] = [
    "grasp", "approach", "place", "pour", "stir", "wipe", "drink", "assemble", "leave", "release",
];

/// Entity names of the hands in every output.
pub const HAND_NAMES: [&str; 2] = ["right_hand", "left_hand"];

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Scenario name (see [`scenarios::SCENARIOS`]), or `bench`.
    pub scenario: String,
    /// Seed of every random choice.
    pub seed: u64,
    /// Noise profile.
    pub noise: Noise,
    /// Frame rate, Hz (any positive rate).
    pub rate_hz: f64,
    /// Swap the hands' roles: the other hand does each action, the geometry mirrored across
    /// the demonstrator's sagittal plane.
    pub mirror: bool,
    /// `bench` only: duration in seconds and number of objects.
    pub bench: Option<(f64, usize)>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            scenario: "pan_cover".into(),
            seed: 1,
            noise: Noise::Mocap,
            rate_hz: 60.0,
            mirror: false,
            bench: None,
        }
    }
}

impl Params {
    /// The benchmark recording (`duet synth bench`): `duration_s` of one-arm pick-and-places on
    /// both sides among `objects` objects at `rate_hz`, mocap noise, seed 1.
    pub fn bench(duration_s: f64, objects: usize, rate_hz: f64) -> Params {
        Params {
            scenario: "bench".into(),
            rate_hz,
            bench: Some((duration_s, objects)),
            ..Params::default()
        }
    }

    /// The `duet synth` command line that makes this demonstration (without `-o`).
    pub fn command_line(&self) -> String {
        let mut line = format!(
            "duet synth {} --seed {} --noise {} --rate {}",
            self.scenario,
            self.seed,
            self.noise.as_str(),
            self.rate_hz
        );
        if let Some((duration, objects)) = self.bench {
            line.push_str(&format!(" --duration {duration} --objects {objects}"));
        }
        if self.mirror {
            line.push_str(" --mirror");
        }
        line
    }
}

/// One frame of a recording: its time and each entity's observed pose (`None`: not
/// observed).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Seconds from the first frame.
    pub time: f64,
    /// One slot per entity, in entity order.
    pub poses: Vec<Option<Pose>>,
}

/// A hold, in output terms (after mirroring).
#[derive(Debug, Clone)]
pub struct HoldInfo {
    /// The hand.
    pub hand: Side,
    /// Entity index of the object.
    pub entity: usize,
    /// Grasp time.
    pub start: f64,
    /// Release time.
    pub end: f64,
    /// The object's pose in the hand's frame over the whole hold (but for in-hand motion,
    /// after which it is the same again).
    pub offset: Pose,
}

/// A stretch of in-hand motion, in output terms.
#[derive(Debug, Clone, PartialEq)]
pub struct InHandInfo {
    /// The hand.
    pub hand: Side,
    /// Entity index of the object.
    pub entity: usize,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// Peak shift of the object in the hand, metres.
    pub shift_m: f64,
    /// Peak turn of the object in the hand, radians.
    pub turn_rad: f64,
    /// Frequency of the wander, Hz.
    pub frequency_hz: f64,
}

/// A hand resting on the table beside an object it does not hold, in output terms.
#[derive(Debug, Clone, PartialEq)]
pub struct RestInfo {
    /// The hand.
    pub hand: Side,
    /// Entity index of the object.
    pub entity: usize,
    /// When the hand comes to rest, seconds.
    pub start: f64,
    /// When it leaves, seconds.
    pub end: f64,
}

/// A generated demonstration.
#[derive(Debug, Clone)]
pub struct Demo {
    params: Params,
    names: Vec<String>,
    sizes: Vec<[f64; 3]>,
    world: World,
    holds: Vec<Hold>,
    in_hand: Vec<InHandMotion>,
    rests: Vec<RestBeside>,
    /// Simulation time of the first frame (0 but for a take cut at its start).
    start_s: f64,
    frames: usize,
    duration: f64,
    truth: Truth,
}

/// Generates a demonstration.
pub fn generate(params: &Params) -> Result<Demo, SynthError> {
    if !(params.rate_hz.is_finite() && params.rate_hz > 0.0) {
        return Err(SynthError::BadParameter(format!(
            "--rate {} is not allowed; expected a positive frame rate in Hz",
            params.rate_hz
        )));
    }
    let mut rng = Random::new(params.seed, Stream::Motion);
    let script: Script = match (params.scenario.as_str(), params.bench) {
        ("bench", Some((duration, objects))) => {
            if !(duration.is_finite() && duration >= 10.0) {
                return Err(SynthError::BadParameter(format!(
                    "--duration {duration} is not allowed; expected at least 10 seconds"
                )));
            }
            if objects == 0 {
                return Err(SynthError::BadParameter(
                    "--objects 0 is not allowed; expected at least 1".into(),
                ));
            }
            scenarios::bench(&mut rng, duration, objects)?
        }
        ("bench", None) => {
            return Err(SynthError::BadParameter(
                "bench needs --duration and --objects".into(),
            ));
        }
        (name, _) => scenarios::find(name)?.script(&mut rng),
    };
    let simulated = sim::run(&script, &mut rng)?;
    let mut cut_at = |cut: Option<Cut>| -> Result<Option<f64>, SynthError> {
        let Some(cut) = cut else { return Ok(None) };
        let signal = simulated.signals.get(cut.signal).copied().ok_or_else(|| {
            SynthError::Script(format!(
                "the take is cut at the signal {}, never given",
                cut.signal
            ))
        })?;
        Ok(Some(signal + rng.uniform(cut.delay.0, cut.delay.1)))
    };
    let start_s = cut_at(script.cut[0])?.unwrap_or(0.0);
    let cut_end = cut_at(script.cut[1])?;
    let planned = match (script.duration, cut_end) {
        (Some(duration), _) => duration,
        (None, Some(end)) if end > start_s => end - start_s,
        (None, Some(end)) => {
            return Err(SynthError::Script(format!(
                "the take is cut at {end:.3} s, before its start at {start_s:.3} s"
            )));
        }
        (None, None) => (simulated.end - start_s + rng.uniform(0.6, 1.2)).ceil(),
    };
    let frames = (planned * params.rate_hz + 1e-9).floor() as usize + 1;
    let duration = (frames - 1) as f64 / params.rate_hz;
    if cut_end.is_none() && simulated.end - start_s > duration + 1e-9 {
        return Err(SynthError::Script(format!(
            "the script ends at {:.3} s, after the recording's {duration:.3} s",
            simulated.end
        )));
    }
    let raw_events = if script.cut == [None, None] {
        simulated.events.clone()
    } else {
        cut_events(&simulated, start_s, start_s + duration)?
    };

    let mut names: Vec<String> = HAND_NAMES.iter().map(|n| (*n).to_owned()).collect();
    names.extend(script.objects.iter().map(|object| object.name.clone()));
    let side = |hand: usize| {
        let side = if hand == RIGHT {
            Side::Right
        } else {
            Side::Left
        };
        if params.mirror { side.other() } else { side }
    };
    let events: Vec<Event> = raw_events
        .iter()
        .map(|event| Event {
            time: round(event.time - start_s, 4),
            kind: event.kind.as_str().to_owned(),
            hand: Some(side(event.hand)),
            object: names[event.object].clone(),
            on: match event.on {
                On::Nothing => None,
                On::Body(body) => Some(names[body].clone()),
                On::Table => Some("table".to_owned()),
            },
        })
        .collect();
    let mut events = events;
    // At one instant: right before left, and in the order things happen (grasp first,
    // release last).
    let rank = |kind: &str| KIND_ORDER.iter().position(|k| *k == kind);
    events.sort_by(|a, b| {
        a.time
            .total_cmp(&b.time)
            .then(a.hand.cmp(&b.hand))
            .then(rank(&a.kind).cmp(&rank(&b.kind)))
    });
    let initial: Vec<(String, String)> = script
        .objects
        .iter()
        .filter_map(|object| {
            object
                .rests_on
                .as_ref()
                .map(|support| (object.name.clone(), support.clone()))
        })
        .collect();
    let units = derive_units(round(duration, 4), &initial, &events);

    let mut demo = Demo {
        params: params.clone(),
        names,
        sizes: script.objects.iter().map(|object| object.size).collect(),
        world: simulated.world,
        holds: simulated.holds,
        in_hand: simulated.in_hand,
        rests: simulated.rests,
        start_s,
        frames,
        duration,
        truth: Truth {
            scenario: params.scenario.clone(),
            rate_hz: params.rate_hz,
            noise: params.noise.as_str().to_owned(),
            hands: Hands {
                right: HAND_NAMES[0].to_owned(),
                left: HAND_NAMES[1].to_owned(),
            },
            units,
            events,
            final_poses: BTreeMap::new(),
        },
    };
    let last = demo.true_poses(duration);
    for (entity, pose) in last.iter().enumerate().skip(2) {
        let mut numbers = components(pose);
        for value in &mut numbers {
            *value = round(*value, 6);
        }
        demo.truth
            .final_poses
            .insert(demo.names[entity].clone(), numbers);
    }
    Ok(demo)
}

/// The events of a take cut to `[from, to]` (simulation time): what is open at `from` moved
/// to it, a `release` at `to` for every hold still open there, the rest left out.
fn cut_events(simulated: &Simulated, from: f64, to: f64) -> Result<Vec<RawEvent>, SynthError> {
    if let Some(hold) = simulated.holds.iter().find(|hold| hold.end <= from) {
        // Its effects (what it placed where) would have to become the initial scene.
        return Err(SynthError::Script(format!(
            "the take is cut at {from:.3} s, after a hold that ends at {:.3} s",
            hold.end
        )));
    }
    let open = |hand: usize, object: usize, t: f64| {
        simulated.holds.iter().any(|hold| {
            hold.hand == hand && hold.object == object && hold.start <= t && t < hold.end
        })
    };
    let mut out = Vec::new();
    for event in &simulated.events {
        if event.time > to {
            continue;
        }
        if event.time >= from {
            out.push(event.clone());
            continue;
        }
        let persists = match event.kind {
            Kind::Grasp | Kind::Place => open(event.hand, event.object, from),
            Kind::Approach => {
                open(event.hand, event.object, from)
                    && !simulated.events.iter().any(|later| {
                        later.kind == Kind::Leave
                            && later.hand == event.hand
                            && later.object == event.object
                            && later.on == event.on
                            && later.time > event.time
                            && later.time < from
                    })
            }
            Kind::Assemble => true,
            Kind::Pour | Kind::Stir | Kind::Wipe | Kind::Drink | Kind::Leave | Kind::Release => {
                false
            }
        };
        if persists {
            out.push(RawEvent {
                time: from,
                ..event.clone()
            });
        }
    }
    for hold in simulated
        .holds
        .iter()
        .filter(|hold| hold.start <= to && to < hold.end)
    {
        out.push(RawEvent {
            time: to,
            kind: Kind::Release,
            hand: hold.hand,
            object: hold.object,
            on: On::Nothing,
        });
    }
    Ok(out)
}

impl Demo {
    /// The parameters it was generated with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Entity names: `right_hand`, `left_hand`, then the objects.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The extents of an object (its x, y and z sizes, metres), by entity name.
    pub fn object_size(&self, name: &str) -> Option<[f64; 3]> {
        let index = self.names.iter().skip(2).position(|n| n == name)?;
        self.sizes.get(index).copied()
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// Time of the last frame, seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The ground truth.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// The body simulated for an output entity (the hands swap when mirrored).
    fn body(&self, entity: usize) -> usize {
        match (entity, self.params.mirror) {
            (0, true) => LEFT,
            (1, true) => RIGHT,
            _ => entity,
        }
    }

    fn entity(&self, body: usize) -> usize {
        self.body(body)
    }

    /// Every entity's true pose at `t` (with tremor, without sensor noise), entity order.
    pub fn true_poses(&self, t: f64) -> Vec<Pose> {
        let mut bodies = Vec::with_capacity(self.names.len());
        self.world.frame(self.start_s + t, &mut bodies);
        self.to_entities(&bodies)
    }

    fn to_entities(&self, bodies: &[Pose]) -> Vec<Pose> {
        (0..self.names.len())
            .map(|entity| {
                let pose = bodies[self.body(entity)];
                if self.params.mirror {
                    mirror(&pose)
                } else {
                    pose
                }
            })
            .collect()
    }

    /// The output side of a simulated hand.
    fn side(&self, hand: usize) -> Side {
        if self.entity(hand) == 0 {
            Side::Right
        } else {
            Side::Left
        }
    }

    /// Every hold, in output terms (a hold cut by the take's start or end clipped to it).
    pub fn holds(&self) -> Vec<HoldInfo> {
        self.holds
            .iter()
            .filter(|hold| hold.end >= self.start_s && hold.start <= self.start_s + self.duration)
            .map(|hold| HoldInfo {
                hand: self.side(hold.hand),
                entity: hold.object,
                start: (hold.start - self.start_s).max(0.0),
                end: (hold.end - self.start_s).min(self.duration),
                offset: if self.params.mirror {
                    mirror(&hold.offset)
                } else {
                    hold.offset
                },
            })
            .collect()
    }

    /// Every stretch of in-hand motion, in output terms.
    pub fn in_hand(&self) -> Vec<InHandInfo> {
        self.in_hand
            .iter()
            .map(|motion| InHandInfo {
                hand: self.side(motion.hand),
                entity: motion.object,
                start: motion.start - self.start_s,
                end: motion.end - self.start_s,
                shift_m: motion.shift_m,
                turn_rad: motion.turn_rad,
                frequency_hz: motion.frequency_hz,
            })
            .collect()
    }

    /// Every rest of a hand on the table beside an object it does not hold, in output terms.
    pub fn rests_beside(&self) -> Vec<RestInfo> {
        self.rests
            .iter()
            .map(|rest| RestInfo {
                hand: self.side(rest.hand),
                entity: rest.object,
                start: rest.start - self.start_s,
                end: rest.end - self.start_s,
            })
            .collect()
    }

    /// The frames, with the noise profile applied, in time order.
    pub fn frames(&self) -> Frames<'_> {
        let holds: Vec<(usize, f64, f64)> = self
            .holds()
            .iter()
            .map(|hold| (hold.entity, hold.start, hold.end))
            .collect();
        Frames {
            demo: self,
            index: 0,
            noiser: Noiser::new(
                self.params.noise,
                self.params.seed,
                self.names.len(),
                1.0 / self.params.rate_hz,
                &holds,
            ),
            bodies: Vec::with_capacity(self.names.len()),
        }
    }

    /// The recording in Duet's IR (what a reader of any written file gives back, up to the
    /// file's rounding). Its format is reported as canonical CSV, its frame as `world`.
    pub fn recording(&self) -> Recording {
        let mut builder = RecordingBuilder::new();
        let ids: Vec<_> = self.names.iter().map(|name| builder.entity(name)).collect();
        for frame in self.frames() {
            for (id, pose) in ids.iter().zip(&frame.poses) {
                if let Some(pose) = pose {
                    builder.push(*id, frame.time, *pose);
                }
            }
        }
        let mut recording = match builder.finish(
            SourceFormat::Csv,
            "world".into(),
            TimeSource::TimeColumn,
            Some(self.params.rate_hz),
        ) {
            Some(recording) => recording,
            // Every demonstration has at least its first frame.
            None => Recording {
                format: SourceFormat::Csv,
                frame: "world".into(),
                time_source: TimeSource::TimeColumn,
                time_origin_s: 0.0,
                declared_rate_hz: Some(self.params.rate_hz),
                entities: Vec::new(),
                tracks: Vec::new(),
                duplicates_merged: 0,
                duplicates_conflicting: 0,
                warnings: Vec::new(),
                notes: Vec::new(),
            },
        };
        for (entity, role) in recording
            .entities
            .iter_mut()
            .zip([Role::RightHand, Role::LeftHand])
        {
            entity.role = role;
        }
        recording
    }

    /// The scene manifest (`<stem>.scene.toml`) that names the hands.
    pub fn manifest(&self, stem: &str) -> String {
        format!(
            "# Scene manifest of a synthetic demonstration, written by:\n#   {}\n# Ground truth: {stem}.truth.json\n[hands]\nright = \"{}\"\nleft = \"{}\"\n",
            self.params.command_line(),
            HAND_NAMES[0],
            HAND_NAMES[1]
        )
    }
}

/// The frames of a demonstration, generated one at a time.
pub struct Frames<'a> {
    demo: &'a Demo,
    index: usize,
    noiser: Noiser,
    bodies: Vec<Pose>,
}

impl Frames<'_> {
    /// The occlusion the noise profile placed: (entity, start, end).
    pub fn occlusion(&self) -> Option<(usize, f64, f64)> {
        self.noiser.occlusion()
    }
}

impl Iterator for Frames<'_> {
    type Item = Frame;

    fn next(&mut self) -> Option<Frame> {
        let demo = self.demo;
        if self.index >= demo.frames {
            return None;
        }
        let time = self.index as f64 / demo.params.rate_hz;
        demo.world.frame(demo.start_s + time, &mut self.bodies);
        let truth = demo.to_entities(&self.bodies);
        let edge = self.index == 0 || self.index + 1 == demo.frames;
        let mut poses = Vec::with_capacity(truth.len());
        self.noiser.apply(time, edge, &truth, &mut poses);
        self.index += 1;
        Some(Frame { time, poses })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.demo.frames - self.index;
        (left, Some(left))
    }
}
