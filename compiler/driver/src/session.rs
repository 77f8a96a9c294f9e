//! A [`Session`]: one recording's options and parameters, and one method per stage of the
//! pipeline, each returning that stage's IR checked by its validator.
//!
//! ```text
//! Input ──read──▶ Recording ──condition──▶ SampledRecording ──detect──▶ SceneGraphs
//!       ──actions──▶ Actions (Coordination, robots, warnings) ──plan──▶ ValidPlan
//! ```
//!
//! [`Session::analyse`] runs the stages up to the actions, [`Session::compile`] to the plan.
//! Every rule between stages lives here (a demonstration without a grasp yields no plan; one
//! that ends with a hand still holding is refused), so the command line, the evaluation, the
//! benchmarks and the tests apply the same rules.

use std::io::Read;

use duet_backends::ValidPlan;
use duet_frontend::manifest::ManifestFile;
use duet_frontend::scene::{HandOverrides, SceneReport};
use duet_frontend::{
    Format, Place, ReadError, ReadOptions, bvh, detect_folder_format, detect_format, kit,
};
use duet_ir::{
    Code, Coordination, Diagnostic, Node, Plan, Recording, Robots, SampledRecording, SceneGraphs,
    Side, SourceFormat,
};
use duet_passes::ConditioningParams;

use crate::registry::Parameters;

/// Options that come from the command line rather than the manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// MCAP: the fixed frame to express every pose in (default: the root of the tf tree).
    pub frame: Option<String>,
    /// MCAP: read only these topics (all when empty).
    pub topics: Vec<String>,
    /// The uniform clock's rate (Hz), over the manifest's `rate_hz`; for a KIT take, which
    /// has no timestamps, its frame rate instead.
    pub rate_hz: Option<f64>,
    /// The entity that is the right hand, over the manifest.
    pub right_hand: Option<String>,
    /// The entity that is the left hand, over the manifest.
    pub left_hand: Option<String>,
    /// Longest gap still interpolated (s), over the manifest.
    pub max_gap_s: Option<f64>,
    /// Samples implying a faster motion are dropped (m/s), over the manifest.
    pub max_speed_m_per_s: Option<f64>,
}

/// A recording file, read through the caller (the driver does no IO): its first bytes tell
/// the format, then the reader takes it as a stream (CSV) or as bytes (MCAP, Motive).
pub trait FileSource {
    /// The first bytes of the file (512 are enough to tell any format).
    fn head(&self) -> std::io::Result<Vec<u8>>;
    /// The file as a stream, for readers that keep the samples, not the text.
    fn stream(&self) -> std::io::Result<Box<dyn Read + '_>>;
    /// The whole file as bytes (a memory map, for big files).
    fn bytes(&self) -> std::io::Result<Box<dyn AsRef<[u8]> + '_>>;
}

/// A recording in memory.
impl FileSource for Vec<u8> {
    fn head(&self) -> std::io::Result<Vec<u8>> {
        Ok(self[..self.len().min(512)].to_vec())
    }

    fn stream(&self) -> std::io::Result<Box<dyn Read + '_>> {
        Ok(Box::new(self.as_slice()))
    }

    fn bytes(&self) -> std::io::Result<Box<dyn AsRef<[u8]> + '_>> {
        Ok(Box::new(self.as_slice()))
    }
}

/// What a session reads a recording from.
#[derive(Clone, Copy)]
pub enum Input<'a> {
    /// One file: canonical CSV, MCAP, an OptiTrack Motive export or a BVH file.
    File(&'a dyn FileSource),
    /// A folder of files: a KIT Bimanual Actions take, or BVH files sharing one clock.
    Folder(&'a dyn kit::Folder),
}

/// A recording as read, with its manifest applied: hands, aliases, ignored entities.
#[derive(Debug, Clone)]
pub struct ReadRecording {
    /// The recording.
    pub recording: Recording,
    /// How the hands were chosen and what was ignored.
    pub scene: SceneReport,
}

/// The robot actions of a demonstration: its units and primitives allocated to two arms.
#[derive(Debug, Clone)]
pub struct Actions {
    /// Units, modes and primitives, arms allocated, grasps retargeted.
    pub coordination: Coordination,
    /// The two arms: the manifest's `[robots]`, else side by side on the table.
    pub robots: Robots,
    /// A warning for every pose no arm reaches and every grasp that brings the arms too close.
    pub warnings: Vec<Diagnostic>,
}

/// A demonstration through the analysis: every IR from the recording to the actions.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The recording as read.
    pub recording: Recording,
    /// How the hands were chosen and what was ignored.
    pub scene_report: SceneReport,
    /// The recording on the uniform clock.
    pub sampled: SampledRecording,
    /// The per-frame scene graphs.
    pub scene: SceneGraphs,
    /// Units, primitives, arms.
    pub actions: Actions,
}

