//! Finding and reading a recording: the IO half of every command that reads one.
//!
//! It finds and parses the manifest, hands the file (memory-mapped, or streamed for CSV) or
//! the folder (a KIT take, or BVH files on one clock) to a [`Session`] of the driver, and runs the read and conditioning stages.
//! Every rule and parameter is the driver's; this module only opens files.

use std::fs;
use std::path::{Path, PathBuf};

use duet_driver::{FileSource, Input, Options, Session};
use duet_frontend::manifest::{self, ManifestFile};
use duet_frontend::scene::SceneReport;
use duet_frontend::{Place, ReadError};
use duet_ir::{Recording, SampledRecording};

use crate::RecordingArgs;

/// A recording read, with its manifest applied and conditioned onto a clock.
pub struct Loaded {
    /// The session that read it: its options, manifest and parameters.
    pub session: Session,
    /// The recording as read (after the manifest: roles, aliases, ignored entities).
    pub recording: Recording,
    /// The same on the uniform clock.
    pub sampled: SampledRecording,
    /// How the hands were chosen and what was ignored.
    pub scene: SceneReport,
    /// The manifest used, if any.
    pub manifest_path: Option<String>,
}

/// The driver session for the recording named by `args`: its manifest found and applied, the
/// command line's options set.
pub fn session(args: &RecordingArgs) -> Result<Session, ReadError> {
    let path = &args.path;
    let display = path.display().to_string();
    let metadata = fs::metadata(path).map_err(|error| io_error(&display, &error))?;
    let manifest = find_manifest(path, metadata.is_dir(), args.scene.as_deref())?;
    let session = Session::new(display).with_options(Options {
        frame: args.frame.clone(),
        topics: args.topics.clone(),
        rate_hz: args.rate,
        right_hand: args.right_hand.clone(),
        left_hand: args.left_hand.clone(),
        max_gap_s: args.max_gap,
        max_speed_m_per_s: args.max_speed,
    });
    match manifest {
        Some(manifest) => session.with_manifest(manifest),
        None => Ok(session),
    }
}

/// Reads the recording named by `args` and conditions it.
pub fn load(args: &RecordingArgs) -> Result<Loaded, ReadError> {
    let session = session(args)?;
    let path = &args.path;
    let read = if path.is_dir() {
        session.read(Input::Folder(&DiskFolder { root: path.clone() }))?
    } else {
        session.read(Input::File(&DiskFile { path }))?
    };
    let sampled = session.condition(&read.recording)?;
    Ok(Loaded {
        manifest_path: session.manifest().map(|manifest| manifest.file.clone()),
        session,
        recording: read.recording,
        sampled,
        scene: read.scene,
    })
}

/// A recording file on disk: CSV is streamed (memory holds the samples, not the text), the
/// binary formats are memory-mapped.
struct DiskFile<'a> {
    path: &'a Path,
}

impl FileSource for DiskFile<'_> {
    fn head(&self) -> std::io::Result<Vec<u8>> {
        read_head(self.path)
    }

    fn stream(&self) -> std::io::Result<Box<dyn std::io::Read + '_>> {
        Ok(Box::new(fs::File::open(self.path)?))
    }

    fn bytes(&self) -> std::io::Result<Box<dyn AsRef<[u8]> + '_>> {
        Ok(Box::new(MappedFile::open(self.path)?))
    }
}

/// The first bytes of a file, enough to tell its format.
fn read_head(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(512);
    fs::File::open(path)?.take(512).read_to_end(&mut head)?;
    Ok(head)
}

fn io_error(display: &str, error: &std::io::Error) -> ReadError {
    ReadError::error(
        duet_ir::Code::Io,
        display,
        Place::File,
        format!("cannot read: {error}"),
    )
}

/// The manifest beside a recording: `--scene`, else `<stem>.scene.toml`, else `scene.toml` in
/// its folder. For a folder recording (KIT, BVH), `scene.toml` inside it or `<folder>.scene.toml`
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
}

impl AsRef<[u8]> for MappedFile {
    fn as_ref(&self) -> &[u8] {
        match self {
            MappedFile::Mapped(map) => map,
            MappedFile::Empty => &[],
        }
    }
}

/// A take folder on disk (KIT or BVH).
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
