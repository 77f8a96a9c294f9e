//! `duet synth`: writes a synthetic demonstration (in the format its name asks for), its scene
//! manifest and its ground truth, all from `duet-synth`; this module only parses the options
//! and does the file IO.

use std::fmt::Display;
use std::fs;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use duet_synth::scenarios;
use duet_synth::write::{Encoding, Format, Layout};
use duet_synth::{Noise, Params};

/// Options of `duet synth`.
#[derive(Debug, Clone, Args)]
pub struct SynthArgs {
    /// The scenario (see --list), or `bench` for the large benchmark recording.
    pub scenario: Option<String>,
    /// List the scenarios with one line each.
    #[arg(long)]
    pub list: bool,
    /// Seed of every random choice (motion and noise).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Noise profile: none, mocap or markerless.
    #[arg(long, default_value = "mocap", value_name = "PROFILE")]
    pub noise: String,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 60.0, value_name = "HZ")]
    pub rate: f64,
    /// Swap the hands' roles (the geometry mirrored across the demonstrator's sagittal plane).
    #[arg(long)]
    pub mirror: bool,
    /// MCAP message encoding: json, protobuf or cdr (default json).
    #[arg(long, value_name = "ENCODING")]
    pub encoding: Option<String>,
    /// bench: duration in seconds (default 600).
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// bench: number of objects (default 20).
    #[arg(long, value_name = "N")]
    pub objects: Option<usize>,
    /// The recording to write: .csv, .motive.csv, .mcap or .bvh. The manifest <stem>.scene.toml and
    /// the truth <stem>.truth.json are written beside it.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: Option<PathBuf>,
}

/// Prints an error the way `main` does and gives the exit status: for commands whose error
/// type is not the frontend's.
pub fn exit(result: Result<(), impl Display>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(1)
        }
    }
}

fn listing() -> String {
    let width = scenarios::all()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max(5);
    let mut out = String::new();
    for scenario in scenarios::all() {
        out.push_str(&format!(
            "{:width$}  {}\n",
            scenario.name, scenario.description
        ));
    }
    out.push_str(&format!(
        "{:width$}  the benchmark: both hands move --objects blocks about for --duration seconds\n",
        "bench"
    ));
    out
}

/// Runs `duet synth`.
pub fn run(args: &SynthArgs) -> Result<(), String> {
    if args.list {
        let _ = std::io::stdout().write_all(listing().as_bytes());
        return Ok(());
    }
    let Some(scenario) = args.scenario.clone() else {
        return Err(
            "no scenario given; expected a scenario name (`duet synth --list` lists them)".into(),
        );
    };
    let Some(output) = args.output.clone() else {
        return Err(
            "no output given; expected -o OUT with OUT ending in .csv, .motive.csv, .mcap or .bvh"
                .into(),
        );
    };
    let noise = Noise::parse(&args.noise).map_err(|e| e.to_string())?;
    let encoding = args
        .encoding
        .as_deref()
        .map(Encoding::parse)
        .transpose()
        .map_err(|e| e.to_string())?;
    let bench = if scenario == "bench" {
        Some((args.duration.unwrap_or(600.0), args.objects.unwrap_or(20)))
    } else {
        if args.duration.is_some() || args.objects.is_some() {
            return Err(format!(
                "--duration and --objects are for `duet synth bench`, not the scenario '{scenario}'"
            ));
        }
        None
    };
    let display = output.display().to_string();
    let (format, stem) = Format::from_name(&display, encoding).map_err(|e| e.to_string())?;
    let params = Params {
        scenario,
        seed: args.seed,
        noise,
        rate_hz: args.rate,
        mirror: args.mirror,
        bench,
    };
    let started = Instant::now();
    let demo = duet_synth::generate(&params).map_err(|e| e.to_string())?;
    let stem_name = Path::new(&stem)
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let layout = Layout {
        names: demo.names().to_vec(),
        rate_hz: params.rate_hz,
        frames: demo.frame_count(),
        take: stem_name.clone(),
    };
    let cannot = |file: &str, error: &dyn Display| format!("{file}: cannot write: {error}");
    let file = fs::File::create(&output).map_err(|e| cannot(&display, &e))?;
    let writer = BufWriter::with_capacity(1 << 20, file);
    let mut writer = duet_synth::write::write(format, &layout, demo.frames(), writer)
        .map_err(|e| cannot(&display, &e))?;
    writer.flush().map_err(|e| cannot(&display, &e))?;
    let manifest = format!("{stem}.scene.toml");
    let mut manifest_text = demo.manifest(&stem_name);
    if format == Format::Bvh {
        // BVH cannot state its unit; without this line the reader would guess it.
        manifest_text.push_str("[units]\nlength = \"m\"    # BVH does not state its unit\n");
    }
    fs::write(&manifest, manifest_text).map_err(|e| cannot(&manifest, &e))?;
    let truth = format!("{stem}.truth.json");
    fs::write(&truth, demo.truth().to_json()).map_err(|e| cannot(&truth, &e))?;
    let what = match format {
        Format::Csv => "canonical CSV".to_owned(),
        Format::Motive => "Motive CSV".to_owned(),
        Format::Mcap(encoding) => format!("MCAP ({})", encoding.as_str()),
        Format::Bvh => "BVH".to_owned(),
    };
    let poses = demo.frame_count() * demo.names().len();
    let message = format!(
        "wrote {display} ({what}: {} entities, {} frames at {} Hz, {:.2} s, {poses} poses), {manifest}, {truth}\n",
        demo.names().len(),
        demo.frame_count(),
        params.rate_hz,
        demo.duration()
    );
    let _ = std::io::stdout().write_all(message.as_bytes());
    // Timing goes to stderr so that stdout stays deterministic.
    if params.bench.is_some() {
        eprintln!(
            "generated and written in {:.2} s",
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
