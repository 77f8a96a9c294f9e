//! Duet's frontends: each reader turns the bytes of one recording format into a
//! [`duet_ir::Recording`]; [`manifest`] reads the scene manifest and [`scene`] applies it
//! (hand roles, aliases, ignored entities).
//!
//! Architecture invariant: readers take bytes (or a [`kit::Folder`] for formats that are a
//! folder of files: KIT takes, BVH takes) and never open files themselves; the CLI does the IO. Every error is a
//! [`ReadError`] that names the file, the place in it, and what was expected.

pub mod bvh;
pub mod csv;
pub mod detect;
pub mod error;
pub mod kit;
pub mod manifest;
pub mod mcap;
pub mod motive;
pub mod scene;
pub mod suggest;

pub use detect::{Format, detect_folder_format, detect_format};
pub use error::{Place, ReadError};

/// Options that change how a recording is read. All are optional; `Default` reads a file as
/// it declares itself.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// Length unit for formats that do not declare one (canonical CSV, MCAP); from the
    /// manifest's `[units] length`. Metres when `None`.
    pub length_unit: Option<LengthUnit>,
    /// The fixed frame every pose is expressed in (MCAP `--frame`); the root of the transform
    /// tree when `None`.
    pub frame: Option<String>,
    /// Channels to read (MCAP `--topic`); all pose channels when empty.
    pub topics: Vec<String>,
    /// Frame rate of formats without timestamps (KIT `--rate`); the format's default when `None`.
    pub frame_rate_hz: Option<f64>,
    /// BVH joints to read as entities of their own (the manifest's `[bvh] joints`).
    pub joints: Vec<bvh::JointRequest>,
}

/// A unit of length that recordings use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthUnit {
    /// Metres.
    Metres,
    /// Decimetres (ManipNet's BVH takes).
    Decimetres,
    /// Centimetres.
    Centimetres,
    /// Millimetres.
    Millimetres,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Metres => 1.0,
            LengthUnit::Decimetres => 0.1,
            LengthUnit::Centimetres => 0.01,
            LengthUnit::Millimetres => 0.001,
        }
    }

    /// The unit's name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Metres => "metres",
            LengthUnit::Decimetres => "decimetres",
            LengthUnit::Centimetres => "centimetres",
            LengthUnit::Millimetres => "millimetres",
        }
    }

    /// Parses the spellings users and file formats write.
    pub fn parse(text: &str) -> Option<LengthUnit> {
        match text.trim().to_ascii_lowercase().as_str() {
            "m" | "meter" | "meters" | "metre" | "metres" => Some(LengthUnit::Metres),
            "dm" | "decimeter" | "decimeters" | "decimetre" | "decimetres" => {
                Some(LengthUnit::Decimetres)
            }
            "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => {
                Some(LengthUnit::Centimetres)
            }
            "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => {
                Some(LengthUnit::Millimetres)
            }
            _ => None,
        }
    }
}
