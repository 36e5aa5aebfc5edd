#!/usr/bin/env bash
# Installs what the test suite needs beyond the Rust toolchain (idempotent): schemathesis (from
# PyPI, pinned in tests/schemathesis/requirements.txt) in the venv tests/schemathesis/.venv,
# and the browser-test dependencies (Debian's chromium, the npm packages in tests/browser). The
# Rust components rustfmt and clippy come with the machine's toolchain; they cannot be
# downloaded here.
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in rustfmt cargo-clippy; do
  command -v "$tool" >/dev/null || { echo "missing $tool: install the rustfmt/clippy components" >&2; exit 1; }
done

# schemathesis (tests/tests/server_schemathesis.rs). Reinstalled when the pins change.
venv=tests/schemathesis/.venv
reqs=tests/schemathesis/requirements.txt
python=$(command -v python3.11 || command -v python3 || true)
if [ -z "$python" ]; then
  echo "install-test-deps: Python 3 with venv and pip is needed for schemathesis" >&2
  exit 1
fi
if ! cmp -s "$reqs" "$venv/installed-requirements.txt" || [ ! -x "$venv/bin/schemathesis" ]; then
  echo "install-test-deps: installing schemathesis into $venv" >&2
  rm -rf "$venv"
  "$python" -m venv "$venv"
  # Retried: a registry hiccup must not fail the whole suite.
  for attempt in 1 2 3; do
    if "$venv/bin/pip" install --quiet --disable-pip-version-check --no-input -r "$reqs"; then
      cp "$reqs" "$venv/installed-requirements.txt"
      break
    fi
    echo "install-test-deps: pip install failed (attempt $attempt)" >&2
    [ "$attempt" -lt 3 ] || exit 1
    sleep 5
  done
  "$venv/bin/schemathesis" --version
fi

if [ -x scripts/install-browser-test-deps.sh ]; then
  ./scripts/install-browser-test-deps.sh
fi
