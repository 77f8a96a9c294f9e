//! The label-free bars on real recordings (`../shared/real/manipnet/`, read from the BVH
//! folders as they are): at every frame an object is supported, held or falling, so an object
//! off the table must be held by some hand.
//!
//! - An object above its resting height (its lowest height in the take, plus 2 cm: the
//!   README's check, independent of the analysis's own supports) has a holder for at least
//!   98 % of that time.
//! - The analysis's own diagnostic (`SceneGraphs::airborne`, the one the timeline, the
//!   warnings and the report show) leaves at most 2 % of the airborne time unheld.
//! - No hold shorter than 0.3 s appears inside a longer hold of the same object: a still
//!   two-hand hold does not flicker.
//!
//! Skips with a message where `../shared/real` is absent; fails under `CI=true`.

// A test that cannot read its data should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]
// The tests read their data files; the crates themselves do no IO.
#![allow(clippy::disallowed_methods)]

mod common;

use std::path::PathBuf;

use common::real_data;
use duet_driver::{Input, Session};
use duet_frontend::kit::Folder;
use duet_ir::{InteractionKind, Node};

/// A take folder on disk.
struct DiskFolder(PathBuf);

impl Folder for DiskFolder {
    fn display(&self) -> String {
        self.0.display().to_string()
    }

    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>> {
        let folder = self.0.join(sub);
        if !folder.is_dir() {
            return Ok(None);
        }
        let mut names = Vec::new();
        for entry in std::fs::read_dir(folder)? {
            names.push(entry?.file_name().to_string_lossy().into_owned());
        }
        names.sort();
        Ok(Some(names))
    }

    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        std::fs::read(self.0.join(sub).join(name))
    }
}

#[test]
fn objects_off_the_table_are_held_in_every_manipnet_take() {
    let Some(manipnet) = real_data("manipnet") else {
        return;
    };
    let mut report = Vec::new();
    for take in ["cup1", "mug1", "teapot2"] {
        let folder = DiskFolder(manipnet.join(take));
        let session = Session::new(folder.display());
        let analysis = session
            .analyse(Input::Folder(&folder))
            .unwrap_or_else(|error| panic!("{take}: {error}"));
        let (sampled, scene) = (&analysis.sampled, &analysis.scene);
        let object = sampled
            .entities
            .iter()
            .position(|entity| entity.name == take)
            .map(|index| duet_ir::EntityId(index as u32))
            .expect("the object");
        let node_has = |node: Node| match node {
            Node::Object(id) => id == object,
            Node::Unity(unity) => scene.unities[unity.0 as usize].members.contains(&object),
            Node::Hand(_) => false,
        };
        let holds: Vec<(usize, usize)> = scene
            .interactions
            .iter()
            .filter_map(|interaction| match interaction.kind {
                InteractionKind::HandObject { object: node, .. } if node_has(node) => {
                    Some((interaction.start, interaction.end))
                }
                InteractionKind::HandObject { .. } | InteractionKind::ObjectObject { .. } => None,
            })
            .collect();
        let held = |k: usize| holds.iter().any(|&(start, end)| start <= k && k < end);

        // The README's check: above the lowest height by 2 cm.
        let track = &sampled.tracks[object.index()];
        let heights: Vec<Option<f64>> = (0..sampled.clock.frames)
            .map(|k| track.pose(k).map(|pose| pose.translation.z))
            .collect();
        let lowest = heights
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let up: Vec<usize> = (0..heights.len())
            .filter(|&k| heights[k].is_some_and(|z| z > lowest + 0.02))
            .collect();
        let unheld_up = up.iter().filter(|&&k| !held(k)).count();
        let up_fraction = unheld_up as f64 / up.len().max(1) as f64;

        // The analysis's own diagnostic.
        let airborne: usize = scene
            .airborne
            .iter()
            .filter(|airborne| airborne.object == object)
            .map(|airborne| airborne.end - airborne.start)
            .sum();
        let unheld: usize = scene
            .airborne
            .iter()
            .filter(|airborne| airborne.object == object)
            .flat_map(|airborne| airborne.unheld.iter().map(|(start, end)| end - start))
            .sum();
        let diagnostic_fraction = unheld as f64 / airborne.max(1) as f64;

        // Short holds inside longer ones.
        let short = (0.3 * sampled.clock.rate_hz).round() as usize;
        let flickers: Vec<(usize, usize)> = holds
            .iter()
            .copied()
            .filter(|&(start, end)| {
                end - start < short
                    && holds.iter().any(|&(outer_start, outer_end)| {
                        outer_end - outer_start >= short && outer_start <= start && end <= outer_end
                    })
            })
            .collect();
        let rate = sampled.clock.rate_hz;
        report.push(format!(
            "{take}: above the table {:.1} s, {:.1} % of it unheld; in the air (analysis) {:.1} s, {:.1} % unheld; {} short holds inside longer ones",
            up.len() as f64 / rate,
            100.0 * up_fraction,
            airborne as f64 / rate,
            100.0 * diagnostic_fraction,
            flickers.len()
        ));
        assert!(up.len() as f64 / rate > 5.0, "{take}: the object is lifted");
        assert!(
            up_fraction <= 0.02 && diagnostic_fraction <= 0.02 && flickers.is_empty(),
            "{}\nflickers: {flickers:?}",
            report.join("\n")
        );
    }
    eprintln!("{}", report.join("\n"));
}
