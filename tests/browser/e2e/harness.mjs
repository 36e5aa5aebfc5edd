// Test support: the real `rotometer` server on a random port with a temporary data directory,
// an admin token, API calls for seeding, recordings to upload, and headless Chromium.
//
// The binary is target/release/rotometer (scripts/test-browser.sh builds it) unless
// ROTOMETER_BIN names another. Chromium is Debian's /usr/bin/chromium (CHROMIUM overrides);
// playwright-core never downloads a browser.

import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');
export const BIN = process.env.ROTOMETER_BIN || path.join(ROOT, 'target/release/rotometer');
export const WEB_DIR = path.join(ROOT, 'web-static');
export const SHARED = path.resolve(ROOT, '../shared/data');
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
export const SCREENSHOTS = path.join(ROOT, 'artifacts/screenshots');

/** How long the server may take to print its address, ms. */
const START_TIMEOUT_MS = 30000;
/** How long a seeded analysis job may take, ms (short recordings take well under a second). */
export const JOB_TIMEOUT_MS = 120000;

/** Chromium flags for a closed network, as root (ENGINEERING-NOTES.md). */
export const CHROMIUM_ARGS = [
  '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];

function need(file, what) {
  if (!fs.existsSync(file)) throw new Error(`${what} not found at ${file} (run scripts/test-browser.sh, which builds and installs what the tests need)`);
}

/** `rotometer token create --data-dir DIR --admin`: the secret is the last line printed. */
export function createAdminToken(dataDir) {
  const out = execFileSync(BIN, ['token', 'create', '--admin', '--data-dir', dataDir, '--label', 'browser-tests'], { encoding: 'utf8' });
  const lines = out.trim().split('\n');
  return lines[lines.length - 1].trim();
}

/** Starts `rotometer serve --bind 127.0.0.1:0`; resolves once it printed "listening on URL". */
export async function startServer() {
  need(BIN, 'the rotometer binary');
  const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rotometer-browser-'));
  const token = createAdminToken(dataDir);
  const child = spawn(BIN, ['serve', '--bind', '127.0.0.1:0', '--data-dir', dataDir, '--web-dir', WEB_DIR, '--workers', '2'], {
    stdio: ['ignore', 'pipe', 'pipe'],
    env: { ...process.env, RUST_LOG: process.env.RUST_LOG || 'warn' },
  });
  let log = '';
  child.stderr.on('data', (d) => { log += d; });
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`server did not start within ${START_TIMEOUT_MS} ms:\n${log}`)), START_TIMEOUT_MS);
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = /listening on (http:\/\/\S+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`server exited with ${code} before listening:\n${log}`));
    });
  });
  return {
    url,
    token,
    dataDir,
    log: () => log,
    async stop() {
      if (child.exitCode === null) {
        child.kill('SIGTERM');
        await new Promise((r) => {
          const t = setTimeout(() => { child.kill('SIGKILL'); r(); }, 10000);
          child.on('exit', () => { clearTimeout(t); r(); });
        });
      }
      fs.rmSync(dataDir, { recursive: true, force: true });
    },
  };
}

/** A small API client for seeding and for reading what the pages must show. */
export function apiClient(base, token) {
  async function call(method, p, { json, body, headers = {} } = {}) {
    const h = { Authorization: `Bearer ${token}`, ...headers };
    let payload = body;
    if (json !== undefined) {
      h['Content-Type'] = 'application/json';
      payload = JSON.stringify(json);
    }
    const res = await fetch(base + p, { method, headers: h, body: payload });
    const text = await res.text();
    if (!res.ok) throw new Error(`${method} ${p}: HTTP ${res.status} ${text}`);
    return { status: res.status, body: text ? JSON.parse(text) : null };
  }
  return {
    get: async (p) => (await call('GET', p)).body,
    post: async (p, json) => (await call('POST', p, { json })).body,
    /** PUT raw file bytes as a recording of participant `pid`. */
    async upload(study, pid, file, query = {}) {
      const q = new URLSearchParams({ file_name: path.basename(file), ...query });
      return call('PUT', `/api/v1/studies/${study}/participants/${pid}/recordings?${q}`, {
        body: fs.readFileSync(file), headers: { 'Content-Type': 'application/octet-stream' },
      });
    },
    /** Polls a job until it is no longer queued/running. */
    async waitJob(id, timeoutMs = JOB_TIMEOUT_MS) {
      const t0 = Date.now();
      for (;;) {
        const j = (await call('GET', `/api/v1/jobs/${id}`)).body;
        if (j.state !== 'queued' && j.state !== 'running') return j;
        if (Date.now() - t0 > timeoutMs) throw new Error(`job ${id} still ${j.state} after ${timeoutMs} ms`);
        await new Promise((r) => setTimeout(r, 200));
      }
    },
  };
}

