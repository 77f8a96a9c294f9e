//! OptiTrack Motive CSV export reader (export format 1.2x), rigid bodies only.
//!
//! # Layout
//!
//! ```text
//! Format Version,1.23,Take Name,Pour,…,Export Frame Rate,120,…,Rotation Type,Quaternion,Length Units,Millimeters,Coordinate Space,Global
//!                                                  (empty line)
//! ,Type,Rigid Body,Rigid Body,…,Rigid Body Marker,…,Marker,…
//! ,Name,RightHand,RightHand,…,RightHand:Marker1,…
//! ,ID,1,1,…
//! ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,…
//! Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,…
//! 0,0.000000,0.01,0.70,0.02,0.71,120.5,812.0,-33.1,0.0002,…
//! ```
//!
//! Line 1 holds `key,value` pairs. The labelled rows above the header (`Type`, `Name`, `ID`,
//! an optional `Parent`, and the unlabelled property row just above the header) describe each
//! column. Only `Rigid Body` columns with the properties `Rotation` (axes X, Y, Z, W) and
//! `Position` (X, Y, Z) are read; marker, rigid-body-marker, bone and quality/error columns
//! are counted in a note and ignored. Names come from the `Name` row and may contain commas
//! inside quotes (the file is parsed as RFC 4180 CSV). A rigid body exported without rotation
//! columns is read as position only.
//!
//! # Values
//!
//! * Lengths are converted from the declared `Length Units` (Millimeters, Centimeters,
//!   Meters) to metres. When line 1 is missing (header information not exported), the
//!   manifest's length unit is required.
//! * `Rotation Type` must be `Quaternion`; Euler exports are refused with a message that says
//!   how to re-export.
//! * An empty cell is an occlusion: that rigid body has no sample at that frame. It is never
//!   read as zero. A rigid body whose cells are only partly empty at a frame is also treated
//!   as not observed, and counted in a warning.
//! * Times come from the `Time (Seconds)` column and must never decrease.
//!
//! # Frame: Motive's Y-up to Duet's Z-up
//!
//! Motive's global frame is right-handed with Y up (its default axis convention; an export
//! with a custom axis convention cannot be recognised from the file). Duet's frames are Z up.
//! The reader rotates the *world* frame by +90° about X, `R_conv`:
//!
//! ```text
//! x' = x,   y' = -z,   z' = y        (a proper rotation: no mirroring)
//! ```
//!
//! Positions become `R_conv · p` and orientations `R_conv · q`, so a body's own axes stay as
//! Motive defined them and only the fixed frame they are expressed in changes. An object that
//! rises along Motive's Y rises along Duet's Z, and a turn about Motive's vertical Y is a turn
//! about Duet's vertical Z.

use duet_ir::{EntityId, Recording, RecordingBuilder, SourceFormat, TimeSource};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::{LengthUnit, Place, ReadError, ReadOptions};

/// Rows read before giving up on finding the `Frame,Time (Seconds),…` header.
const MAX_HEADER_ROWS: usize = 64;

/// A quaternion whose norm is below this is "zero": no rotation can be recovered from it.
const ZERO_QUATERNION_NORM: f64 = 1e-9;

/// Quaternions whose norm differs from one by more than this are counted in a warning
/// (they are normalised either way).
const UNIT_TOLERANCE: f64 = 0.01;

/// The rotation that takes Motive's Y-up frame to Duet's Z-up frame: +90° about X, so that
/// `(x, y, z)` becomes `(x, -z, y)`.
pub fn y_up_to_z_up() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
}

/// The columns of one rigid body: indices into the data rows.
#[derive(Debug)]
struct RigidBody {
    name: String,
    /// Rotation X, Y, Z, W.
    rotation: [Option<usize>; 4],
    /// Position X, Y, Z.
    position: [Option<usize>; 3],
    id: Option<EntityId>,
    occluded: usize,
    partial: usize,
    samples: usize,
}

impl RigidBody {
    fn new(name: String) -> Self {
        RigidBody {
            name,
            rotation: [None; 4],
            position: [None; 3],
            id: None,
            occluded: 0,
            partial: 0,
            samples: 0,
        }
    }

    fn has_rotation(&self) -> bool {
        self.rotation.iter().all(Option::is_some)
    }
}

