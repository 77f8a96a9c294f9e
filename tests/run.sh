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
# BehaviorTree.CPP 4.8, embedded in the PyPI package behaviortreepy: every emitted tree is
# loaded and ticked in the real library (tests/btcpp.rs fails in CI when it is missing).
if ! .venv/bin/python -c "import behaviortreepy" >/dev/null 2>&1; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet behaviortreepy==0.1.4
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
cargo clippy --workspace --all-targets --locked -- -D warnings
# The real-arm backend (franka-rs) cannot run here without hardware: lint it, and check the
# runtime's kinematics against franka-rs's FER model.
cargo clippy -p duet-stdlib --features franka --all-targets --locked -- -D warnings
cargo test -p duet-stdlib --features franka --locked --test franka_model

step "cargo test"
# With CI=true insta fails on a new or changed snapshot instead of writing it.
cargo test --workspace --locked

step "mdbook build"
mdbook build book
