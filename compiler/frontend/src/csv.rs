//! Reader for Duet's canonical CSV: one row per entity per instant.
//!
//! ```text
//! # comment lines start with '#'
//! time,entity,x,y,z,qx,qy,qz,qw
//! 0.000,right_hand,0.31,-0.20,0.95,0,0,0,1
//! ```
//!
//! Seconds, metres (unless the manifest says otherwise), quaternion x, y, z, w normalised on
//! read. Fields follow RFC 4180, so an entity name may hold commas or quotes. Rows of one
//! instant may come in any order, but time never goes back; an entity without a row at an
//! instant was not observed then.

use std::collections::HashMap;

use duet_ir::{EntityId, Recording, RecordingBuilder, SourceFormat, TimeSource};

use crate::{Place, ReadError, ReadOptions};

/// The columns, in their canonical order.
pub const COLUMNS: [&str; 9] = ["time", "entity", "x", "y", "z", "qx", "qy", "qz", "qw"];

/// A quaternion whose norm is off by more than this is still normalised, but counted: it
/// usually means the columns are not what the header says.
const QUATERNION_NORM_TOLERANCE: f64 = 0.01;

/// Reads canonical CSV into a recording. `input` is streamed (a `&[u8]` or an open file), so
/// memory holds the samples, never the text.
pub fn read(
    file: &str,
    input: impl std::io::Read,
    options: &ReadOptions,
) -> Result<Recording, ReadError> {
    let scale = options.length_unit.map_or(1.0, |unit| unit.metres());
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .has_headers(true)
        .flexible(true)
        .buffer_capacity(1 << 16)
        .from_reader(LineIndex::new(input));

    let header = match reader.byte_headers() {
        Ok(header) => header.clone(),
        Err(error) => return Err(csv_error(file, reader.get_ref(), &error)),
    };
    // The reader now stands just past the header's line end.
    let header_line = reader
        .get_ref()
        .line_at(reader.position().byte().saturating_sub(1));
    let columns = column_order(file, &header, header_line)?;

    let mut builder = RecordingBuilder::new();
    let mut ids: HashMap<Vec<u8>, EntityId> = HashMap::new();
    // Rows usually cycle through the entities in a fixed order: guessing the next one saves a
    // hash lookup per row on big files.
    let mut names_by_id: Vec<Vec<u8>> = Vec::new();
    let mut previous_id: Option<usize> = None;
    let mut last_time = f64::NEG_INFINITY;
    let mut last_time_line = 0;
    let mut unnormalised = 0usize;
    let mut record = csv::ByteRecord::new();
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(error) => return Err(csv_error(file, reader.get_ref(), &error)),
        }
        let line = reader
            .get_ref()
            .line_at(record.position().map_or(0, csv::Position::byte));
        if record.len() < COLUMNS.len() && record.iter().any(|field| field.contains(&b'\n')) {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                "a quoted field is not closed before the end of the file",
            )
            .expected("a closing '\"' (write a quote inside a quoted field as '\"\"')"));
        }
        if record.len() != COLUMNS.len() {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                format!("row has {} fields", record.len()),
            )
            .expected(format!("{} fields: {}", COLUMNS.len(), COLUMNS.join(","))));
        }
        let field = |column: usize| &record[columns[column]];
        let number = |column: usize| parse_number(file, line, column, field(column));

        let time = number(0)?;
        if time < last_time {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line,
                    column: "time".into(),
                },
                format!(
                    "time {} is earlier than {} on line {last_time_line}",
                    duet_ir::readable(time),
                    duet_ir::readable(last_time)
                ),
            )
            .expected("rows in time order (rows of one instant may come in any order)"));
        }
        if time > last_time {
            last_time = time;
            last_time_line = line;
        }

        let name = field(1);
        if name.is_empty() {
            return Err(ReadError::new(
                file,
                Place::Field {
                    line,
                    column: "entity".into(),
                },
                "the entity name is empty",
            )
            .expected("the name of a hand or object"));
        }
        let guess = previous_id.map_or(0, |previous| (previous + 1) % names_by_id.len().max(1));
        let id = match names_by_id.get(guess) {
            Some(known) if known.as_slice() == name => EntityId(guess as u32),
            _ => match ids.get(name) {
                Some(&id) => id,
                None => {
                    let text = std::str::from_utf8(name).map_err(|_| {
                        ReadError::new(
                            file,
                            Place::Field {
                                line,
                                column: "entity".into(),
                            },
                            "the entity name is not UTF-8",
                        )
                    })?;
                    let id = builder.entity(text);
                    ids.insert(name.to_vec(), id);
                    names_by_id.push(name.to_vec());
                    id
                }
            },
        };
        previous_id = Some(id.index());

        let position = [number(2)? * scale, number(3)? * scale, number(4)? * scale];
        let quaternion = [number(5)?, number(6)?, number(7)?, number(8)?];
        let norm = quaternion.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-9 {
            return Err(ReadError::new(
                file,
                Place::Line(line),
                "the quaternion (qx, qy, qz, qw) is zero",
            )
            .expected("a rotation quaternion, e.g. 0,0,0,1 for no rotation"));
        }
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            unnormalised += 1;
        }
        builder.push_components(id, time, position, quaternion);
    }

    if unnormalised > 0 {
        builder.warn(format!(
            "{unnormalised} quaternions had a norm off by more than {QUATERNION_NORM_TOLERANCE} and were normalised"
        ));
    }
    builder
        .finish(
            SourceFormat::Csv,
            "world".into(),
            TimeSource::TimeColumn,
            None,
        )
        .ok_or_else(|| {
            ReadError::new(file, Place::File, "the recording has no samples")
                .expected(format!("rows under the header {}", COLUMNS.join(",")))
        })
}