/// The metadata of line 1, in file order.
#[derive(Debug, Default)]
struct Metadata {
    line: u64,
    pairs: Vec<(String, String)>,
}

impl Metadata {
    fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_str())
            .filter(|v| !v.is_empty())
    }
}

/// The rows above the header, as found.
#[derive(Debug, Default)]
struct Layout {
    metadata: Option<Metadata>,
    types: Option<(u64, Vec<String>)>,
    names: Option<(u64, Vec<String>)>,
    properties: Option<(u64, Vec<String>)>,
    header: Option<(u64, Vec<String>)>,
}

/// 1-based line numbers of records. The csv crate's own line count is wrong after blank lines
/// (it reports line 1 for the record after Motive's empty line 2), so lines are counted here
/// from the record's byte offset, which may point at the terminator before the record.
struct Lines<'a> {
    bytes: &'a [u8],
    offset: usize,
    line: u64,
}

impl<'a> Lines<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Lines {
            bytes,
            offset: 0,
            line: 1,
        }
    }

    fn of(&mut self, position: Option<&::csv::Position>) -> u64 {
        let byte = position.map_or(0, |position| position.byte());
        self.at(usize::try_from(byte).unwrap_or(usize::MAX))
    }

    fn at(&mut self, byte: usize) -> u64 {
        let mut start = byte.min(self.bytes.len());
        while start < self.bytes.len() && matches!(self.bytes[start], b'\r' | b'\n') {
            start += 1;
        }
        if start < self.offset {
            self.offset = 0;
            self.line = 1;
        }
        self.line += self.bytes[self.offset..start]
            .iter()
            .filter(|byte| **byte == b'\n')
            .count() as u64;
        self.offset = start;
        self.line
    }
}

fn text(field: &[u8]) -> String {
    String::from_utf8_lossy(field).trim().to_owned()
}

fn fields(record: &::csv::ByteRecord) -> Vec<String> {
    record.iter().map(text).collect()
}

fn label(field: &str) -> String {
    field
        .trim()
        .trim_end_matches(':')
        .trim()
        .to_ascii_lowercase()
}

