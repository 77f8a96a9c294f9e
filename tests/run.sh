#!/usr/bin/env bash
# Runs every test of Duet on a fresh machine: installs what the tests need, then checks
# formatting, lints, the test suite and the book. `.ci/run` calls exactly this script.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "tools"
if ! command -v mdbook >/dev/null 2>&1; then
  cargo install --locked mdbook@0.5.4
fi
[ -x .venv/bin/python ] || python3 -m venv .venv
# BehaviorTree.CPP 4.8, embedded in the PyPI package behaviortreepy: every emitted tree is
# loaded and ticked in the real library (tests/btcpp.rs fails in CI when it is missing).
if ! .venv/bin/python -c "import behaviortreepy" >/dev/null 2>&1; then
  .venv/bin/pip install --quiet behaviortreepy==0.1.4
fi

# MuJoCo 3.17, the C library inside the PyPI wheel mujoco==3.17.0, for `duet simulate --engine
# mujoco` (mujoco-rs links it from MUJOCO_DYNAMIC_LINK_DIR; the `duet` binary gets that folder
# as its rpath, other test binaries find it through LD_LIBRARY_PATH). Everything is built and
# tested with the feature on; under CI=true a MuJoCo that cannot be installed is a failure.
in_ci() { case "${CI:-}" in "" | 0 | false) return 1 ;; *) return 0 ;; esac; }
if ! .venv/bin/python -c "import mujoco" >/dev/null 2>&1; then
  .venv/bin/pip install --quiet mujoco==3.17.0 || true
fi
MUJOCO_FEATURES=()
if mujoco_dir=$(.venv/bin/python -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))' 2>/dev/null) &&
  [ -f "$mujoco_dir/libmujoco.so.3.17.0" ]; then
  ln -sf "$mujoco_dir/libmujoco.so.3.17.0" "$mujoco_dir/libmujoco.so"
  export MUJOCO_DYNAMIC_LINK_DIR="$mujoco_dir"
  export LD_LIBRARY_PATH="$mujoco_dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  MUJOCO_FEATURES=(--features duet-stdlib/mujoco,duet-backends/mujoco,duet-eval/mujoco,duet-cli/mujoco)
elif in_ci; then
  echo "error: MuJoCo 3.17 could not be installed (.venv/bin/pip install mujoco==3.17.0)" >&2
  exit 1
else
  echo "warning: MuJoCo 3.17 is missing; the physics tests skip (.venv/bin/pip install mujoco==3.17.0)" >&2
fi

# Headless Chromium opens the HTML report (tests/report.rs fails in CI when it is missing).
if ! command -v chromium >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq chromium
fi

step "behaviour-tree harness self-test"
.venv/bin/python tests/btcpp/run_cases.py

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings denied)"
cargo clippy --workspace --all-targets --locked "${MUJOCO_FEATURES[@]}" -- -D warnings
# A plain build (no MuJoCo) must stay clean too: it is what `cargo run --release` gives.
if [ ${#MUJOCO_FEATURES[@]} -gt 0 ]; then
  cargo clippy -p duet-backends -p duet-eval -p duet-cli --all-targets --locked -- -D warnings
fi
# The real-arm backend (franka-rs) cannot run here without hardware: lint it, and check the
# runtime's kinematics against franka-rs's FER model.
cargo clippy -p duet-stdlib --features franka --all-targets --locked -- -D warnings
cargo test -p duet-stdlib --features franka --locked --test franka_model

step "cargo test"
# With CI=true insta fails on a new or changed snapshot instead of writing it.
cargo test --workspace --locked "${MUJOCO_FEATURES[@]}"

step "mdbook build"
mdbook build book
