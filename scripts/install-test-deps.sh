#!/usr/bin/env bash
# Installs what the test suite needs beyond the Rust toolchain (idempotent): the browser-test
# dependencies (Debian's chromium, the npm packages in tests/browser). The Rust components
# rustfmt and clippy come with the machine's toolchain; they cannot be downloaded here.
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in rustfmt cargo-clippy; do
  command -v "$tool" >/dev/null || { echo "missing $tool: install the rustfmt/clippy components" >&2; exit 1; }
done
if [ -x scripts/install-browser-test-deps.sh ]; then
  ./scripts/install-browser-test-deps.sh
fi
