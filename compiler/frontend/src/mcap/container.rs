//! Walks the records of an MCAP file in file order: schemas, channels and messages, whether
//! they sit in the data section or inside chunks (uncompressed, zstd or lz4).
//!
//! This drives the `mcap` crate's sans-io [`LinearReader`] over the bytes itself instead of
//! using `MessageStream`, for three reasons:
//!
//! - byte offsets: every top-level record is fed exactly the bytes the reader asks for, so the
//!   offset of each record is known and errors can name it;
//! - no copies: message bodies are borrowed from the reader's buffers, never copied per
//!   message, and chunks the summary index shows to hold no wanted channel are not
//!   decompressed at all;
//! - bounded memory on damaged input: every reader has a record length limit (the file size at
//!   the top level, a bound derived from the chunk's sizes inside a chunk), where
//!   `MessageStream` sets none inside chunks and would try to allocate whatever a corrupt
//!   length says.
//!
//! A file that ends early (a recorder that was killed) yields every complete message, including
//! those of a partly written chunk, and then reports [`End::Truncated`]. Any other damage is a
//! [`WalkError::Container`] naming the byte where the damaged record starts.

use mcap::McapError;
use mcap::records::{self, MessageHeader, Record, SchemaHeader, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// Bytes of a record's opcode and length prefix.
const RECORD_PREFIX: usize = 9;

/// The least a reader may buffer, so that a decompressor always has room to make progress.
const MIN_LIMIT: u64 = 1 << 16;

/// One record the walk hands to its visitor.
pub(super) enum Event<'a> {
    /// A schema record (its data is not needed: the decoders are hand-written).
    Schema(SchemaHeader),
    /// A channel record, and its byte offset outside chunks.
    Channel(records::Channel, Option<u64>),
    /// A message record and its body.
    Message {
        /// Channel, sequence and times.
        header: MessageHeader,
        /// The message body, borrowed from the reader's buffer.
        data: &'a [u8],
        /// Byte offset of the record in the file; `None` inside a chunk, where only the chunk
        /// has a file offset.
        offset: Option<u64>,
    },
}

/// How the walk ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum End {
    /// The data section was read to its end record (or to a complete end of file).
    Complete,
    /// The file ends inside a record.
    Truncated {
        /// The file's length: where the damage is.
        at: u64,
        /// Where the incomplete record starts.
        record_start: u64,
        /// Whether the incomplete record is a chunk whose complete messages were still read.
        in_chunk: bool,
    },
}

/// What stops a walk.
#[derive(Debug)]
pub(super) enum WalkError<E> {
    /// The container is damaged (not truncation).
    Container {
        /// Byte offset of the damaged record (or chunk).
        offset: u64,
        /// What is wrong, as a sentence fragment.
        message: String,
    },
    /// The visitor refused an event.
    Visitor(E),
}

