//! KIT Bimanual Actions reader (placeholder until it lands in this session).

use duet_ir::Recording;

use crate::{Place, ReadError, ReadOptions};

/// A folder of files, listed and read by the caller (the CLI does the IO).
pub trait Folder {
    /// How the folder is named to the user.
    fn display(&self) -> String;
    /// Names of the files in the sub-folder `sub` (relative names, any order), or `None` when
    /// the sub-folder does not exist.
    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>>;
    /// The bytes of `sub/name`.
    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>>;
}

/// Reads a KIT take folder into a recording.
pub fn read(take: &dyn Folder, _options: &ReadOptions) -> Result<Recording, ReadError> {
    Err(ReadError::new(take.display(), Place::File, "the KIT reader is not built yet"))
}
