#!/usr/bin/env bash
# Regenerates the BVH example: a synthetic handover written by `duet synth` as one BVH file
# with a ROOT per entity (Y up, metres; the unit is stated in the manifest, since BVH cannot
# state it), with its scene manifest and its ground truth. Real BVH takes (a folder of one-root
# files, as ManipNet's) are read the same way; see the book's "Input formats".
#
# Usage: examples/bvh/generate.sh            (builds and runs the release binary)
#        DUET=path/to/duet examples/bvh/generate.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
if [[ -z "${DUET:-}" ]]; then
    cargo build --quiet --release --manifest-path "$root/Cargo.toml" -p duet-cli
    DUET="$root/target/release/duet"
fi
cd "$here"
synth() { "$DUET" synth "$@"; }

synth handover --seed 1 --noise mocap --rate 30 -o handover.bvh
