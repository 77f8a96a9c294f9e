//! The ground truth of a synthetic demonstration, as its `<stem>.truth.json` file holds it:
//! the units the truth rules derive from the script's events (the timeline's [`Unit`]s), the
//! events, and each object's final pose. `duet-synth` makes it, `duet score` and the
//! evaluation score against it, and `duet report` draws it.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::scene::Side;
use crate::timeline::{Hands, Unit};

/// One event of the demonstration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Seconds.
    pub time: f64,
    /// `grasp`, `release`, `place`, `approach`, `leave`, `pour`, `stir`, `wipe`, `drink` or
    /// `assemble`.
    pub kind: String,
    /// The hand.
    pub hand: Option<Side>,
    /// The object.
    pub object: String,
    /// The other object (`place`: what it stands on, `table` for the table).
    pub on: Option<String>,
}

/// A `<stem>.truth.json` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Scenario name.
    pub scenario: String,
    /// Frame rate of the recording.
    pub rate_hz: f64,
    /// Noise profile.
    pub noise: String,
    /// Entity names of the hands.
    pub hands: Hands<String>,
    /// Units tiling `[0, duration]`.
    pub units: Vec<Unit>,
    /// Events, in time order.
    pub events: Vec<Event>,
    /// Each object's true pose at the end: `[x, y, z, qx, qy, qz, qw]`.
    pub final_poses: BTreeMap<String, [f64; 7]>,
}

impl Truth {
    /// The truth file's text: one unit, event or final pose per line, keys in schema order.
    pub fn to_json(&self) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "{{\"scenario\":{},\"rate_hz\":{},\"noise\":{},\"hands\":{},\n \"units\":[",
            line(&self.scenario),
            line(&self.rate_hz),
            line(&self.noise),
            line(&self.hands),
        );
        for (index, unit) in self.units.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}", line(unit));
        }
        out.push_str("],\n \"events\":[");
        for (index, event) in self.events.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}", line(event));
        }
        out.push_str("],\n \"final_poses\":{");
        for (index, (name, pose)) in self.final_poses.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}:{}", line(name), line(pose));
        }
        out.push_str("}}\n");
        out
    }
}

/// `value` as one line of JSON.
fn line<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| "null".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coordination::Mode;

    #[test]
    fn a_truth_file_reads_back_as_it_was_written() {
        let truth = Truth {
            scenario: "pan_cover".into(),
            rate_hz: 30.0,
            noise: "none".into(),
            hands: Hands {
                right: "right_hand".into(),
                left: "left_hand".into(),
            },
            units: vec![Unit {
                start: 0.0,
                end: 1.5,
                mode: Mode::OneArm,
                right: None,
                left: Some("pan".into()),
                dominant: None,
                reference: None,
            }],
            events: vec![Event {
                time: 0.25,
                kind: "grasp".into(),
                hand: Some(Side::Left),
                object: "pan".into(),
                on: None,
            }],
            final_poses: BTreeMap::from([("pan".to_owned(), [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])]),
        };
        let text = truth.to_json();
        assert_eq!(
            text,
            "{\"scenario\":\"pan_cover\",\"rate_hz\":30.0,\"noise\":\"none\",\"hands\":{\"right\":\"right_hand\",\"left\":\"left_hand\"},\n \"units\":[\n  {\"start\":0.0,\"end\":1.5,\"mode\":\"one_arm\",\"right\":null,\"left\":\"pan\",\"dominant\":null,\"reference\":null}],\n \"events\":[\n  {\"time\":0.25,\"kind\":\"grasp\",\"hand\":\"left\",\"object\":\"pan\",\"on\":null}],\n \"final_poses\":{\n  \"pan\":[0.0,0.0,0.0,0.0,0.0,0.0,1.0]}}\n"
        );
        let read: Truth = serde_json::from_str(&text).unwrap();
        assert_eq!(read, truth);
    }
}
