//! Which reader a recording needs, from its name and first bytes.

/// A recording format Duet reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Canonical CSV.
    Csv,
    /// MCAP.
    Mcap,
    /// OptiTrack Motive CSV export.
    Motive,
    /// KIT Bimanual Actions take folder.
    Kit,
}

/// The MCAP magic that opens every MCAP file.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Decides the format of a file from its name and its first bytes (a few hundred suffice).
/// Folders are always KIT takes; the caller knows whether the path is a folder.
pub fn detect_format(name: &str, head: &[u8], is_folder: bool) -> Format {
    if is_folder {
        return Format::Kit;
    }
    if head.starts_with(MCAP_MAGIC) || name.to_ascii_lowercase().ends_with(".mcap") {
        return Format::Mcap;
    }
    let text = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
    // Motive exports open with their key,value metadata line; one without it still has the
    // `Type,` row and the `Frame,Time (Seconds)` header.
    let motive_rows = text.starts_with(b"Type,")
        || memchr::memmem::find(text, b"\nType,").is_some()
        || memchr::memmem::find(text, b"Frame,Time (Seconds)").is_some();
    if text.starts_with(b"Format Version,")
        || motive_rows
        || name.to_ascii_lowercase().ends_with(".motive.csv")
    {
        return Format::Motive;
    }
    Format::Csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_are_told_apart() {
        assert_eq!(
            detect_format("a.bin", b"\x89MCAP0\r\n\x01", false),
            Format::Mcap
        );
        assert_eq!(
            detect_format("take.csv", b"Format Version,1.23,Take Name,x", false),
            Format::Motive
        );
        assert_eq!(
            detect_format("demo.csv", b"time,entity,x", false),
            Format::Csv
        );
        assert_eq!(detect_format("take_3", b"", true), Format::Kit);
    }
}