/// Reads a Motive CSV export's rigid bodies into a recording (metres, Z up; see the module
/// documentation for the conversions).
pub fn read(file: &str, bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(bytes);
    let mut records = reader.byte_records();
    let mut lines = Lines::new(bytes);
    let csv_error = |error: ::csv::Error| {
        let line = Lines::new(bytes).of(error.position());
        ReadError::new(
            file,
            Place::Line(line),
            format!("cannot read the CSV: {error}"),
        )
    };

    // 1. The rows above the header.
    let mut layout = Layout::default();
    let mut rows_seen = 0;
    let mut last_line = 0;
    for record in records.by_ref() {
        let record = record.map_err(csv_error)?;
        let line = lines.of(record.position());
        last_line = line;
        rows_seen += 1;
        let row = fields(&record);
        let first = row.first().map(String::as_str).unwrap_or("");
        if rows_seen == 1 && first.eq_ignore_ascii_case("Format Version") {
            let pairs = row
                .chunks(2)
                .map(|pair| (pair[0].clone(), pair.get(1).cloned().unwrap_or_default()))
                .collect();
            layout.metadata = Some(Metadata { line, pairs });
            continue;
        }
        if first.eq_ignore_ascii_case("Frame") {
            layout.header = Some((line, row));
            break;
        }
        match label(row.get(1).map(String::as_str).unwrap_or("")).as_str() {
            "type" => layout.types = Some((line, row)),
            "name" => layout.names = Some((line, row)),
            // ID and Parent rows say nothing the reader needs.
            "id" | "parent" => {}
            "" if first.is_empty() => layout.properties = Some((line, row)),
            _ => {}
        }
        if rows_seen >= MAX_HEADER_ROWS {
            break;
        }
    }
    let Some((header_line, header)) = layout.header.take() else {
        let place = if rows_seen == 0 {
            Place::File
        } else {
            Place::Line(last_line)
        };
        let message = if rows_seen == 0 {
            "the file is empty".to_owned()
        } else {
            format!("no 'Frame,Time (Seconds),…' header row in the first {rows_seen} rows")
        };
        return Err(ReadError::new(file, place, message)
            .expected("a Motive CSV export: a metadata line, Type/Name/ID rows and a Frame,Time (Seconds),X,Y,Z,… header"));
    };
    let metadata = layout.metadata.take().unwrap_or_default();
    let has_metadata = !metadata.pairs.is_empty();
    let meta_line = metadata.line;

    // 2. Metadata: rotation type, units, rate, frame.
    if let Some(rotation_type) = metadata
        .get("Rotation Type")
        .filter(|kind| !kind.eq_ignore_ascii_case("Quaternion"))
    {
        return Err(ReadError::new(
            file,
            Place::Field {
                line: meta_line,
                column: "Rotation Type".into(),
            },
            format!(
                "rotation type '{rotation_type}'{} is not supported",
                if is_euler_order(rotation_type) {
                    " (Euler angles)"
                } else {
                    ""
                }
            ),
        )
        .expected(
            "Quaternion: re-export the take from Motive with Rotation Type set to Quaternion",
        ));
    }
    let mut builder = RecordingBuilder::new();
    let unit = match metadata.get("Length Units") {
        Some(declared) => {
            let unit = LengthUnit::parse(declared).ok_or_else(|| {
                ReadError::new(file, Place::Field { line: meta_line, column: "Length Units".into() }, format!("unknown units '{declared}'"))
                    .expected("Millimeters, Centimeters or Meters")
            })?;
            if options.length_unit.is_some_and(|given| given != unit) {
                builder.warn(format!(
                    "the manifest's length unit is ignored: the export declares its Length Units as {declared}"
                ));
            }
            unit
        }
        None => options.length_unit.ok_or_else(|| {
            let place = if has_metadata { Place::Line(meta_line) } else { Place::File };
            ReadError::new(file, place, "the export does not declare its Length Units")
                .expected("a metadata line with 'Length Units,Millimeters' (export with header information), or the unit in the manifest's [units] length")
        })?,
    };
    let scale = unit.metres();
    let declared_rate_hz = declared_rate(&metadata, &mut builder);
    let frame = match metadata.get("Coordinate Space") {
        None => "motive".to_owned(),
        Some(space) if space.eq_ignore_ascii_case("Global") => "motive".to_owned(),
        Some(space) => {
            builder.warn(format!(
                "the export's Coordinate Space is '{space}': rigid-body poses are not in Motive's global frame"
            ));
            format!(
                "motive_{}",
                space.to_ascii_lowercase().replace(char::is_whitespace, "_")
            )
        }
    };

    // 3. Columns.
    let (types_line, types) = layout.types.take().ok_or_else(|| {
        ReadError::new(
            file,
            Place::Line(header_line),
            "no ',Type,…' row above the header",
        )
        .expected("the Type, Name and ID rows Motive writes above 'Frame,Time (Seconds),…'")
    })?;
    let (_, names) = layout.names.take().ok_or_else(|| {
        ReadError::new(
            file,
            Place::Line(header_line),
            "no ',Name,…' row above the header",
        )
        .expected("the Type, Name and ID rows Motive writes above 'Frame,Time (Seconds),…'")
    })?;
    let properties = layout
        .properties
        .take()
        .map(|(_, row)| row)
        .unwrap_or_default();
    let time_column = header
        .iter()
        .position(|cell| cell.to_ascii_lowercase().starts_with("time"))
        .ok_or_else(|| {
            ReadError::new(
                file,
                Place::Line(header_line),
                "the header has no 'Time (Seconds)' column",
            )
            .expected("a header 'Frame,Time (Seconds),X,Y,Z,W,…'")
        })?;
    let time_label = header[time_column].clone();
    let cell =
        |row: &[String], index: usize| row.get(index).map(String::as_str).unwrap_or("").to_owned();
    let mut bodies: Vec<RigidBody> = Vec::new();
    let mut marker_columns = 0usize;
    let mut other_columns = 0usize;
    let mut other_types: Vec<String> = Vec::new();
    let mut ignored_rigid_body_columns = 0usize;
    for (column, axis) in header.iter().enumerate() {
        if column == time_column || column == 0 {
            continue;
        }
        let kind = cell(&types, column);
        if kind.is_empty() {
            continue;
        }
        if !kind.eq_ignore_ascii_case("Rigid Body") {
            if kind.to_ascii_lowercase().contains("marker") {
                marker_columns += 1;
            } else {
                other_columns += 1;
                if !other_types.contains(&kind) {
                    other_types.push(kind);
                }
            }
            continue;
        }
        let name = cell(&names, column);
        let property = cell(&properties, column);
        let axis = axis.to_ascii_uppercase();
        let slot = if property.eq_ignore_ascii_case("Rotation") {
            ["X", "Y", "Z", "W"]
                .iter()
                .position(|a| *a == axis)
                .map(|i| (true, i))
        } else if property.eq_ignore_ascii_case("Position") {
            ["X", "Y", "Z"]
                .iter()
                .position(|a| *a == axis)
                .map(|i| (false, i))
        } else {
            None
        };
        let Some((is_rotation, axis_index)) = slot else {
            // Mean Marker Error, Marker Quality and the like.
            ignored_rigid_body_columns += 1;
            continue;
        };
        if name.is_empty() {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line: header_line,
                    column: format!("{property} {axis}"),
                },
                format!(
                    "the rigid body of field {} has no name in the Name row",
                    column + 1
                ),
            )
            .expected("a rigid-body name in the Name row"));
        }
        let index = match bodies.iter().position(|body| body.name == name) {
            Some(index) => index,
            None => {
                bodies.push(RigidBody::new(name.clone()));
                bodies.len() - 1
            }
        };
        let body = &mut bodies[index];
        let target = if is_rotation {
            &mut body.rotation[axis_index]
        } else {
            &mut body.position[axis_index]
        };
        if let Some(first) = *target {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line: header_line,
                    column: format!("{name} {property} {axis}"),
                },
                format!(
                    "field {} repeats the column of field {} (two rigid bodies named '{name}'?)",
                    column + 1,
                    first + 1
                ),
            )
            .expected("one Rotation X,Y,Z,W and one Position X,Y,Z column per rigid body"));
        }
        *target = Some(column);
    }
    if bodies.is_empty() {
        let found = if marker_columns + other_columns > 0 {
            format!(" (it has {marker_columns} marker columns and {other_columns} other columns)")
        } else {
            String::new()
        };
        return Err(ReadError::new(
            file,
            Place::Line(types_line),
            format!("the export has no Rigid Body columns{found}"),
        )
        .expected("an export with Rigid Bodies included (Rotation X,Y,Z,W and Position X,Y,Z)"));
    }
    for body in &bodies {
        let rotation_count = body.rotation.iter().filter(|slot| slot.is_some()).count();
        if rotation_count != 0 && rotation_count != 4 {
            let found: Vec<&str> = ["X", "Y", "Z", "W"]
                .iter()
                .zip(body.rotation)
                .filter(|(_, slot)| slot.is_some())
                .map(|(axis, _)| *axis)
                .collect();
            return Err(ReadError::new(
                file,
                Place::Field {
                    line: header_line,
                    column: format!("{} Rotation", body.name),
                },
                format!(
                    "rigid body '{}' has rotation columns {} only (Euler angles?)",
                    body.name,
                    found.join(",")
                ),
            )
            .expected("quaternion rotation columns X,Y,Z,W (Rotation Type: Quaternion)"));
        }
        if let Some(missing) = ["X", "Y", "Z"]
            .iter()
            .zip(body.position)
            .find(|(_, slot)| slot.is_none())
        {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line: header_line,
                    column: format!("{} Position", body.name),
                },
                format!(
                    "rigid body '{}' has no Position {} column",
                    body.name, missing.0
                ),
            )
            .expected("Position X,Y,Z columns for every rigid body"));
        }
    }
    for body in &mut bodies {
        let id = builder.entity(&body.name);
        if !body.has_rotation() {
            builder.set_position_only(id);
        }
        body.id = Some(id);
    }

    // 4. Data rows.
    let conversion = y_up_to_z_up();
    let mut previous: Option<(f64, u64)> = None;
    let mut rows = 0usize;
    let mut blank_rows = 0usize;
    let mut non_unit = 0usize;
    for record in records {
        let record = record.map_err(csv_error)?;
        let line = lines.of(record.position());
        if record
            .iter()
            .all(|field| field.iter().all(u8::is_ascii_whitespace))
        {
            blank_rows += 1;
            continue;
        }
        rows += 1;
        let field = |index: usize, column: &dyn Fn() -> String| -> Result<&[u8], ReadError> {
            record.get(index).ok_or_else(|| {
                ReadError::new(
                    file,
                    Place::Field {
                        line,
                        column: column(),
                    },
                    format!(
                        "the row ends after field {}, before field {}",
                        record.len(),
                        index + 1
                    ),
                )
                .expected(format!("{} fields, as many as the header", header.len()))
            })
        };
        let time_cell = field(time_column, &|| time_label.clone())?;
        let time = number(time_cell).map_err(|problem| problem.at(file, line, &time_label))?;
        if let Some((before, before_line)) = previous.filter(|(before, _)| time < *before) {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line,
                    column: time_label.clone(),
                },
                format!("time {time} s goes backwards (line {before_line} has {before} s)"),
            )
            .expected("times that never decrease"));
        }
        previous = Some((time, line));
        for body in &mut bodies {
            let Some(id) = body.id else { continue };
            let mut cells: [Option<&[u8]>; 7] = [None; 7];
            let columns = body.rotation.iter().chain(body.position.iter()).enumerate();
            for (slot, column) in columns {
                if let Some(column) = *column {
                    let label = || column_label(body, slot);
                    cells[slot] = Some(field(column, &label)?);
                }
            }
            let present: Vec<bool> = cells
                .iter()
                .flatten()
                .map(|cell| !cell.iter().all(u8::is_ascii_whitespace))
                .collect();
            if present.iter().all(|p| !p) {
                body.occluded += 1;
                continue;
            }
            if present.iter().any(|p| !p) {
                body.partial += 1;
                continue;
            }
            let mut values = [0.0f64; 7];
            for (slot, cell) in cells.iter().enumerate() {
                if let Some(cell) = cell {
                    values[slot] = number(cell)
                        .map_err(|problem| problem.at(file, line, &column_label(body, slot)))?;
                }
            }
            let rotation = if body.has_rotation() {
                let quaternion = Quaternion::new(values[3], values[0], values[1], values[2]);
                let norm = quaternion.norm();
                if norm < ZERO_QUATERNION_NORM {
                    return Err(ReadError::new(
                        file,
                        Place::Field {
                            line,
                            column: format!("{} Rotation", body.name),
                        },
                        format!(
                            "the rotation quaternion of '{}' is zero ({}, {}, {}, {})",
                            body.name, values[0], values[1], values[2], values[3]
                        ),
                    )
                    .expected("a unit quaternion X,Y,Z,W (an occluded sample is empty cells)"));
                }
                if (norm - 1.0).abs() > UNIT_TOLERANCE {
                    non_unit += 1;
                }
                conversion * UnitQuaternion::from_quaternion(quaternion)
            } else {
                UnitQuaternion::identity()
            };
            let position = conversion * (Vector3::new(values[4], values[5], values[6]) * scale);
            builder.push(
                id,
                time,
                Isometry3::from_parts(Translation3::from(position), rotation),
            );
            body.samples += 1;
        }
    }
    if rows == 0 {
        return Err(ReadError::new(
            file,
            Place::Line(header_line),
            "the export has no data rows after the header",
        )
        .expected("one row per frame: Frame,Time,values…"));
    }

    // 5. Notes and warnings.
    if let Some(name) = metadata.get("Take Name") {
        builder.note(format!("take name: {name}"));
    }
    if let Some(version) = metadata.get("Format Version") {
        builder.note(format!("Motive export format version {version}"));
    }
    let names: Vec<&str> = bodies.iter().map(|body| body.name.as_str()).collect();
    builder.note(format!(
        "rigid bodies read: {} ({})",
        names.join(", "),
        bodies.len()
    ));
    builder.note(format!("marker columns ignored: {marker_columns}"));
    if other_columns > 0 {
        builder.note(format!(
            "other columns ignored: {other_columns} ({})",
            other_types.join(", ")
        ));
    }
    if ignored_rigid_body_columns > 0 {
        builder.note(format!(
            "rigid-body error/quality columns ignored: {ignored_rigid_body_columns}"
        ));
    }
    builder.note(format!(
        "{rows} frames; lengths in {} converted to metres; Motive's Y-up frame rotated to Z-up (+90° about X)",
        metadata.get("Length Units").unwrap_or("the manifest's unit")
    ));
    for body in &bodies {
        if body.occluded > 0 {
            builder.note(format!(
                "'{}' occluded in {} of {rows} frames",
                body.name, body.occluded
            ));
        }
        if !body.has_rotation() {
            builder.note(format!(
                "'{}' has no rotation columns: read as position only",
                body.name
            ));
        }
        if body.partial > 0 {
            builder.warn(format!(
                "rigid body '{}': {} frames had some but not all cells empty; treated as not observed",
                body.name, body.partial
            ));
        }
        if body.samples == 0 {
            builder.warn(format!(
                "rigid body '{}' is occluded in every frame: it has no sample",
                body.name
            ));
        }
    }
    if non_unit > 0 {
        builder.warn(format!(
            "{non_unit} rotation quaternions were not of unit length; they were normalised"
        ));
    }
    if blank_rows > 0 {
        builder.warn(format!(
            "{blank_rows} rows with only empty fields were skipped"
        ));
    }
    builder
        .finish(
            SourceFormat::Motive,
            frame,
            TimeSource::TimeColumn,
            declared_rate_hz,
        )
        .ok_or_else(|| {
            ReadError::new(
                file,
                Place::File,
                "every rigid body is occluded in every frame: no sample to read",
            )
            .expected("at least one frame where a rigid body was tracked")
        })
}