/// Walks `bytes` (a whole MCAP file) and calls `visit` for every schema, channel and message in
/// file order. `skip_chunk(offset)` says whether the chunk record at that offset can be skipped
/// without decompressing it.
pub(super) fn walk<E>(
    bytes: &[u8],
    mut skip_chunk: impl FnMut(u64) -> bool,
    mut visit: impl FnMut(Event<'_>) -> Result<(), E>,
) -> Result<End, WalkError<E>> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_skip_end_magic(false)
            .with_record_length_limit(bytes.len().max(RECORD_PREFIX)),
    );
    let ends_with_magic = bytes.len() >= 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC);
    let mut fed = 0usize;
    // End of the last complete record (at first, of the magic): where the next one starts.
    let mut record_end = mcap::MAGIC.len().min(bytes.len());
    loop {
        let event = match reader.next_event() {
            None => return Ok(End::Complete),
            Some(Ok(event)) => event,
            Some(Err(error)) => {
                // A record that runs past the end of the file (or claims more bytes than the
                // file has) means the file was cut short, unless the file ends with the MCAP
                // magic: then it is complete and the record's length is damaged.
                let past_end = matches!(
                    error,
                    McapError::UnexpectedEof | McapError::RecordTooLarge { .. }
                );
                if past_end && !ends_with_magic {
                    return salvage(bytes, record_end, &mut visit);
                }
                let message = if past_end {
                    "the record runs past the end of the file, which ends with the MCAP magic: its length is damaged".to_owned()
                } else {
                    describe(&error)
                };
                return Err(WalkError::Container {
                    offset: record_end as u64,
                    message,
                });
            }
        };
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let take = need.min(bytes.len() - fed);
                reader.insert(take).copy_from_slice(&bytes[fed..fed + take]);
                reader.notify_read(take);
                fed += take;
            }
            LinearReadEvent::Record { opcode, data } => {
                // Every request was filled exactly, so the record ends where feeding stopped.
                let start = fed.saturating_sub(RECORD_PREFIX + data.len());
                record_end = fed;
                match opcode {
                    op::DATA_END => return Ok(End::Complete),
                    op::CHUNK if !skip_chunk(start as u64) => {
                        read_chunk(&bytes[start..fed], start as u64, false, &mut visit)?;
                    }
                    op::SCHEMA | op::CHANNEL | op::MESSAGE => {
                        if !super::summary::well_formed(opcode, data) {
                            return Err(WalkError::Container {
                                offset: start as u64,
                                message: malformed(opcode),
                            });
                        }
                        let record = mcap::parse_record(opcode, data).map_err(|error| {
                            WalkError::Container {
                                offset: start as u64,
                                message: describe(&error),
                            }
                        })?;
                        if let Some(event) = to_event(record, Some(start as u64)) {
                            visit(event).map_err(WalkError::Visitor)?;
                        }
                    }
                    // Headers, indexes, attachments, metadata and unknown records carry no poses.
                    _ => {}
                }
            }
        }
    }
}

/// The file ends inside the record that starts at `record_start`. When that record is a
/// chunk, reads the complete messages of its written part; then reports the truncation.
fn salvage<E>(
    bytes: &[u8],
    record_start: usize,
    visit: &mut impl FnMut(Event<'_>) -> Result<(), E>,
) -> Result<End, WalkError<E>> {
    let at = bytes.len() as u64;
    let in_chunk = record_start >= mcap::MAGIC.len() && bytes.get(record_start) == Some(&op::CHUNK);
    if in_chunk {
        read_chunk(&bytes[record_start..], record_start as u64, true, visit)?;
    }
    Ok(End::Truncated {
        at,
        record_start: record_start as u64,
        in_chunk,
    })
}

/// Reads the records of one chunk record (`chunk` holds the record with its opcode and length
/// prefix). With `partial`, the chunk is known to be cut short: reading stops quietly where its
/// data ends.
fn read_chunk<E>(
    chunk: &[u8],
    offset: u64,
    partial: bool,
    visit: &mut impl FnMut(Event<'_>) -> Result<(), E>,
) -> Result<(), WalkError<E>> {
    let damaged = |message: String| WalkError::Container {
        offset,
        message: format!("in the chunk at byte {offset}: {message}"),
    };
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(chunk_limit(chunk)),
    );
    let mut fed = 0usize;
    while let Some(event) = reader.next_event() {
        let event = match event {
            Ok(event) => event,
            // A chunk cut short ends in an incomplete record, or in bytes that do not
            // decompress; what came before it has been read.
            Err(_) if partial => return Ok(()),
            Err(error) => return Err(damaged(describe(&error))),
        };
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let take = need.min(chunk.len() - fed);
                reader.insert(take).copy_from_slice(&chunk[fed..fed + take]);
                reader.notify_read(take);
                fed += take;
            }
            LinearReadEvent::Record { opcode, data } => {
                match opcode {
                    op::SCHEMA | op::CHANNEL | op::MESSAGE => {
                        if !super::summary::well_formed(opcode, data) {
                            return Err(damaged(malformed(opcode)));
                        }
                        let record = mcap::parse_record(opcode, data)
                            .map_err(|error| damaged(describe(&error)))?;
                        if let Some(event) = to_event(record, None) {
                            visit(event).map_err(WalkError::Visitor)?;
                        }
                    }
                    // Chunks hold no other records that matter here.
                    _ => {}
                }
            }
        }
    }
    Ok(())
}

