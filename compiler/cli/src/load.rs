//! Finding, reading and conditioning a recording: the IO half of every command that reads one.
//!
//! It maps the file, picks the reader, finds and parses the manifest, applies it, and runs the
//! conditioning pass with the parameters in force (command line over manifest over default).

use std::fs;
use std::path::{Path, PathBuf};

use duet_frontend::manifest::{self, CONDITIONING_KEYS, ManifestFile};
use duet_frontend::scene::{self, HandOverrides, SceneReport};
use duet_frontend::{Format, Place, ReadError, ReadOptions, detect_format};
use duet_ir::{Recording, SampledRecording};
use duet_passes::{AnalysisParams, ConditioningParams, PlanParams, condition};

use crate::RecordingArgs;

/// A recording read, with its manifest applied and conditioned onto a clock.
pub struct Loaded {
    /// The recording as read (after the manifest: roles, aliases, ignored entities).
    pub recording: Recording,
    /// The same on the uniform clock.
    pub sampled: SampledRecording,
    /// How the hands were chosen and what was ignored.
    pub scene: SceneReport,
    /// The manifest used, if any.
    pub manifest_path: Option<String>,
    /// The interaction-analysis parameters in force (defaults, then the manifest's
    /// `[analysis]`).
    pub analysis: AnalysisParams,
    /// The parameters of the passes after the analysis (coordination, motion patterns), from
    /// the same table.
    pub plan: PlanParams,
    /// The two arms from the manifest's `[robots]`, when it places them.
    pub robots: Option<duet_ir::Robots>,
}

/// Reads the recording named by `args`.
pub fn load(args: &RecordingArgs) -> Result<Loaded, ReadError> {
    let path = &args.path;
    let display = path.display().to_string();
    let metadata = fs::metadata(path).map_err(|error| io_error(&display, &error))?;

    let manifest = find_manifest(path, metadata.is_dir(), args.scene.as_deref())?;
    let length_unit = match &manifest {
        Some(manifest) => manifest.length_unit()?,
        None => None,
    };
    let mut analysis_params = AnalysisParams::default();
    let mut plan_params = PlanParams::default();
    if let Some(manifest) = &manifest {
        let valid: Vec<&str> = CONDITIONING_KEYS
            .iter()
            .chain(AnalysisParams::NAMES)
            .copied()
            .chain(PlanParams::names())
            .collect();
        manifest.check_analysis_keys(&valid)?;
        for (name, value) in &manifest.manifest.analysis.values {
            // Conditioning keys are not analysis parameters; `set` ignores them.
            let value = *value.get_ref();
            analysis_params.set(name, value);
            plan_params.set(name, value);
        }
    }
    let mut options = ReadOptions {
        length_unit,
        frame: args.frame.clone(),
        topics: args.topics.clone(),
        frame_rate_hz: None,
    };

    let mut recording = if metadata.is_dir() {
        options.frame_rate_hz = args.rate;
        duet_frontend::kit::read(&DiskFolder { root: path.clone() }, &options)?
    } else {
        let head = read_head(path).map_err(|error| io_error(&display, &error))?;
        match detect_format(&display, &head, false) {
            // Streamed: memory holds the samples, not the text.
            Format::Csv => {
                let file = fs::File::open(path).map_err(|error| io_error(&display, &error))?;
                duet_frontend::csv::read(&display, file, &options)?
            }
            Format::Mcap => {
                let bytes = MappedFile::open(path).map_err(|error| io_error(&display, &error))?;
                duet_frontend::mcap::read(&display, bytes.as_slice(), &options)?
            }
            Format::Motive => {
                let bytes = MappedFile::open(path).map_err(|error| io_error(&display, &error))?;
                duet_frontend::motive::read(&display, bytes.as_slice(), &options)?
            }
            Format::Kit => unreachable_format(&display)?,
        }
    };

    let overrides = HandOverrides {
        right: args.right_hand.clone(),
        left: args.left_hand.clone(),
    };
    let scene = scene::apply(&mut recording, &display, manifest.as_ref(), &overrides)?;
    if let Err(error) = duet_ir::validate_recording(&recording) {
        return Err(ReadError::new(
            &display,
            Place::File,
            format!("internal error: the reader produced an invalid recording: {error}"),
        ));
    }

    let analysis = manifest
        .as_ref()
        .map(|manifest| manifest.manifest.analysis.clone())
        .unwrap_or_default();
    let defaults = ConditioningParams::default();
    let params = ConditioningParams {
        // A KIT take's --rate is its frame rate, which is already the declared rate.
        rate_hz: if metadata.is_dir() {
            analysis.rate_hz()
        } else {
            args.rate.or(analysis.rate_hz())
        },
        max_gap_s: args
            .max_gap
            .or(analysis.max_gap_s())
            .unwrap_or(defaults.max_gap_s),
        max_speed_m_per_s: args
            .max_speed
            .or(analysis.max_speed_m_per_s())
            .unwrap_or(defaults.max_speed_m_per_s),
    };
    check_positive(&display, "--rate", params.rate_hz)?;
    check_positive(&display, "--max-gap", Some(params.max_gap_s))?;
    check_positive(&display, "--max-speed", Some(params.max_speed_m_per_s))?;
    let sampled = condition(&recording, &params);
    if let Err(error) = duet_ir::validate_sampled(&sampled) {
        return Err(ReadError::new(
            &display,
            Place::File,
            format!("internal error: conditioning produced invalid samples: {error}"),
        ));
    }
    Ok(Loaded {
        recording,
        sampled,
        scene,
        robots: match &manifest {
            Some(manifest) => robots_of(manifest)?,
            None => None,
        },
        manifest_path: manifest.map(|manifest| manifest.file),
        analysis: analysis_params,
        plan: plan_params,
    })
}

