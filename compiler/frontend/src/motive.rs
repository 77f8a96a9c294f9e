//! OptiTrack Motive CSV reader (placeholder until it lands in this session).

use duet_ir::Recording;

use crate::{Place, ReadError, ReadOptions};

/// Reads a Motive CSV export's rigid bodies into a recording.
pub fn read(file: &str, _bytes: &[u8], _options: &ReadOptions) -> Result<Recording, ReadError> {
    Err(ReadError::new(file, Place::File, "the Motive reader is not built yet"))
}