/**
 * A short walk whose turns lean LEFT (positive angle = left = counter-clockwise): L90, R90, L180,
 * R90, L90, R90, L360 (on the spot), R180, L180, each followed by 8 s of walking. Turns alternate
 * in direction, so each is counted on its own.
 */
export const LEFTY_SCENARIO = {
  name: 'lefty',
  seed: 1,
  path: [
    { kind: 'pause', duration_s: 10 }, { kind: 'walk', duration_s: 12 },
    ...[90, -90, 180, -90, 90, -90, 360, -180, 180].flatMap((a) => [
      { kind: 'turn', angle_deg: a, on_spot: Math.abs(a) === 360 }, { kind: 'walk', duration_s: 8 }]),
    { kind: 'pause', duration_s: 5 },
  ],
};

/** The same walk mirrored: every turn the other way, so it leans RIGHT. */
export const RIGHTY_SCENARIO = {
  ...LEFTY_SCENARIO,
  name: 'righty',
  path: LEFTY_SCENARIO.path.map((p) => (p.kind === 'turn' ? { ...p, angle_deg: -p.angle_deg } : p)),
};

/**
 * The simulator's true counts {level: [left, right]} of each kind of recording (what
 * `rotometer simulate --truth` reports; the same for every seed). Hard-coded so that the tests
 * do not compare the pages with numbers the pages' own code computed: left and right swapped
 * anywhere in the dashboard fails them.
 */
export const TRUE_COUNTS = {
  lefty: { 90: [10, 5], 180: [4, 1], 270: [1, 0], 360: [1, 0] },
  righty: { 90: [5, 10], 180: [1, 4], 270: [0, 1], 360: [0, 1] },
  walk: { 90: [10, 10], 180: [4, 4], 270: [2, 2], 360: [1, 1] },
};

/**
 * One simulated recording per entry of `kinds` ('lefty', 'righty' or 'walk' = the preset), the
 * i-th with seed i + 1, so the bytes differ (the server stores identical bytes once per study).
 * Each comes with the simulator's truth (`--truth`). Returns [{file, kind, truth}] with
 * absolute paths.
 */
export function recordingFiles(dir, kinds) {
  fs.mkdirSync(dir, { recursive: true });
  return kinds.map((kind, i) => {
    const seed = String(i + 1);
    const file = path.join(dir, `${kind}-seed${seed}.csv`);
    const truthFile = path.join(dir, `${kind}-seed${seed}.truth.json`);
    const source = kind === 'walk' ? ['--preset', 'walk'] : ['--scenario', scenarioFile(dir, kind)];
    execFileSync(BIN, ['simulate', ...source, '--seed', seed, '--out', file, '--truth', truthFile], { stdio: 'ignore' });
    return { file, kind, truth: JSON.parse(fs.readFileSync(truthFile, 'utf8')) };
  });
}

function scenarioFile(dir, kind) {
  const scenario = { lefty: LEFTY_SCENARIO, righty: RIGHTY_SCENARIO }[kind];
  if (!scenario) throw new Error(`no scenario '${kind}'`);
  const file = path.join(dir, `${kind}.scenario.json`);
  fs.writeFileSync(file, JSON.stringify(scenario));
  return file;
}

/** Headless Debian Chromium through playwright-core. */
export async function launchBrowser() {
  need(CHROMIUM, 'Chromium');
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS });
}

/** Saves a full-page screenshot to artifacts/screenshots/NAME.png. */
export async function screenshot(page, name) {
  fs.mkdirSync(SCREENSHOTS, { recursive: true });
  await page.screenshot({ path: path.join(SCREENSHOTS, `${name}.png`), fullPage: true });
}

/** "#rrggbb" or "rgb(r, g, b)" → [r, g, b] in 0..255. */
export function parseColor(c) {
  const t = c.trim();
  let m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(t);
  if (m) return m.slice(1, 4).map((x) => parseInt(x, 16));
  m = /^rgba?\((\d+),\s*(\d+),\s*(\d+)/.exec(t);
  if (m) return m.slice(1, 4).map(Number);
  throw new Error(`not a colour: ${c}`);
}

/** WCAG 2 contrast ratio of two colours. */
export function contrastRatio(a, b) {
  const lum = (c) => {
    const [r, g, bl] = parseColor(c).map((v) => v / 255).map((v) => (v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4));
    return 0.2126 * r + 0.7152 * g + 0.0722 * bl;
  };
  const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p);
  return (x + 0.05) / (y + 0.05);
}