/// A demonstration compiled: its analysis and its checked plan.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// Every IR up to the actions.
    pub analysis: Analysis,
    /// The plan, its standard subtrees expanded, checked against the catalog.
    pub plan: ValidPlan,
}

/// A hand that still holds something when the recording ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StillHeld {
    /// The hand.
    pub side: Side,
    /// What it holds.
    pub object: Node,
    /// The first frame of the run of units in which it holds it.
    pub since: usize,
}

/// One recording's compilation: its name, options and parameters.
#[derive(Debug, Clone)]
pub struct Session {
    source: String,
    options: Options,
    manifest: Option<ManifestFile>,
    parameters: Parameters,
    robots: Option<Robots>,
}

impl Session {
    /// A session for the recording named `source` (as the user gave it: every diagnostic names
    /// it), with the default parameters and no manifest.
    pub fn new(source: impl Into<String>) -> Session {
        Session {
            source: source.into(),
            options: Options::default(),
            manifest: None,
            parameters: Parameters::default(),
            robots: None,
        }
    }

    /// The same with the command line's `options`.
    pub fn with_options(mut self, options: Options) -> Session {
        self.options = options;
        self
    }

    /// The same with a scene manifest: its `[analysis]` values checked and set, its
    /// `[robots]` placed.
    pub fn with_manifest(mut self, manifest: ManifestFile) -> Result<Session, Diagnostic> {
        self.parameters.apply_manifest(&manifest)?;
        self.robots = robots_of(&manifest)?;
        self.manifest = Some(manifest);
        Ok(self)
    }

    /// The recording's name as given.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The manifest in force, if any.
    pub fn manifest(&self) -> Option<&ManifestFile> {
        self.manifest.as_ref()
    }

    /// The parameters in force: defaults, then the manifest's.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The parameters, to set by name ([`Parameters::set`]) or by field.
    pub fn parameters_mut(&mut self) -> &mut Parameters {
        &mut self.parameters
    }