/// Passes bytes through to the CSV parser and remembers where each line starts, because the
/// csv crate's own line numbers skip blank and comment lines.
struct LineIndex<R> {
    inner: R,
    consumed: u64,
    line_starts: Vec<u64>,
}

impl<R> LineIndex<R> {
    fn new(inner: R) -> Self {
        LineIndex {
            inner,
            consumed: 0,
            line_starts: Vec::new(),
        }
    }

    /// The 1-based line holding byte `offset`.
    fn line_at(&self, offset: u64) -> u64 {
        self.line_starts.partition_point(|&start| start <= offset) as u64 + 1
    }
}

impl<R: std::io::Read> std::io::Read for LineIndex<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let read = self.inner.read(buf)?;
        let base = self.consumed;
        self.line_starts
            .extend(memchr::memchr_iter(b'\n', &buf[..read]).map(|at| base + at as u64 + 1));
        self.consumed += read as u64;
        Ok(read)
    }
}

/// Index of each canonical column in the file's header.
fn column_order(file: &str, header: &csv::ByteRecord, line: u64) -> Result<[usize; 9], ReadError> {
    let expected = || format!("the header {}", COLUMNS.join(","));
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(ReadError::new(file, Place::File, "the file is empty").expected(expected()));
    }
    let names: Vec<String> = header
        .iter()
        .map(|name| String::from_utf8_lossy(name).trim().to_lowercase())
        .collect();
    let mut order = [0usize; 9];
    for (slot, column) in order.iter_mut().zip(COLUMNS) {
        *slot = names
            .iter()
            .position(|name| name == column)
            .ok_or_else(|| {
                ReadError::new(
                    file,
                    Place::Line(line),
                    format!("the header has no column '{column}'"),
                )
                .expected(expected())
            })?;
    }
    if let Some(twice) = names
        .iter()
        .enumerate()
        .find(|(index, name)| names[..*index].contains(name))
        .map(|(_, name)| name)
    {
        return Err(ReadError::new(
            file,
            Place::Line(line),
            format!("the column '{twice}' appears twice"),
        )
        .expected(expected()));
    }
    if let Some(extra) = names.iter().find(|name| !COLUMNS.contains(&name.as_str())) {
        return Err(
            ReadError::new(file, Place::Line(line), format!("unknown column '{extra}'"))
                .expected(expected()),
        );
    }
    Ok(order)
}

fn parse_number(file: &str, line: u64, column: usize, text: &[u8]) -> Result<f64, ReadError> {
    let place = || Place::Field {
        line,
        column: COLUMNS[column].into(),
    };
    let text = text.trim_ascii();
    let value = std::str::from_utf8(text)
        .ok()
        .and_then(|text| text.parse::<f64>().ok());
    match value {
        Some(value) if value.is_finite() => Ok(value),
        Some(value) => {
            Err(
                ReadError::new(file, place(), format!("{value} is not a finite number"))
                    .expected(format!("a finite {}", quantity(column))),
            )
        }
        None if text.is_empty() => Err(ReadError::new(file, place(), "the field is empty")
            .expected(format!(
                "a {} (leave the row out when the entity was not observed)",
                quantity(column)
            ))),
        None => Err(ReadError::new(
            file,
            place(),
            format!("'{}' is not a number", String::from_utf8_lossy(text)),
        )
        .expected(format!("a {}", quantity(column)))),
    }
}

