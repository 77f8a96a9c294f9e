#!/usr/bin/env bash
# Regenerates the synthetic demonstrations in this folder: one recording per scenario, each with
# its scene manifest (<stem>.scene.toml) and its ground truth (<stem>.truth.json).
#
# The set mixes formats (canonical CSV, Motive CSV, MCAP in json, protobuf and cdr), noise
# profiles and rates, and has two mirrored variants. Each file is under 1 MB.
#
# Usage: examples/demos/generate.sh            (builds and runs the release binary)
#        DUET=path/to/duet examples/demos/generate.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
if [[ -z "${DUET:-}" ]]; then
    cargo build --quiet --release --manifest-path "$root/Cargo.toml" -p duet-cli
    DUET="$root/target/release/duet"
fi
cd "$here"
synth() { "$DUET" synth "$@"; }

synth cups            --seed 1 --noise mocap      --rate 60                     -o cups.csv
synth profiles        --seed 1 --noise mocap      --rate 60                     -o profiles.motive.csv
synth pan_cotransport --seed 1 --noise mocap      --rate 120 --encoding json     -o pan_cotransport.mcap
synth box_cotransport --seed 1 --noise markerless --rate 30  --encoding protobuf -o box_cotransport.mcap
synth pan_cover       --seed 1 --noise markerless --rate 30                     -o pan_cover.csv
synth assembly        --seed 1 --noise mocap      --rate 120 --encoding cdr      -o assembly.mcap
synth pour            --seed 1 --noise mocap      --rate 100                    -o pour.motive.csv
synth stir            --seed 1 --noise mocap      --rate 60  --encoding protobuf --mirror -o stir.mcap
synth handover        --seed 1 --noise none       --rate 60                     -o handover.csv
synth tray            --seed 1 --noise markerless --rate 30  --encoding cdr      -o tray.mcap
synth wipe            --seed 1 --noise markerless --rate 60  --mirror            -o wipe.csv
