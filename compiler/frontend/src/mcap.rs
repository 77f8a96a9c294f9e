//! MCAP reader (placeholder until the MCAP reader lands in this session).

use duet_ir::Recording;

use crate::{Place, ReadError, ReadOptions};

/// Reads an MCAP file's pose channels into a recording.
pub fn read(file: &str, _bytes: &[u8], _options: &ReadOptions) -> Result<Recording, ReadError> {
    Err(ReadError::new(file, Place::File, "the MCAP reader is not built yet"))
}