    /// Reads the recording and applies the manifest (hands, aliases, ignored entities).
    pub fn read(&self, input: Input<'_>) -> Result<ReadRecording, Diagnostic> {
        let source = &self.source;
        let io_error = |error: std::io::Error| {
            Diagnostic::error(
                Code::Io,
                source,
                Place::File,
                format!("cannot read: {error}"),
            )
        };
        let length_unit = match &self.manifest {
            Some(manifest) => manifest.length_unit()?,
            None => None,
        };
        let joints = self
            .manifest
            .as_ref()
            .map(ManifestFile::bvh_joints)
            .unwrap_or_default();
        let mut options = ReadOptions {
            length_unit,
            frame: self.options.frame.clone(),
            topics: self.options.topics.clone(),
            frame_rate_hz: None,
            joints,
        };
        let mut recording = match input {
            Input::Folder(folder) => {
                let names = folder.list("").map_err(io_error)?.unwrap_or_default();
                match detect_folder_format(names.iter().map(String::as_str)) {
                    Format::Bvh => bvh::read_folder(folder, &options)
                        .map_err(|error| error.or_code(Code::Bvh))?,
                    Format::Kit | Format::Csv | Format::Mcap | Format::Motive => {
                        options.frame_rate_hz = self.options.rate_hz;
                        kit::read(folder, &options).map_err(|error| error.or_code(Code::Kit))?
                    }
                }
            }
            Input::File(file) => {
                let head = file.head().map_err(io_error)?;
                match detect_format(source, &head, false) {
                    Format::Csv => {
                        let stream = file.stream().map_err(io_error)?;
                        duet_frontend::csv::read(source, stream, &options)
                            .map_err(|error| error.or_code(Code::Csv))?
                    }
                    Format::Mcap => {
                        let bytes = file.bytes().map_err(io_error)?;
                        duet_frontend::mcap::read(source, (*bytes).as_ref(), &options)
                            .map_err(|error| error.or_code(Code::Mcap))?
                    }
                    Format::Motive => {
                        let bytes = file.bytes().map_err(io_error)?;
                        duet_frontend::motive::read(source, (*bytes).as_ref(), &options)
                            .map_err(|error| error.or_code(Code::Motive))?
                    }
                    Format::Bvh => {
                        let bytes = file.bytes().map_err(io_error)?;
                        bvh::read(source, (*bytes).as_ref(), &options)
                            .map_err(|error| error.or_code(Code::Bvh))?
                    }
                    Format::Kit => {
                        return Err(Diagnostic::error(
                            Code::Kit,
                            source,
                            Place::File,
                            "a KIT take is a folder, not a file",
                        )
                        .expected("the take folder that holds 3d_objects/"));
                    }
                }
            }
        };
        if recording.format != SourceFormat::Bvh
            && let Some(manifest) = &self.manifest
            && let Some(first) = manifest.manifest.bvh.joints.first()
        {
            // Said, not silently dropped: the table only means something for skeletons.
            recording.warnings.push(Diagnostic::warning(
                Code::Manifest,
                format!(
                    "{}:{}: [bvh] joints is ignored: the recording is not BVH",
                    manifest.file,
                    manifest.line_of(&first.span())
                ),
            ));
        }
        let overrides = HandOverrides {
            right: self.options.right_hand.clone(),
            left: self.options.left_hand.clone(),
        };
        let scene =
            duet_frontend::scene::apply(&mut recording, source, self.manifest.as_ref(), &overrides)
                .map_err(|error| error.or_code(Code::Manifest))?;
        if let Err(error) = duet_ir::validate_recording(&recording) {
            return Err(self.internal(format!("the reader produced an invalid recording: {error}")));
        }
        Ok(ReadRecording { recording, scene })
    }