/// The manifest's `[robots]` table as base poses: both arms or neither.
fn robots_of(manifest: &ManifestFile) -> Result<Option<duet_ir::Robots>, ReadError> {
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
        (Some(x), Some(y)) => Ok(Some(duet_ir::Robots { bases: [pose(x), pose(y)], reach_m: duet_passes::PANDA_REACH_M })),
        (None, None) => Ok(None),
        (Some(_), None) | (None, Some(_)) => Err(ReadError::new(&manifest.file, Place::Key("[robots]".into()), "only one arm is placed")
            .expected("both [robots.arm_x] and [robots.arm_y], or neither (two Pandas side by side by default)")),
    }
}

fn unreachable_format(display: &str) -> Result<Recording, ReadError> {
    Err(
        ReadError::new(display, Place::File, "a KIT take is a folder, not a file")
            .expected("the take folder that holds 3d_objects/"),
    )
}

/// The first bytes of a file, enough to tell its format.
fn read_head(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(512);
    fs::File::open(path)?.take(512).read_to_end(&mut head)?;
    Ok(head)
}

fn check_positive(display: &str, what: &str, value: Option<f64>) -> Result<(), ReadError> {
    match value {
        Some(value) if !(value.is_finite() && value > 0.0) => Err(ReadError::new(
            display,
            Place::File,
            format!("{what} {value} is not allowed"),
        )
        .expected("a positive number")),
        _ => Ok(()),
    }
}

fn io_error(display: &str, error: &std::io::Error) -> ReadError {
    ReadError::new(display, Place::File, format!("cannot read: {error}"))
}

/// The manifest beside a recording: `--scene`, else `<stem>.scene.toml`, else `scene.toml` in
/// its folder. For a folder recording (KIT), `scene.toml` inside it or `<folder>.scene.toml`
/// beside it.
fn find_manifest(
    path: &Path,
    is_dir: bool,
    explicit: Option<&Path>,
) -> Result<Option<ManifestFile>, ReadError> {
    let candidates: Vec<PathBuf> = match explicit {
        Some(explicit) => vec![explicit.to_path_buf()],
        None => manifest_candidates(path, is_dir),
    };
    for candidate in candidates {
        let display = candidate.display().to_string();
        match fs::read(&candidate) {
            Ok(bytes) => {
                let text = String::from_utf8(bytes).map_err(|error| {
                    ReadError::new(
                        &display,
                        Place::Byte(error.utf8_error().valid_up_to() as u64),
                        "the manifest is not UTF-8",
                    )
                })?;
                return manifest::parse(&display, &text).map(Some);
            }
            Err(error) if explicit.is_some() || error.kind() != std::io::ErrorKind::NotFound => {
                return Err(io_error(&display, &error));
            }
            Err(_) => {}
        }
    }
    Ok(None)
}

fn manifest_candidates(path: &Path, is_dir: bool) -> Vec<PathBuf> {
    let folder = path.parent().unwrap_or_else(|| Path::new(""));
    let name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut candidates = Vec::new();
    if is_dir {
        candidates.push(path.join("scene.toml"));
        candidates.push(folder.join(format!("{name}.scene.toml")));
        return candidates;
    }
    // "demo.motive.csv" looks for demo.motive.scene.toml, then demo.scene.toml.
    if let Some((stem, _)) = name.rsplit_once('.') {
        candidates.push(folder.join(format!("{stem}.scene.toml")));
    }
    if let Some((base, _)) = name.split_once('.') {
        let candidate = folder.join(format!("{base}.scene.toml"));
        if !candidates.contains(&candidate) {
            candidates.push(candidate);
        }
    }
    candidates.push(folder.join("scene.toml"));
    candidates
}

/// A file's bytes, memory-mapped so that big recordings are not copied onto the heap.
enum MappedFile {
    Mapped(memmap2::Mmap),
    Empty,
}

impl MappedFile {
    fn open(path: &Path) -> std::io::Result<MappedFile> {
        let file = fs::File::open(path)?;
        if file.metadata()?.len() == 0 {
            return Ok(MappedFile::Empty);
        }
        // SAFETY: the map is read-only and lives only while the recording is parsed. Another
        // process truncating the file meanwhile is the one hazard, as with every mmap reader;
        // recordings are finished files.
        #[allow(unsafe_code)]
        let map = unsafe { memmap2::Mmap::map(&file)? };
        Ok(MappedFile::Mapped(map))
    }

    fn as_slice(&self) -> &[u8] {
        match self {
            MappedFile::Mapped(map) => map,
            MappedFile::Empty => &[],
        }
    }
}

/// A KIT take folder on disk.
struct DiskFolder {
    root: PathBuf,
}

impl duet_frontend::kit::Folder for DiskFolder {
    fn display(&self) -> String {
        self.root.display().to_string()
    }

    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>> {
        let folder = self.root.join(sub);
        if !folder.is_dir() {
            return Ok(None);
        }
        let mut names = Vec::new();
        for entry in fs::read_dir(folder)? {
            names.push(entry?.file_name().to_string_lossy().into_owned());
        }
        names.sort();
        Ok(Some(names))
    }

    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        fs::read(self.root.join(sub).join(name))
    }
}
