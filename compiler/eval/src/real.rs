//! The label-free check of a real recording: at every frame an object is supported, held or
//! falling, so an object off its support must be held. No labels come with real takes; this
//! check needs none.
//!
//! Two measures per object: the README's (an object above its lowest height in the take by 2
//! cm has a holder), which does not depend on the analysis's own supports, and the analysis's
//! own diagnostic ([`duet_ir::SceneGraphs::airborne`], the one the timeline, the warnings and
//! the report show). And one measure of flicker: holds shorter than 0.3 s inside a longer
//! hold of the same object.

use duet_driver::{Analysis, Input, Session};
use duet_frontend::kit::Folder;
use duet_ir::{EntityId, InteractionKind, Node, Role};
use duet_passes::AnalysisParams;

/// How far above its lowest height an object is off the table (m).
pub const OFF_THE_TABLE_M: f64 = 0.02;

/// A hold shorter than this inside a longer one is a flicker (s).
pub const FLICKER_S: f64 = 0.3;

/// The check of one object of one take.
#[derive(Debug, Clone, PartialEq)]
pub struct RealScore {
    /// The object.
    pub object: String,
    /// Time above its lowest height by [`OFF_THE_TABLE_M`] (s).
    pub off_table_s: f64,
    /// Of it, the time no hand holds the object (s).
    pub off_table_unheld_s: f64,
    /// Time in the air by the analysis's supports (s).
    pub airborne_s: f64,
    /// Of it, the time the diagnostic reports unheld (s).
    pub airborne_unheld_s: f64,
    /// Holds shorter than [`FLICKER_S`] inside a longer hold of the object: (start, end) in s.
    pub flickers: Vec<(f64, f64)>,
}

impl RealScore {
    /// The share of the time off the table that no hand holds the object.
    pub fn off_table_unheld(&self) -> f64 {
        self.off_table_unheld_s / self.off_table_s.max(f64::MIN_POSITIVE)
    }

    /// The share of the airborne time the diagnostic reports unheld.
    pub fn airborne_unheld(&self) -> f64 {
        self.airborne_unheld_s / self.airborne_s.max(f64::MIN_POSITIVE)
    }
}

/// Reads and analyses the take in `folder` (a BVH or KIT take) with `params`, and checks each
/// of its objects.
pub fn score_real_take(
    folder: &dyn Folder,
    params: &AnalysisParams,
) -> Result<Vec<RealScore>, String> {
    let mut session = Session::new(folder.display());
    session.parameters_mut().analysis = *params;
    let analysis = session
        .analyse(Input::Folder(folder))
        .map_err(|error| error.to_string())?;
    Ok(score_analysis(&analysis))
}

/// The check of each object of an analysed recording.
pub fn score_analysis(analysis: &Analysis) -> Vec<RealScore> {
    let (sampled, scene) = (&analysis.sampled, &analysis.scene);
    let rate = sampled.clock.rate_hz;
    sampled
        .entities
        .iter()
        .enumerate()
        .filter(|(_, entity)| entity.role == Role::Object)
        .map(|(index, entity)| {
            let object = EntityId(index as u32);
            let node_has = |node: Node| match node {
                Node::Object(id) => id == object,
                Node::Unity(unity) => scene
                    .unities
                    .get(unity.0 as usize)
                    .is_some_and(|unity| unity.members.contains(&object)),
                Node::Hand(_) => false,
            };
            let holds: Vec<(usize, usize)> = scene
                .interactions
                .iter()
                .filter_map(|interaction| match interaction.kind {
                    InteractionKind::HandObject { object: node, .. } if node_has(node) => {
                        Some((interaction.start, interaction.end))
                    }
                    InteractionKind::HandObject { .. } | InteractionKind::ObjectObject { .. } => {
                        None
                    }
                })
                .collect();
            let held = |k: usize| holds.iter().any(|&(start, end)| start <= k && k < end);
            let track = &sampled.tracks[index];
            let heights: Vec<Option<f64>> = (0..sampled.clock.frames)
                .map(|k| track.pose(k).map(|pose| pose.translation.z))
                .collect();
            let lowest = heights
                .iter()
                .flatten()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let off_table: Vec<usize> = (0..heights.len())
                .filter(|&k| heights[k].is_some_and(|z| z > lowest + OFF_THE_TABLE_M))
                .collect();
            let off_table_unheld = off_table.iter().filter(|&&k| !held(k)).count();
            let mine = || {
                scene
                    .airborne
                    .iter()
                    .filter(move |airborne| airborne.object == object)
            };
            let airborne: usize = mine().map(|airborne| airborne.end - airborne.start).sum();
            let airborne_unheld: usize = mine()
                .flat_map(|airborne| airborne.unheld.iter().map(|(start, end)| end - start))
                .sum();
            let short = (FLICKER_S * rate).round() as usize;
            let flickers = holds
                .iter()
                .filter(|&&(start, end)| {
                    end - start < short
                        && holds.iter().any(|&(outer_start, outer_end)| {
                            outer_end - outer_start >= short
                                && outer_start <= start
                                && end <= outer_end
                        })
                })
                .map(|&(start, end)| (start as f64 / rate, end as f64 / rate))
                .collect();
            RealScore {
                object: entity.name.clone(),
                off_table_s: off_table.len() as f64 / rate,
                off_table_unheld_s: off_table_unheld as f64 / rate,
                airborne_s: airborne as f64 / rate,
                airborne_unheld_s: airborne_unheld as f64 / rate,
                flickers,
            }
        })
        .collect()
}

/// A take folder on disk (the evaluation reads real takes where they lie).
pub struct DiskFolder(pub std::path::PathBuf);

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
