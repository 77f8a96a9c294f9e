//! Parameters of interaction detection, all in physical units so that they hold at any rate.

duet_stdlib::declare_parameters! {
    /// Parameters of [`super::detect_interactions`]. Every one can be overridden in the manifest's
    /// `[analysis]` table; the book's chapter "How interactions are detected" gives the
    /// measurement behind each default.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct AnalysisParams {
        /// Length of the window, centred on each frame, over which mutual information is
        /// estimated (s).
        pub window_s: f64 = 0.5, unit "s";
        /// Length of the running median that removes outliers before any estimate (s).
        pub median_s: f64 = 0.1, unit "s";
        /// Noise floor added to every covariance (m, a standard deviation): motion below it
        /// carries no information, so sensor noise cannot make MI.
        pub noise_floor_m: f64 = 0.005, unit "m";
        /// Mutual information above which a hand and an object move together (bits).
        pub mi_threshold_bits: f64 = 1.0, unit "bits";
        /// How long coupling must last before it counts (s).
        pub confirm_s: f64 = 0.1, unit "s";
        /// Largest hand–object centre distance at which they can interact (m). Large: a hand
        /// holding a box by its side sits 0.3 m from the box's centre.
        pub hand_object_distance_m: f64 = 0.45, unit "m";
        /// How far the object may drift in the hand's frame while it is still held (m).
        pub hold_tolerance_m: f64 = 0.02, unit "m";
        /// The span either side of a grasp's first and last frame over which its arrival and
        /// departure are fitted (s): the last part of a reach, where it brakes into the grasp,
        /// and the first of the hold.
        pub arrival_fit_s: f64 = 0.3, unit "s";
        /// Longest stretch without data that a grasp survives (s).
        pub max_occlusion_s: f64 = 0.5, unit "s";
        /// How long the object must stay out of `hold_tolerance_m` before the grasp ends (s): a
        /// noisy frame or two is not the hand leaving.
        pub leave_s: f64 = 0.15, unit "s";
        /// Below this speed a body is at rest (m/s).
        pub rest_speed_m_per_s: f64 = 0.05, unit "m/s";
        /// A hand that reaches an object and rests at it this long holds it, even if it never
        /// moves it (s).
        pub dwell_s: f64 = 0.5, unit "s";
        /// A resting hand must be this close to the object's centre to hold it without moving it
        /// (m).
        pub contact_distance_m: f64 = 0.15, unit "m";
        /// The reach that ends at an object before a dwell must cover at least this (m).
        pub reach_m: f64 = 0.10, unit "m";
        /// Largest centre distance between an object and what it rests on (m).
        pub object_object_distance_m: f64 = 0.35, unit "m";
        /// Largest horizontal offset of an object's centre from its support's (m): an object
        /// beside another is not on it.
        pub rest_horizontal_m: f64 = 0.15, unit "m";
        /// How far an object's centre may sit below its support's and still rest on or in it (m).
        pub rest_below_m: f64 = 0.03, unit "m";
        /// Window over which a placed object's distance to its support must stay steady (s),
        /// looking forward from the placement.
        pub rest_window_s: f64 = 0.8, unit "s";
        /// Standard deviation of that distance below which it is steady (m); its entropy in bits
        /// is reported alongside.
        pub rest_distance_std_m: f64 = 0.006, unit "m";
        /// Shortest interaction kept (s).
        pub min_interaction_s: f64 = 0.15, unit "s";
        /// Two objects that two hands hold, one each, that attach within this long of the later
        /// grasp and come apart while both are still held were taken up side by side, not one
        /// unity (s): parts of an assembly are brought together after they are grasped.
        pub parallel_lift_s: f64 = 0.5, unit "s";
        /// How far from a height it rests at an object still rests there (m): above it by
        /// more, the object is in the air.
        pub support_tolerance_m: f64 = 0.02, unit "m";
        /// A hand this close to the centre of an object in the air can hold it, even when
        /// neither moves (m): in real takes the wrist sits 15–20 cm from a cup's centre and 30
        /// cm from a box's.
        pub still_hold_distance_m: f64 = 0.35, unit "m";
        /// Where both hands are near an object in the air that neither is seen to hold, the
        /// one that last held it keeps it unless the other is nearer by more than this (m, a
        /// hand's width).
        pub hold_switch_m: f64 = 0.05, unit "m";
        /// A gap shorter than this in one hand's hold of an object, while the hand stays
        /// within `still_hold_distance_m` of it, is not a release (s): a hand lets go by
        /// moving away.
        pub max_dropout_s: f64 = 0.5, unit "s";
        /// An object in the air that no hand holds for less than this, and then rests, is
        /// falling (s).
        pub max_fall_s: f64 = 0.5, unit "s";
    }
}

impl AnalysisParams {
    /// Whole frames covering `seconds` at `rate_hz`, at least one.
    pub fn frames(seconds: f64, rate_hz: f64) -> usize {
        ((seconds * rate_hz).round() as usize).max(1)
    }
}