fn quantity(column: usize) -> &'static str {
    match column {
        0 => "time in seconds",
        2..=4 => "position coordinate",
        _ => "quaternion component",
    }
}

// `csv::ErrorKind` is non-exhaustive: kinds added later still get a message.
#[allow(clippy::wildcard_enum_match_arm)]
fn csv_error<R>(file: &str, lines: &LineIndex<R>, error: &csv::Error) -> ReadError {
    let place = error.position().map_or(Place::File, |position| {
        Place::Line(lines.line_at(position.byte()))
    });
    let message = match error.kind() {
        csv::ErrorKind::Utf8 { .. } => "the row is not valid UTF-8".to_owned(),
        csv::ErrorKind::Io(error) => format!("cannot read: {error}"),
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!("row has {len} fields where the header has {expected_len}")
        }
        _ => format!("malformed CSV: {error}"),
    };
    ReadError::new(file, place, message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LengthUnit;

    fn read_text(text: &str) -> Result<Recording, ReadError> {
        read("t.csv", text.as_bytes(), &ReadOptions::default())
    }

    const HEADER: &str = "time,entity,x,y,z,qx,qy,qz,qw\n";

    #[test]
    fn reads_rows_of_any_order_within_an_instant() {
        let text = format!(
            "# a comment\n{HEADER}1.0,b,1,2,3,0,0,0,1\n1.0,a,0,0,0,0,0,0,2\n1.5,a,0.1,0,0,0,0,0,1\n"
        );
        let recording = read_text(&text).unwrap();
        assert_eq!(recording.entities.len(), 2);
        assert_eq!(recording.entities[0].name, "b");
        assert_eq!(recording.tracks[1].len(), 2);
        assert_eq!(recording.tracks[1].times, vec![0.0, 0.5]);
        assert_eq!(recording.time_origin_s, 1.0);
        // Normalised on read, and counted.
        assert!((recording.tracks[1].poses[0].rotation.quaternion().norm() - 1.0).abs() < 1e-12);
        assert_eq!(recording.warnings.len(), 1);
    }

    #[test]
    fn names_may_hold_commas_and_quotes() {
        let text = format!("{HEADER}0,\"cup, \"\"blue\"\"\",1,2,3,0,0,0,1\n");
        let recording = read_text(&text).unwrap();
        assert_eq!(recording.entities[0].name, "cup, \"blue\"");
    }

    #[test]
    fn millimetres_are_scaled() {
        let text = format!("{HEADER}0,a,1000,0,-500,0,0,0,1\n");
        let options = ReadOptions {
            length_unit: Some(LengthUnit::Millimetres),
            ..ReadOptions::default()
        };
        let recording = read("t.csv", text.as_bytes(), &options).unwrap();
        assert_eq!(
            recording.tracks[0].poses[0].translation.vector.as_slice(),
            &[1.0, 0.0, -0.5]
        );
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let cases = [
            (
                format!("{HEADER}0,a,1,2,x,0,0,0,1\n"),
                "t.csv:2: column 'z': 'x' is not a number; expected a position coordinate",
            ),
            (
                format!("{HEADER}0,a,1,2,NaN,0,0,0,1\n"),
                "t.csv:2: column 'z': NaN is not a finite number; expected a finite position coordinate",
            ),
            (
                format!("{HEADER}0,a,1,2,3,0,0,0,0\n"),
                "t.csv:2: the quaternion (qx, qy, qz, qw) is zero; expected a rotation quaternion, e.g. 0,0,0,1 for no rotation",
            ),
            (
                format!("{HEADER}1,a,1,2,3,0,0,0,1\n0.5,a,1,2,3,0,0,0,1\n"),
                "t.csv:3: column 'time': time 0.5 is earlier than 1 on line 2; expected rows in time order (rows of one instant may come in any order)",
            ),
            (
                format!("{HEADER}1,a,1,2,3,0,0,1\n"),
                "t.csv:2: row has 8 fields; expected 9 fields: time,entity,x,y,z,qx,qy,qz,qw",
            ),
            (
                "time,entity,x,y,z,qx,qy,qz\n".to_owned(),
                "t.csv:1: the header has no column 'qw'; expected the header time,entity,x,y,z,qx,qy,qz,qw",
            ),
            (
                HEADER.to_owned(),
                "t.csv: the recording has no samples; expected rows under the header time,entity,x,y,z,qx,qy,qz,qw",
            ),
            (
                String::new(),
                "t.csv: the file is empty; expected the header time,entity,x,y,z,qx,qy,qz,qw",
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(
                read_text(&text).unwrap_err().to_string(),
                expected,
                "input:\n{text}"
            );
        }
    }
}
