#!/usr/bin/env bash
# The whole test suite, on a fresh machine: installs what the tests need, then checks
# formatting, lints and runs every test (unit, property, real-data, end-to-end against the real
# server, and the dashboard in headless Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-test-deps.sh
cargo fmt --all --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# The binary the end-to-end and browser tests start (built once, the same way `escargot` would).
cargo build --release --locked -p rotometer-server --bin rotometer
export ROTOMETER_BIN="${CARGO_TARGET_DIR:-$PWD/target}/release/rotometer"
cargo test --workspace --locked --release
./scripts/test-browser.sh
