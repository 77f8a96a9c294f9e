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

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings denied)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo test"
# With CI=true insta fails on a new or changed snapshot instead of writing it.
cargo test --workspace --locked

step "mdbook build"
mdbook build book