/// The longest record a chunk's reader may buffer. A record inside a chunk cannot be longer
/// than the chunk's uncompressed size, and that size cannot honestly exceed what its
/// compression can expand its compressed bytes to (lz4 at most 255 times, zstd at most about
/// 32768 times, with RLE blocks); a damaged header cannot make the reader allocate more.
fn chunk_limit(chunk: &[u8]) -> usize {
    let available = chunk.len().saturating_sub(RECORD_PREFIX) as u64;
    let Some((uncompressed, compression, compressed)) =
        chunk.get(RECORD_PREFIX..).and_then(chunk_sizes)
    else {
        // Too short for a chunk header: the reader reports that itself.
        return MIN_LIMIT as usize;
    };
    let compressed = compressed.min(available);
    let ratio: u64 = match compression {
        b"" => 1,
        b"lz4" => 256,
        _ => 32_768,
    };
    let bound = compressed.saturating_mul(ratio).saturating_add(MIN_LIMIT);
    let limit = uncompressed.max(compressed).max(MIN_LIMIT).min(bound);
    usize::try_from(limit).unwrap_or(usize::MAX)
}

/// The uncompressed size, compression and compressed size of a chunk record's body, read from
/// its header alone (the body may be cut short).
fn chunk_sizes(body: &[u8]) -> Option<(u64, &[u8], u64)> {
    let u64_at = |at: usize| {
        body.get(at..at + 8)
            .and_then(|b| <[u8; 8]>::try_from(b).ok())
            .map(u64::from_le_bytes)
    };
    // message start and end times (8 + 8), uncompressed size (8), CRC (4), compression.
    let uncompressed = u64_at(16)?;
    let length = body
        .get(28..32)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)? as usize;
    let compression = body.get(32..32usize.checked_add(length)?)?;
    let compressed = u64_at(32 + length)?;
    Some((uncompressed, compression, compressed))
}

fn to_event(record: Record<'_>, offset: Option<u64>) -> Option<Event<'_>> {
    if let Record::Schema { header, .. } = record {
        return Some(Event::Schema(header));
    }
    if let Record::Channel(channel) = record {
        return Some(Event::Channel(channel, offset));
    }
    if let Record::Message { header, data } = record {
        return match data {
            std::borrow::Cow::Borrowed(data) => Some(Event::Message {
                header,
                data,
                offset,
            }),
            // parse_record borrows from its input; an owned body cannot occur.
            std::borrow::Cow::Owned(_) => None,
        };
    }
    None
}

/// The message for a record whose length-prefixed fields run past its end.
fn malformed(opcode: u8) -> String {
    let kind = match opcode {
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        _ => "message",
    };
    format!("the {kind} record is damaged: a field runs past the end of the record")
}

/// The crate's error as a sentence fragment for users.
fn describe(error: &McapError) -> String {
    if matches!(error, McapError::BadMagic) {
        return "the MCAP magic bytes are missing or damaged".to_owned();
    }
    if matches!(error, McapError::UnexpectedEof | McapError::UnexpectedEoc) {
        return "a record runs past the end of its chunk".to_owned();
    }
    if let McapError::BadChunkCrc { saved, calculated } = error {
        return format!(
            "the chunk is damaged: its CRC is {saved:08x} but its data gives {calculated:08x}"
        );
    }
    if let McapError::UnsupportedCompression(name) = error {
        return format!(
            "the chunk is compressed with '{name}', which this reader does not decompress (it reads zstd and lz4)"
        );
    }
    if let McapError::RecordTooLarge { opcode, len } = error {
        return format!(
            "record with opcode 0x{opcode:02x} claims a length of {len} bytes, more than the file or chunk can hold"
        );
    }
    let text = error.to_string();
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => text,
    }
}