    /// The conditioning parameters in force for `recording`: the command line's over the
    /// manifest's over the defaults (a KIT take's `--rate` is its frame rate, already
    /// declared, so it does not resample).
    pub fn conditioning_params(
        &self,
        recording: &Recording,
    ) -> Result<ConditioningParams, Diagnostic> {
        let set = self.parameters.conditioning;
        let params = ConditioningParams {
            rate_hz: if recording.format == SourceFormat::Kit {
                set.rate_hz
            } else {
                self.options.rate_hz.or(set.rate_hz)
            },
            max_gap_s: self.options.max_gap_s.unwrap_or(set.max_gap_s),
            max_speed_m_per_s: self
                .options
                .max_speed_m_per_s
                .unwrap_or(set.max_speed_m_per_s),
            max_entities: set.max_entities,
        };
        for (what, value) in [
            ("--rate", params.rate_hz),
            ("--max-gap", Some(params.max_gap_s)),
            ("--max-speed", Some(params.max_speed_m_per_s)),
        ] {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(Diagnostic::error(
                    Code::Parameter,
                    &self.source,
                    Place::File,
                    format!("{what} {value} is not allowed"),
                )
                .expected("a positive number"));
            }
        }
        Ok(params)
    }

    /// Puts every entity on one uniform clock.
    pub fn condition(&self, recording: &Recording) -> Result<SampledRecording, Diagnostic> {
        let params = self.conditioning_params(recording)?;
        let sampled = duet_passes::condition(recording, &params).map_err(|error| {
            let place = match error.entity() {
                Some((name, time)) => Place::Entity {
                    name: name.to_owned(),
                    time_s: Some(time),
                },
                None => Place::File,
            };
            Diagnostic::error(Code::Clock, &self.source, place, error.to_string())
                .expected(error.expected())
        })?;
        if let Err(error) = duet_ir::validate_sampled(&sampled) {
            return Err(self.internal(format!("conditioning produced invalid samples: {error}")));
        }
        Ok(sampled)
    }

    /// The per-frame scene graphs of both hands.
    pub fn detect(&self, sampled: &SampledRecording) -> Result<SceneGraphs, Diagnostic> {
        let scene = duet_passes::detect_interactions(sampled, &self.parameters.analysis);
        duet_ir::validate_scene(&scene, sampled)
            .map_err(|error| self.internal(error.to_string()))?;
        Ok(scene)
    }

    /// The two arms: the manifest's `[robots]`, else side by side on the table.
    pub fn robots(&self, sampled: &SampledRecording) -> Robots {
        self.robots
            .unwrap_or_else(|| duet_passes::default_robots(sampled))
    }

    /// The units and primitives, allocated to the robots, with a warning for every pose no arm
    /// reaches.
    pub fn actions(&self, sampled: &SampledRecording, scene: &SceneGraphs) -> Actions {
        let robots = self.robots(sampled);
        let (coordination, mut warnings) = duet_passes::plan_actions(
            sampled,
            scene,
            &self.parameters.plan,
            &robots,
            &self.parameters.runtime,
        );
        warnings.extend(cut_hold_warnings(&coordination, scene, sampled));
        Actions {
            coordination,
            robots,
            warnings,
        }
    }

    /// Every stage from the input to the actions.
    pub fn analyse(&self, input: Input<'_>) -> Result<Analysis, Diagnostic> {
        let read = self.read(input)?;
        let sampled = self.condition(&read.recording)?;
        let scene = self.detect(&sampled)?;
        let actions = self.actions(&sampled, &scene);
        Ok(Analysis {
            recording: read.recording,
            scene_report: read.scene,
            sampled,
            scene,
            actions,
        })
    }

    /// The plan as lowered: one subtree per unit, the prelude's standard subtrees as calls
    /// (what `--emit dsl` prints).
    pub fn lower(
        &self,
        coordination: &Coordination,
        scene: &SceneGraphs,
        sampled: &SampledRecording,
    ) -> Plan {
        duet_passes::lower_plan(coordination, scene, sampled)
    }

    /// The rule a demonstration's actions must keep to give a plan: some hand grasps
    /// something. (A recording cut mid-hold gives a plan that starts or ends holding, with a
    /// warning: [`cut_hold_warnings`].)
    pub fn check_plannable(&self, coordination: &Coordination) -> Result<(), Diagnostic> {
        if coordination.primitives.is_empty() {
            return Err(no_plan(&self.source));
        }
        Ok(())
    }

    /// The plan of a demonstration's actions: the rules checked ([`Session::check_plannable`]),
    /// lowered, expanded from the prelude, validated against the catalog.
    pub fn plan(
        &self,
        coordination: &Coordination,
        scene: &SceneGraphs,
        sampled: &SampledRecording,
    ) -> Result<ValidPlan, Diagnostic> {
        self.check_plannable(coordination)?;
        self.check(self.lower(coordination, scene, sampled))
    }

    /// A lowered plan (its standard subtrees as calls) expanded from the prelude and checked
    /// against the catalog; a failure is Duet's own bug.
    pub fn check(&self, lowered: Plan) -> Result<ValidPlan, Diagnostic> {
        checked_plan(lowered)
            .map_err(|error| self.internal(format!("the plan is invalid: {error}")))
    }

    /// Every stage from the input to the checked plan.
    pub fn compile(&self, input: Input<'_>) -> Result<Compiled, Diagnostic> {
        let analysis = self.analyse(input)?;
        let plan = self.plan(
            &analysis.actions.coordination,
            &analysis.scene,
            &analysis.sampled,
        )?;
        Ok(Compiled { analysis, plan })
    }

    fn internal(&self, message: String) -> Diagnostic {
        Diagnostic::error(
            Code::Internal,
            &self.source,
            Place::File,
            format!("internal error: {message}"),
        )
    }
}

/// A lowered plan expanded from the prelude and checked against the catalog; the problem as
/// text.
pub fn checked_plan(lowered: Plan) -> Result<ValidPlan, String> {
    let plan = duet_dsl::expand(lowered).map_err(|error| error.to_string())?;
    duet_backends::validate(plan).map_err(|error| error.to_string())
}

/// The error of a demonstration in which nobody grasps anything.
pub fn no_plan(source: &str) -> Diagnostic {
    Diagnostic::error(
        Code::NoPlan,
        source,
        Place::File,
        "no hand grasps anything in the demonstration, so it yields no plan",
    )
    .expected("a recording in which a hand manipulates an object (see `duet compile --emit scene`)")
}

