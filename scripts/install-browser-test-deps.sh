#!/usr/bin/env bash
# Installs what the dashboard's browser tests need on a fresh machine: Debian's Chromium (only
# when /usr/bin/chromium is missing) and the tests' npm packages (playwright-core, from
# tests/browser/package-lock.json). Nothing downloads a browser of its own: playwright-core
# drives /usr/bin/chromium. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -x /usr/bin/chromium ]; then
  echo "install-browser-test-deps: installing Debian's chromium" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y chromium
fi

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "install-browser-test-deps: Node.js and npm are needed (apt-get install nodejs npm)" >&2
  exit 1
fi

# playwright-core has no browser download step; the variable makes sure of it should a future
# version add one.
# Retried: a registry hiccup (a truncated tarball) must not fail the whole suite.
for attempt in 1 2 3; do
  if (cd tests/browser && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund); then
    exit 0
  fi
  echo "install-browser-test-deps: npm ci failed (attempt $attempt), retrying" >&2
  sleep 5
done
exit 1