/// Export Frame Rate, else Capture Frame Rate; a value that is not a positive number is
/// reported and dropped (the time column is what the reader uses).
fn declared_rate(metadata: &Metadata, builder: &mut RecordingBuilder) -> Option<f64> {
    for key in ["Export Frame Rate", "Capture Frame Rate"] {
        if let Some(value) = metadata.get(key) {
            match value.parse::<f64>() {
                Ok(rate) if rate.is_finite() && rate > 0.0 => return Some(rate),
                _ => builder.warn(format!(
                    "line {}: {key} '{value}' is not a positive number; ignored",
                    metadata.line
                )),
            }
        }
    }
    None
}

/// `XYZ`, `ZYX`, …: the Euler orders Motive offers.
fn is_euler_order(text: &str) -> bool {
    let upper = text.to_ascii_uppercase();
    upper.len() == 3 && ["X", "Y", "Z"].iter().all(|axis| upper.contains(axis))
}

fn column_label(body: &RigidBody, slot: usize) -> String {
    match slot {
        0..=3 => format!("{} Rotation {}", body.name, ["X", "Y", "Z", "W"][slot]),
        _ => format!(
            "{} Position {}",
            body.name,
            ["X", "Y", "Z"][(slot - 4).min(2)]
        ),
    }
}

