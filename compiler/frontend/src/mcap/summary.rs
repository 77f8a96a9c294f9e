//! The summary section of an MCAP file (its schemas, channels, chunk indexes and statistics),
//! and the check that keeps damaged records away from the `mcap` crate's record parser.
//!
//! `mcap::parse_record` (through binrw) reserves the whole length a string field claims before
//! reading it, so a damaged record can ask for 4 GB (found by fuzzing, through
//! `mcap::Summary::read`). [`well_formed`] checks that every length-prefixed field of the
//! records this reader parses fits inside the record; the summary is read here with that check
//! rather than with `mcap::Summary::read`. A summary that does not check out is ignored: the
//! linear read of the data section does not need it.

use std::collections::BTreeMap;

use mcap::records::{self, ChunkIndex, Record, SchemaHeader, Statistics, op};

/// Footer record: opcode, length, summary start, summary offset start, CRC.
const FOOTER_RECORD: usize = 1 + 8 + 8 + 8 + 4;

/// What the summary says.
#[derive(Debug, Default)]
pub(super) struct Summary {
    /// Schema records.
    pub schemas: Vec<SchemaHeader>,
    /// Channel records.
    pub channels: Vec<records::Channel>,
    /// Chunk indexes.
    pub chunk_indexes: Vec<ChunkIndex>,
    /// The statistics record, if any.
    pub statistics: Option<Statistics>,
}

impl Summary {
    /// Whether the summary repeats every channel of the file (writers may leave channels out
    /// of it): only then can it stand for the channels of chunks that are not read.
    pub(super) fn has_every_channel(&self) -> bool {
        !self.channels.is_empty()
            && self
                .statistics
                .as_ref()
                .is_none_or(|stats| stats.channel_count as usize == self.channels.len())
    }

    /// Message counts per channel id, from the statistics.
    pub(super) fn message_counts(&self) -> BTreeMap<u16, u64> {
        self.statistics
            .as_ref()
            .map(|stats| stats.channel_message_counts.clone())
            .unwrap_or_default()
    }
}

/// Reads the summary section, if the file has one that is whole and well formed.
pub(super) fn read(bytes: &[u8]) -> Option<Summary> {
    let magic = mcap::MAGIC.len();
    if bytes.len() < 2 * magic + FOOTER_RECORD || !bytes.ends_with(mcap::MAGIC) {
        return None;
    }
    let footer_start = bytes.len() - magic - FOOTER_RECORD;
    let footer = &bytes[footer_start..bytes.len() - magic];
    if footer[0] != op::FOOTER {
        return None;
    }
    let summary_start = usize::try_from(u64_at(footer, 9)?).ok()?;
    if summary_start == 0 || summary_start < magic || summary_start > footer_start {
        return None;
    }
    let mut summary = Summary::default();
    let mut rest = &bytes[summary_start..footer_start];
    while !rest.is_empty() {
        let opcode = rest[0];
        let length = usize::try_from(u64_at(rest, 1)?).ok()?;
        let body = rest.get(9..9usize.checked_add(length)?)?;
        rest = &rest[9 + length..];
        if !matches!(
            opcode,
            op::SCHEMA | op::CHANNEL | op::CHUNK_INDEX | op::STATISTICS
        ) {
            continue;
        }
        if !well_formed(opcode, body) {
            return None;
        }
        let record = mcap::parse_record(opcode, body).ok()?;
        if let Record::Schema { header, .. } = record {
            summary.schemas.push(header);
        } else if let Record::Channel(channel) = record {
            summary.channels.push(channel);
        } else if let Record::ChunkIndex(index) = record {
            summary.chunk_indexes.push(index);
        } else if let Record::Statistics(statistics) = record {
            summary.statistics = Some(statistics);
        }
    }
    Some(summary)
}

/// Whether every length-prefixed field of a schema, channel, chunk index or statistics record
/// fits inside the record (other records are not checked and not parsed by this reader).
pub(super) fn well_formed(opcode: u8, body: &[u8]) -> bool {
    use Field::{Bytes, IntMap, Str, StrMap, U16, U32, U64};
    let layout: &[Field] = match opcode {
        op::SCHEMA => &[U16, Str, Str, Bytes],
        op::CHANNEL => &[U16, U16, Str, Str, StrMap],
        op::CHUNK_INDEX => &[U64, U64, U64, U64, IntMap, U64, Str, U64, U64],
        op::STATISTICS => &[U64, U16, U32, U32, U32, U32, U64, U64, IntMap],
        _ => return true,
    };
    let mut at = 0usize;
    for field in layout {
        let Some(next) = field.end(body, at) else {
            return false;
        };
        at = next;
    }
    true
}

/// The fields of the records [`well_formed`] checks.
#[derive(Clone, Copy)]
enum Field {
    U16,
    U32,
    U64,
    /// A u32 length and that many bytes of UTF-8.
    Str,
    /// A u32 length and that many bytes.
    Bytes,
    /// A u32 byte length and string pairs filling it.
    StrMap,
    /// A u32 byte length and fixed-size entries filling it.
    IntMap,
}

impl Field {
    /// Where the field that starts at `at` ends, if it fits in `body`.
    fn end(self, body: &[u8], at: usize) -> Option<usize> {
        let fixed = |size: usize| at.checked_add(size).filter(|end| *end <= body.len());
        let prefixed = || {
            let length = u32_at(body, at)? as usize;
            at.checked_add(4)?
                .checked_add(length)
                .filter(|end| *end <= body.len())
        };
        match self {
            Field::U16 => fixed(2),
            Field::U32 => fixed(4),
            Field::U64 => fixed(8),
            Field::Str | Field::Bytes | Field::IntMap => prefixed(),
            Field::StrMap => {
                let end = prefixed()?;
                let mut inner = at + 4;
                while inner < end {
                    inner = Field::Str.end(&body[..end], inner)?;
                    inner = Field::Str.end(&body[..end], inner)?;
                }
                Some(end)
            }
        }
    }
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    bytes
        .get(at..at.checked_add(4)?)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    bytes
        .get(at..at.checked_add(8)?)
        .and_then(|b| <[u8; 8]>::try_from(b).ok())
        .map(u64::from_le_bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_longer_than_its_record_is_caught() {
        // Schema id 1, name "ab", encoding of claimed length 0xffffffff.
        let mut body = vec![1, 0, 2, 0, 0, 0, b'a', b'b'];
        body.extend(u32::MAX.to_le_bytes());
        assert!(!well_formed(op::SCHEMA, &body));
        let mut body = vec![1, 0, 2, 0, 0, 0, b'a', b'b', 0, 0, 0, 0];
        body.extend(0u32.to_le_bytes());
        assert!(well_formed(op::SCHEMA, &body));
    }

    #[test]
    fn channel_metadata_strings_are_checked() {
        let mut body = vec![3, 0, 1, 0];
        for text in ["/tf", "cdr"] {
            body.extend((text.len() as u32).to_le_bytes());
            body.extend(text.as_bytes());
        }
        // A map of 8 bytes holding a key whose length runs past the map.
        body.extend(8u32.to_le_bytes());
        body.extend(100u32.to_le_bytes());
        body.extend(0u32.to_le_bytes());
        assert!(!well_formed(op::CHANNEL, &body));
    }
}
