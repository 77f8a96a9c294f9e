//! What every stage of interaction detection reads, computed once per recording: the clock,
//! the parameters (in seconds and in frames at this clock's rate), the hands and the objects,
//! and every entity's outlier-free signals.

use duet_ir::{EntityId, Role, SampledRecording, Side};

use super::AnalysisParams;
use super::signals::{EntitySignals, entity_signals};

/// The recording as the analysis sees it.
pub(super) struct Context<'a> {
    /// The parameters, in physical units.
    pub params: &'a AnalysisParams,
    /// The same parameters in frames.
    pub timing: Timing,
    /// Frames per second.
    pub rate: f64,
    /// Frames of the clock.
    pub frames: usize,
    /// The right and the left hand's entities, indexed by [`Side`].
    pub hands: [Option<EntityId>; 2],
    /// Every object, in entity order.
    pub objects: Vec<EntityId>,
    /// Every entity's signals, indexed by [`EntityId::index`].
    pub signals: Vec<EntitySignals>,
}

impl<'a> Context<'a> {
    /// The context of one recording: its signals go through a running median of
    /// `median_s` (an odd number of frames).
    pub fn new(sampled: &SampledRecording, params: &'a AnalysisParams) -> Self {
        let rate = sampled.clock.rate_hz;
        let timing = Timing::new(params, rate);
        let signals = entity_signals(sampled, timing.median | 1);
        let hands = [
            first_of_role(sampled, Role::RightHand),
            first_of_role(sampled, Role::LeftHand),
        ];
        let objects = sampled
            .entities
            .iter()
            .enumerate()
            .filter(|(_, entity)| entity.role == Role::Object)
            .map(|(index, _)| EntityId(index as u32))
            .collect();
        Context {
            params,
            timing,
            rate,
            frames: sampled.clock.frames,
            hands,
            objects,
            signals,
        }
    }

    /// The hand of `side`, if the recording has one.
    pub fn hand(&self, side: Side) -> Option<EntityId> {
        self.hands[side as usize]
    }

    /// The signals of `entity`.
    pub fn signal(&self, entity: EntityId) -> &EntitySignals {
        &self.signals[entity.index()]
    }

    /// The noise left after the running median, from the raw noise: the median of m samples
    /// has about 1.25 σ / √m spread for Gaussian noise.
    pub fn filtered_noise(&self, raw_noise_m: f64) -> f64 {
        1.25 * raw_noise_m / ((self.timing.median | 1) as f64).sqrt()
    }

    /// The speed below which a body with this raw noise is at rest: the parameter plus twice
    /// the speed that the filtered noise alone shows over the speed's span.
    pub fn rest_speed(&self, raw_noise_m: f64) -> f64 {
        let span_s = (2 * self.timing.speed_half) as f64 / self.rate;
        self.params.rest_speed_m_per_s
            + 2.0 * 6f64.sqrt() * self.filtered_noise(raw_noise_m) / span_s
    }

    /// The speed of a body at frame `k` (m/s) over the span rest decisions use.
    pub fn speed(&self, body: &EntitySignals, k: usize) -> Option<f64> {
        body.speed(k, self.timing.speed_half, self.rate)
    }
}

fn first_of_role(sampled: &SampledRecording, role: Role) -> Option<EntityId> {
    sampled
        .entities
        .iter()
        .position(|entity| entity.role == role)
        .map(|index| EntityId(index as u32))
}

/// Parameters converted to frames at the clock's rate.
pub(super) struct Timing {
    /// Half the mutual-information window (at least one frame).
    pub half_window: usize,
    /// The running median's length (made odd where it is used).
    pub median: usize,
    /// How long coupling must last to seed a grasp or an attachment.
    pub confirm: usize,
    /// Longest stretch without data that an interaction survives.
    pub max_occlusion: usize,
    /// The span either side of a grasp's ends over which its arrival and departure are fitted.
    pub arrival_fit: usize,
    /// Inconsistent frames in a row after which an extent stops growing (at least two).
    pub leave: usize,
    /// How long a hand rests at an object to hold it, and an object rests in a hold.
    pub dwell: usize,
    /// The span of a reach before a dwell, and after a release in which a dwell is the hand
    /// resting where it put something down: one second.
    pub reach: usize,
    /// The window over which a placed object's distance to its support must stay steady.
    pub rest_window: usize,
    /// Shortest interaction kept.
    pub min_interaction: usize,
    /// Half the span over which speeds are measured (a quarter of the MI window).
    pub speed_half: usize,
    /// How soon after the later of two grasps an attachment is taken for a side-by-side lift.
    pub parallel_lift: usize,
    /// Longest gap in a hold that is not a release.
    pub max_dropout: usize,
    /// Longest fall.
    pub max_fall: usize,
}

impl Timing {
    /// The parameters' durations in frames at `rate` frames per second.
    pub fn new(params: &AnalysisParams, rate: f64) -> Self {
        let frames = |seconds| AnalysisParams::frames(seconds, rate);
        Timing {
            half_window: (frames(params.window_s) / 2).max(1),
            median: frames(params.median_s),
            confirm: frames(params.confirm_s),
            max_occlusion: frames(params.max_occlusion_s),
            arrival_fit: frames(params.arrival_fit_s),
            leave: frames(params.leave_s).max(2),
            dwell: frames(params.dwell_s),
            reach: frames(1.0),
            rest_window: frames(params.rest_window_s),
            min_interaction: frames(params.min_interaction_s),
            speed_half: (frames(params.window_s) / 4).max(1),
            parallel_lift: frames(params.parallel_lift_s),
            max_dropout: frames(params.max_dropout_s),
            max_fall: frames(params.max_fall_s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_become_frames_at_the_clock_rate() {
        let params = AnalysisParams::default();
        let timing = Timing::new(&params, 100.0);
        // 0.5 s window: 25 frames either side; speeds over a quarter window either side.
        assert_eq!(timing.half_window, 25);
        assert_eq!(timing.speed_half, 12);
        assert_eq!(timing.dwell, 50);
        assert_eq!(timing.reach, 100);
        assert_eq!(timing.leave, 15);
        // At 10 Hz the leave patience would be one frame and a single noisy sample would end a
        // grasp: it is at least two.
        let slow = Timing::new(&params, 10.0);
        assert_eq!(slow.leave, 2);
        assert_eq!(slow.half_window, 2);
    }
}
