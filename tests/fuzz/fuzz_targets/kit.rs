//! Fuzz target for the KIT Bimanual Actions reader: any take must give `Ok` or `Err`, never a
//! panic or a hang.
//!
//! Input layout: one flags byte, then the frame files' contents separated by the byte 0xFF
//! (which never occurs in UTF-8 JSON), at most 64 frames. Flags: bit 0 puts the frames
//! directly in the named folder instead of `3d_objects/`; bit 1 gives a 15 Hz rate; bit 2
//! numbers the frames from 1 and skips frame 2 (a gap); bit 3 adds a file that is not a frame.
//!
//! Run: `cargo +nightly fuzz run --fuzz-dir tests/fuzz kit tests/fuzz/seeds/kit`.

#![no_main]

use duet_frontend::ReadOptions;
use duet_frontend::kit::{self, Folder};
use libfuzzer_sys::fuzz_target;

const MAX_FRAMES: usize = 64;

struct Fuzzed<'a> {
    sub: &'static str,
    files: Vec<(String, &'a [u8])>,
}

impl Folder for Fuzzed<'_> {
    fn display(&self) -> String {
        "fuzz/take_0".to_owned()
    }

    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>> {
        if sub == self.sub {
            Ok(Some(self.files.iter().map(|(name, _)| name.clone()).collect()))
        } else if sub.is_empty() {
            Ok(Some(vec![self.sub.to_owned()]))
        } else {
            Ok(None)
        }
    }

    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        self.files
            .iter()
            .find(|(file, _)| sub == self.sub && file == name)
            .map(|(_, bytes)| bytes.to_vec())
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, name.to_owned()))
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&flags, rest)) = data.split_first() else { return };
    let sub = if flags & 1 != 0 { "" } else { "3d_objects" };
    let mut files: Vec<(String, &[u8])> = Vec::new();
    let mut index = if flags & 4 != 0 { 1 } else { 0 };
    for part in rest.split(|byte| *byte == 0xFF).take(MAX_FRAMES) {
        if flags & 4 != 0 && index == 2 {
            index += 1;
        }
        files.push((format!("frame_{index}.json"), part));
        index += 1;
    }
    if flags & 8 != 0 {
        files.push(("notes.txt".to_owned(), b"not a frame"));
    }
    let options = ReadOptions { frame_rate_hz: (flags & 2 != 0).then_some(15.0), ..ReadOptions::default() };
    let _ = kit::read(&Fuzzed { sub, files }, &options);
});
