//! Progress on stderr for commands that take more than a moment: one bar over the stages of a
//! compile (read, condition, detect interactions, plan, emit), with the stage's name and the
//! frames per second of the stage just finished.
//!
//! Nothing is drawn when stderr is not a terminal (pipes, CI, tests), nor for short inputs,
//! whose compile is over before a bar could be read.

use std::io::IsTerminal as _;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Inputs shorter than this (frames × entities) compile too fast for a bar to help.
const LONG_INPUT_SAMPLES: usize = 500_000;

/// A bar over a fixed list of stages; inert when stderr is not a terminal.
pub struct Stages {
    bar: Option<ProgressBar>,
    started: Instant,
    frames: usize,
    current: String,
}

impl Stages {
    /// A bar over `count` stages, drawn only on a terminal.
    pub fn new(count: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(count), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{bar:20}] {pos}/{len} {msg} ({elapsed})")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            bar.set_message("reading");
            bar.enable_steady_tick(std::time::Duration::from_millis(120));
            bar
        });
        Stages {
            bar,
            started: Instant::now(),
            frames: 0,
            current: "reading".into(),
        }
    }

    /// Tells the bar how large the input is; a short one hides the bar for good.
    pub fn input(&mut self, frames: usize, entities: usize) {
        self.frames = frames;
        if frames.saturating_mul(entities.max(1)) < LONG_INPUT_SAMPLES
            && let Some(bar) = self.bar.take()
        {
            bar.finish_and_clear();
        }
    }

    /// The previous stage is done and `stage` begins.
    pub fn stage(&mut self, stage: &str) {
        let Some(bar) = &self.bar else { return };
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = if self.frames > 0 && elapsed > 0.0 {
            format!(
                " ({} ran at {:.0} frames/s)",
                self.current,
                self.frames as f64 / elapsed
            )
        } else {
            String::new()
        };
        bar.inc(1);
        bar.set_message(format!("{stage}{rate}"));
        self.current = stage.to_owned();
        self.started = Instant::now();
    }

    /// All stages are done: the bar goes away before the summary line is printed.
    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}