/// A warning for each hand that holds something when the recording starts or when it ends:
/// the recording was cut mid-hold. The plan then begins with a grasp of the object where it
/// first appears, or ends with the arm holding it at its last pose.
pub fn cut_hold_warnings(
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Diagnostic> {
    let time = |frame: usize| {
        sampled
            .clock
            .time(frame.min(sampled.clock.frames.saturating_sub(1)))
    };
    // (code, what the hand does, the recording's end and the other end of the hold, the plan)
    let warn = |code: Code, held: StillHeld, [holds, end, other_end, plan]: [&str; 4]| {
        Diagnostic::warning(
            code,
            format!(
                "the {} hand {holds} `{}` when the recording {end} ({other_end} t = {:.2} s): the plan {plan}",
                held.side.as_str(),
                scene.node_name(held.object, sampled),
                time(held.since)
            ),
        )
    };
    let starts = held_from_start(coordination).into_iter().map(|held| {
        warn(
            Code::StartsHolding,
            held,
            [
                "already holds",
                "starts",
                "until",
                "begins with a grasp of it where it first appears",
            ],
        )
    });
    let ends = still_held(coordination).into_iter().map(|held| {
        warn(
            Code::EndsHolding,
            held,
            [
                "still holds",
                "ends",
                "since",
                "ends with its arm holding it at its last pose",
            ],
        )
    });
    starts.chain(ends).collect()
}

/// The hands that hold something in the first unit, right first, each with the end of the run
/// of units in which it holds it (as `since`).
pub fn held_from_start(coordination: &Coordination) -> Vec<StillHeld> {
    held_at_an_end(coordination, false)
}

/// The hands that still hold something in the last unit, right first, each with the start of
/// the run of units in which it holds it.
pub fn still_held(coordination: &Coordination) -> Vec<StillHeld> {
    held_at_an_end(coordination, true)
}

/// The hands that hold something in the first unit (`at_end` false) or the last, right first,
/// each with the other end of the run of units in which it holds it.
fn held_at_an_end(coordination: &Coordination, at_end: bool) -> Vec<StillHeld> {
    let units = &coordination.units;
    let Some(edge) = (if at_end { units.last() } else { units.first() }) else {
        return Vec::new();
    };
    [(Side::Right, edge.right), (Side::Left, edge.left)]
        .into_iter()
        .filter_map(|(side, held)| {
            let object = held?;
            let holds = |unit: &&duet_ir::InteractionUnit| match side {
                Side::Right => unit.right.is_some(),
                Side::Left => unit.left.is_some(),
            };
            let since = if at_end {
                units
                    .iter()
                    .rev()
                    .take_while(holds)
                    .last()
                    .map_or(edge.start, |unit| unit.start)
            } else {
                units
                    .iter()
                    .take_while(holds)
                    .last()
                    .map_or(edge.end, |unit| unit.end)
            };
            Some(StillHeld {
                side,
                object,
                since,
            })
        })
        .collect()
}

/// The manifest's `[robots]` table as base poses: both arms or neither.
fn robots_of(manifest: &ManifestFile) -> Result<Option<Robots>, ReadError> {
    let robots = &manifest.manifest.robots;
    let pose = |robot: &duet_frontend::manifest::Robot| {
        let [x, y, z] = robot.position;
        duet_ir::Pose::from_parts(
            nalgebra::Translation3::new(x, y, z),
            nalgebra::UnitQuaternion::from_axis_angle(
                &nalgebra::Vector3::z_axis(),
                robot.yaw_deg.to_radians(),
            ),
        )
    };
    match (&robots.arm_x, &robots.arm_y) {
        (Some(x), Some(y)) => Ok(Some(Robots::at([pose(x), pose(y)]))),
        (None, None) => Ok(None),
        (Some(_), None) | (None, Some(_)) => Err(ReadError::error(
            Code::Manifest,
            &manifest.file,
            Place::Key("[robots]".into()),
            "only one arm is placed",
        )
        .expected(
            "both [robots.arm_x] and [robots.arm_y], or neither (two Pandas side by side by default)",
        )),
    }
}
