#!/usr/bin/env bash
# The dashboard's tests: unit tests of its pure modules (Node) and end-to-end tests driving
# headless Chromium against the real server (tests/browser/). Builds the release binary when it
# is missing or older than the sources, installs the test dependencies, runs `node --test`.
# Screenshots go to artifacts/screenshots/.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-browser-test-deps.sh

# cargo decides whether anything changed; a no-op when the binary is current.
cargo build --release --locked -p rotometer-server --bin rotometer

export ROTOMETER_BIN="${ROTOMETER_BIN:-${CARGO_TARGET_DIR:-$PWD/target}/release/rotometer}"
mkdir -p artifacts/screenshots
cd tests/browser
node --test --test-concurrency=1 unit/ e2e/
