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
    /// A BVH file, or a folder of BVH files.
    Bvh,
}

/// The MCAP magic that opens every MCAP file.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Decides the format of a file from its name and its first bytes (a few hundred suffice).
/// For a folder (the caller knows whether the path is one) use [`detect_folder_format`]; a
/// folder named here is taken for a KIT take.
pub fn detect_format(name: &str, head: &[u8], is_folder: bool) -> Format {
    if is_folder {
        return Format::Kit;
    }
    let text = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
    let first_word = text.trim_ascii_start();
    if name.to_ascii_lowercase().ends_with(".bvh")
        || first_word
            .get(..9)
            .is_some_and(|word| word.eq_ignore_ascii_case(b"HIERARCHY"))
    {
        return Format::Bvh;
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

/// Decides the format of a folder from the names of its files: a folder that holds `*.bvh`
/// files is a BVH take, any other a KIT take.
pub fn detect_folder_format<'a>(names: impl IntoIterator<Item = &'a str>) -> Format {
    if names.into_iter().any(crate::bvh::is_bvh_name) {
        Format::Bvh
    } else {
        Format::Kit
    }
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
        assert_eq!(detect_format("hand.BVH", b"", false), Format::Bvh);
        assert_eq!(
            detect_format("hand.txt", b"\xef\xbb\xbf\r\nHIERARCHY\nROOT", false),
            Format::Bvh
        );
        assert_eq!(
            detect_folder_format(["scene.toml", "rightHand.bvh"]),
            Format::Bvh
        );
        assert_eq!(detect_folder_format(["3d_objects"]), Format::Kit);
    }
}