/// Why a cell is not a usable number.
enum NumberProblem {
    Empty,
    NotANumber(String),
    NotFinite(String),
}

impl NumberProblem {
    fn at(self, file: &str, line: u64, column: &str) -> ReadError {
        let place = Place::Field {
            line,
            column: column.to_owned(),
        };
        match self {
            NumberProblem::Empty => {
                ReadError::new(file, place, "the cell is empty").expected("a number")
            }
            NumberProblem::NotANumber(text) => {
                ReadError::new(file, place, format!("'{text}' is not a number"))
                    .expected("a decimal number")
            }
            NumberProblem::NotFinite(text) => {
                ReadError::new(file, place, format!("'{text}' is not a finite number"))
                    .expected("a finite decimal number (an occluded sample is an empty cell)")
            }
        }
    }
}

fn number(cell: &[u8]) -> Result<f64, NumberProblem> {
    let text = String::from_utf8_lossy(cell);
    let text = text.trim();
    if text.is_empty() {
        return Err(NumberProblem::Empty);
    }
    let shown = || text.chars().take(40).collect::<String>();
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(NumberProblem::NotFinite(shown())),
        Err(_) => Err(NumberProblem::NotANumber(shown())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversion_maps_y_up_to_z_up() {
        let up = y_up_to_z_up() * Vector3::new(1.0, 2.0, 3.0);
        assert!((up - Vector3::new(1.0, -3.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn numbers_are_checked() {
        assert!(matches!(number(b" 1.5 "), Ok(v) if v == 1.5));
        assert!(matches!(number(b""), Err(NumberProblem::Empty)));
        assert!(matches!(number(b"nan"), Err(NumberProblem::NotFinite(_))));
        assert!(matches!(
            number(b"1.2.3"),
            Err(NumberProblem::NotANumber(_))
        ));
    }
}
