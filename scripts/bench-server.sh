#!/usr/bin/env bash
# Server benchmark: upload of a 24-hour 50 Hz CSV (speed, server memory), job time versus the
# offline analysis, and cohort-summary latency over 200 participants x 7 recordings.
# Everything runs on 127.0.0.1 against a temporary data directory. See docs/server.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p rotometer-server --bin rotometer
exec python3 scripts/bench-server.py target/release/rotometer "$@"
