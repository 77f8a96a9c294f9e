//! Fuzz target for the BVH reader: any bytes must give `Ok` or `Err`, never a panic or a hang,
//! as one file and as a folder take of two files (the bytes split in half).
//!
//! Run: `cargo +nightly fuzz run --fuzz-dir tests/fuzz bvh tests/fuzz/seeds/bvh`.

#![no_main]

use duet_frontend::bvh::{self, JointRequest};
use duet_frontend::kit::Folder;
use duet_frontend::{LengthUnit, ReadOptions};
use libfuzzer_sys::fuzz_target;

/// Two files in memory.
struct Two<'a>(&'a [u8], &'a [u8]);

impl Folder for Two<'_> {
    fn display(&self) -> String {
        "fuzz".to_owned()
    }

    fn list(&self, _sub: &str) -> std::io::Result<Option<Vec<String>>> {
        Ok(Some(vec!["a.bvh".to_owned(), "b.bvh".to_owned()]))
    }

    fn read(&self, _sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        Ok(if name == "a.bvh" { self.0 } else { self.1 }.to_vec())
    }
}

fuzz_target!(|data: &[u8]| {
    // Unit guessed, no joints asked for.
    let _ = bvh::read("fuzz.bvh", data, &ReadOptions::default());
    // Unit given, a joint asked for (by its short and its qualified name).
    let options = ReadOptions {
        length_unit: Some(LengthUnit::Centimetres),
        joints: ["INDEX_MCP", "b/INDEX_MCP"]
            .iter()
            .map(|name| JointRequest { name: (*name).to_owned(), file: "scene.toml".to_owned(), line: 1 })
            .collect(),
        ..ReadOptions::default()
    };
    let _ = bvh::read("fuzz.bvh", data, &options);
    let half = data.len() / 2;
    let _ = bvh::read_folder(&Two(&data[..half], &data[half..]), &options);
});
