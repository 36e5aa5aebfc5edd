// The dashboard in a real browser: the real server with seeded data, headless Chromium.
// Sign in, upload a recording and see its job finish, open the recording view and find the turn
// counts the API reports, the participant and cohort views with each participant's LI, the
// devices page with a calibration upload; screenshots of every page in artifacts/screenshots/.

import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { BIN, JOB_TIMEOUT_MS, SHARED, SCREENSHOTS, TRUE_COUNTS, apiClient, contrastRatio, launchBrowser, recordingFiles, screenshot, startServer } from './harness.mjs';
// Only for p-values, which do not depend on which side is left: every count, LI and direction
// below is checked against hard-coded expectations (TRUE_COUNTS, EXPECTED_LI).
import { fmtLI, fmtP } from '../../../web-static/js/format.js';

const LEVELS = ['90', '180', '270', '360'];
/** Laptop and tablet viewports, CSS px. */
const LAPTOP = { width: 1366, height: 900 };
const TABLET = { width: 820, height: 1180 };
/** Time a page gets to show what the test looks for, ms. */
const UI_TIMEOUT_MS = 30000;
/**
 * What the pages must print as LI = (R − L)/(R + L) for each kind of recording, per level,
 * written out by hand from TRUE_COUNTS (lefty 90°: L 10, R 5 → (5 − 10)/15 = −0.33).
 */
const EXPECTED_LI = {
  lefty: { 90: '-0.33', 180: '-0.60', 270: '-1.00', 360: '-1.00' },
  righty: { 90: '+0.33', 180: '+0.60', 270: '+1.00', 360: '+1.00' },
  walk: { 90: '0.00', 180: '0.00', 270: '0.00', 360: '0.00' },
};
/** Which kind of recording each participant has (P05's is uploaded through the page). */
const KINDS = ['lefty', 'righty', 'walk', 'lefty', 'righty'];

describe('dashboard', () => {
  let server;
  let api;
  let browser;
  let context;
  let page;
  let tmp;
  const seed = {};
  const pageErrors = [];
  const failedRequests = [];

  before(async () => {
    tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'rotometer-browser-files-'));
    server = await startServer();
    api = apiClient(server.url, server.token);

    // Study, two cohorts, five participants (the fifth gets its recording through the UI),
    // one device.
    seed.study = await api.post('/api/v1/studies', { name: 'Rotation bias pilot', description: 'browser test study' });
    const s = seed.study.id;
    seed.cohortA = await api.post(`/api/v1/studies/${s}/cohorts`, { name: 'Parkinson, left-dominant' });
    seed.cohortB = await api.post(`/api/v1/studies/${s}/cohorts`, { name: 'controls' });
    seed.participants = [];
    for (const [code, cohort] of [['P01', seed.cohortA], ['P02', seed.cohortA], ['P03', seed.cohortB], ['P04', seed.cohortB], ['P05', seed.cohortA]]) {
      seed.participants.push(await api.post(`/api/v1/studies/${s}/participants`, { code, cohort_id: cohort.id, handedness: 'right' }));
    }
    seed.device = await api.post(`/api/v1/studies/${s}/devices`, { serial: 'BELT-001', model: 'test logger', mounting: 'auto' });

    // Five distinct recordings, lopsided on purpose (P01 and P04 turn mostly left, P02 and P05
    // mostly right, P03 as often each way): four seeded through the API, one uploaded through
    // the page. The hard-coded expectations must be the simulator's truth, and the server's
    // analysis must find exactly that; otherwise the page checks below would test nothing.
    const recs = recordingFiles(path.join(tmp, 'rec'), KINDS);
    seed.files = recs.map((r) => r.file);
    for (const r of recs) {
      for (const level of LEVELS) {
        const t = r.truth.counts[level];
        assert.deepEqual([t.left, t.right], TRUE_COUNTS[r.kind][level], `truth of ${path.basename(r.file)} at ${level}°`);
      }
    }
    seed.recordings = [];
    for (let i = 0; i < 4; i++) {
      const res = await api.upload(s, seed.participants[i].id, seed.files[i], { device: seed.device.id });
      assert.equal(res.status, 201, `seed upload ${seed.files[i]}`);
      seed.recordings.push(res.body.recording);
      const job = await api.waitJob(res.body.job.id);
      assert.equal(job.state, 'succeeded', `seed job of ${seed.files[i]}: ${job.error}`);
      for (const level of LEVELS) {
        const c = job.result.counts[level];
        assert.deepEqual([c.left, c.right], TRUE_COUNTS[KINDS[i]][level], `server's counts of ${path.basename(seed.files[i])} at ${level}° (the analysis, not the page)`);
      }
    }

    browser = await launchBrowser();
    context = await browser.newContext({ viewport: LAPTOP, acceptDownloads: true });
    page = await context.newPage();
    page.setDefaultTimeout(UI_TIMEOUT_MS);
    page.on('pageerror', (e) => pageErrors.push(`pageerror: ${e.message}`));
    page.on('console', (m) => {
      // Failed requests are checked below from the responses themselves.
      if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) pageErrors.push(`console: ${m.text()}`);
    });
    page.on('response', (r) => {
      if (r.status() >= 400) failedRequests.push(`${r.status()} ${r.request().method()} ${new URL(r.url()).pathname}`);
    });
  });

  after(async () => {
    await browser?.close();
    await server?.stop();
    if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
  });

  /** Where a dot of the cohort plot is drawn: 'left' or 'right' of the LI = 0 line. */
  async function sideOfZero(dot) {
    const mid = async (loc) => { const b = await loc.boundingBox(); return b.x + b.width / 2; };
    const x = await mid(dot.locator('circle, rect').first());
    const zero = await mid(page.locator('#cohort-dots line.zero'));
    return x < zero ? 'left' : 'right';
  }

  test('a bad token is refused with a clear message; the right one signs in', async () => {
    await page.goto(server.url + '/');
    await page.waitForSelector('#token');
    await page.fill('#token', 'rtm_not-a-real-token');
    await page.click('#signin-submit');
    const msg = page.locator('#signin-message .notice-error');
    await msg.waitFor();
    assert.match(await msg.innerText(), /not accepted/);
    assert.equal(await page.evaluate(() => sessionStorage.getItem('rotometer.token')), null);
    await screenshot(page, '01-signin-bad-token');

    await page.fill('#token', server.token);
    await page.click('#signin-submit');
    // One study: straight to its overview.
    await page.waitForSelector('[data-page="overview"] h1');
    assert.equal(await page.locator('h1').innerText(), 'Rotation bias pilot');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('rotometer.token')), server.token);
  });

  test('the overview shows cohorts with participant counts, recordings, walking hours, jobs and warnings', async () => {
    const rows = page.locator('#cohorts-table tbody tr');
    assert.equal(await rows.count(), 2);
    const a = await rows.filter({ hasText: 'Parkinson, left-dominant' }).locator('td').allInnerTexts();
    const b = await rows.filter({ hasText: 'controls' }).locator('td').allInnerTexts();
    assert.equal(a[1], '3', 'participants of cohort A');
    assert.equal(a[2], '2', 'recordings of cohort A');
    assert.equal(b[1], '2');
    assert.equal(b[2], '2');
    assert.equal(await page.locator('[data-card="recordings"] .num').innerText(), '4');
    // Walking hours equal the sum of the results' walking time.
    let walking = 0;
    for (const r of seed.recordings) walking += (await api.get(`/api/v1/recordings/${r.id}/results`))[0].walking_s;
    assert.equal(await page.locator('[data-card="walking hours"] .num').innerText(), (walking / 3600).toFixed(2));
    await page.locator('#jobs-panel').getByText('No job is queued or running.').waitFor();
    // The device has no calibration profile: every recording was analysed uncalibrated.
    const missing = page.locator('.quality-group[data-kind="calibration_missing"] li');
    assert.equal(await missing.count(), 4);
    assert.equal(await page.locator('.quality-group[data-kind="device_uncalibrated"] li').count(), 1);
    await page.locator('#warning-scan').getByText(/checked in 4 of 4/).waitFor();
    await screenshot(page, '02-overview');
  });

  test('upload: per-file progress, the job runs to its result, a duplicate and a bad file are shown as such', async () => {
    await page.click('#nav >> text=Upload');
    await page.waitForSelector('#upload-participant');
    const p5 = seed.participants[4];
    await page.selectOption('#upload-participant', p5.id);
    await page.selectOption('#upload-device', seed.device.id);
    // A new file, the bytes already seeded for P01, and a file the server must reject.
    const fresh = seed.files[4];
    const bad = path.join(tmp, 'broken.csv');
    fs.writeFileSync(bad, 't_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0.00,1,0,0,0,0,0\n0.01,not-a-number,0,0,0,0,0\n');
    await page.setInputFiles('#upload-files', [fresh, seed.files[0], bad]);
    const freshRow = page.locator(`#upload-list tr[data-file="${path.basename(fresh)}"]`);
    const dupRow = page.locator(`#upload-list tr[data-file="${path.basename(seed.files[0])}"]`);
    const badRow = page.locator('#upload-list tr[data-file="broken.csv"]');
    // data-state is set when the job has finished, whichever way.
    await page.waitForSelector(`#upload-list tr[data-file="${path.basename(fresh)}"][data-state]`, { timeout: JOB_TIMEOUT_MS });
    assert.equal(await freshRow.getAttribute('data-state'), 'succeeded');
    // The upload bar is set to 100 % on success anyway; that the browser's progress events
    // reported the whole file is what shows the bar followed the bytes.
    assert.equal(await freshRow.getAttribute('data-uploaded-bytes'), String(fs.statSync(fresh).size), 'progress events reported every byte');
    assert.equal(await freshRow.locator('[role="progressbar"]').nth(1).getAttribute('aria-valuenow'), '100', 'job bar full');
    // P05's walk leans right: 90° L 5 / R 10.
    assert.match(await freshRow.locator('.status').innerText(), /90°: L 5 \/ R 10 \(LI \+0\.33\)/);
    await dupRow.locator('.badge', { hasText: 'duplicate' }).waitFor();
    // P01's bytes for P05: refused (409), naming P01 and the recording that has them.
    assert.match(await dupRow.innerText(), new RegExp(`already uploaded for participant 'P01' .*as recording ${seed.recordings[0].id}`));
    // The rejection names the file, the line and the field.
    await badRow.locator('.badge', { hasText: 'rejected' }).waitFor();
    assert.match(await badRow.innerText(), /broken\.csv.*line 3.*acc_x_g/s);
    seed.uploaded = await freshRow.getAttribute('data-recording');
    assert.ok(seed.uploaded, 'the new recording id is on the row');
    // The job really succeeded on the server, for P05.
    const rec = await api.get(`/api/v1/recordings/${seed.uploaded}`);
    assert.equal(rec.participant_id, p5.id);
    const jobs = await api.get(`/api/v1/recordings/${seed.uploaded}/jobs`);
    assert.equal(jobs[0].state, 'succeeded');
    await screenshot(page, '03-upload');
  });

  /**
   * The recording page's counts, LI, lean and turn events against the hard-coded truth of its
   * kind; the turn events against the API's list too. Returns the API's result document.
   */
  async function checkRecordingPage(recId, kind) {
    await page.waitForSelector('[data-page="recording"][data-chart-ready="true"]');
    const doc = await api.get(`/api/v1/recordings/${recId}/result`);
    let left = 0;
    let right = 0;
    for (const level of LEVELS) {
      const [l, r] = TRUE_COUNTS[kind][level];
      const row = page.locator(`#counts-table tr[data-level="${level}"]`);
      assert.equal(await row.locator('.count-left').innerText(), String(l), `${kind}: left at ${level}°`);
      assert.equal(await row.locator('.count-right').innerText(), String(r), `${kind}: right at ${level}°`);
      assert.equal(await row.locator('.li').innerText(), EXPECTED_LI[kind][level], `${kind}: LI at ${level}°`);
      left += l;
      right += r;
    }
    const lean = { lefty: 'more left', righty: 'more right', walk: 'balanced' }[kind];
    assert.equal((await page.locator('#counts-table tr[data-level="90"] td').allInnerTexts())[4], lean);
    // One event row per turn, in the API's order; the direction label, its colour class and the
    // sign of the angle (+ = left) agree with the API's direction and with the truth's totals.
    assert.equal(doc.turns.length, left + right);
    // The chart's text alternative says the same.
    assert.match(await page.locator('#heading-chart').getAttribute('aria-label'), new RegExp(`${left + right} turn events, ${left} left and ${right} right`));
    assert.match(await page.locator('#events').innerText(), new RegExp(`${left + right} turn events`));
    const events = await page.locator('#events-table tbody tr').evaluateAll((trs) => trs.map((tr) => {
      const td = tr.querySelectorAll('td');
      return { label: td[1].textContent, cls: td[1].querySelector('span').className, angle: parseFloat(td[4].textContent) };
    }));
    assert.equal(events.length, doc.turns.length);
    events.forEach((e, i) => {
      const dir = doc.turns[i].direction;
      assert.equal(e.label, dir === 'left' ? '◀ left' : 'right ▶', `event ${i} label`);
      assert.equal(e.cls, dir === 'left' ? 'c-left' : 'c-right', `event ${i} colour`);
      assert.ok(dir === 'left' ? e.angle > 0 : e.angle < 0, `event ${i}: ${dir} with angle ${e.angle}`);
    });
    assert.equal(events.filter((e) => e.label === '◀ left').length, left, 'left events');
    assert.equal(events.filter((e) => e.label === 'right ▶').length, right, 'right events');
    // The whole turns: one row per turn of the API's turn list, the angle's sign its direction.
    const whole = await page.locator('#turn-list-table tbody tr').evaluateAll((trs) => trs.map((tr) => {
      const td = tr.querySelectorAll('td');
      return { label: td[2].textContent, angle: parseFloat(td[3].textContent) };
    }));
    assert.equal(whole.length, doc.turn_list.length, 'one row per whole turn');
    assert.ok(kind === 'walk' || doc.turn_list.length > 0, `${kind}: a walk with turns has whole turns`);
    whole.forEach((t, i) => {
      assert.equal(t.label, doc.turn_list[i].direction === 'left' ? '◀ left' : 'right ▶', `turn ${i} label`);
      assert.ok(Math.abs(t.angle) >= 45 && (t.label === '◀ left') === (t.angle > 0), `turn ${i}: ${t.label} ${t.angle}`);
    });
    return doc;
  }

  test('the recording view shows the turn counts the API reports, with the chart', async () => {
    await page.locator(`#upload-list tr[data-recording="${seed.uploaded}"] a`, { hasText: 'open recording' }).click();
    const doc = await checkRecordingPage(seed.uploaded, 'righty');
    assert.match(await page.locator('#method').innerText(), new RegExp(doc.method.name.toUpperCase()));
    assert.match(await page.locator('#calibration-used').innerText(), /uncalibrated/);
    // The chart canvas is drawn and zooming narrows the range.
    const canvas = page.locator('#heading-chart canvas');
    assert.ok((await canvas.boundingBox()).width > 600);
    const before = await page.locator('#decimation-note').innerText();
    await page.click('button:has-text("Zoom in")');
    await page.waitForFunction((b) => document.querySelector('#decimation-note').textContent !== b, before);
    await screenshot(page, '04-recording');
  });

  test('a recording that leans left shows more left turns, a negative LI and left events', async () => {
    await page.goto(`${server.url}/#/s/${seed.study.id}/r/${seed.recordings[0].id}`);
    await checkRecordingPage(seed.recordings[0].id, 'lefty');
  });

  test('panning the heading chart at an edge shifts the window and keeps its width', async () => {
    // Still on P01's recording. The note under the chart says which range is shown.
    const shown = async () => {
      const m = /Showing (\d+):(\d\d):(\d\d)–(\d+):(\d\d):(\d\d)/.exec(await page.locator('#decimation-note').innerText());
      return [Number(m[1]) * 3600 + Number(m[2]) * 60 + Number(m[3]), Number(m[4]) * 3600 + Number(m[5]) * 60 + Number(m[6])];
    };
    // The note is rewritten in the animation frame after a zoom.
    const step = async (button) => {
      await page.click(`button[aria-label="${button}"]`);
      await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res))));
    };
    const [, end] = await shown();
    await step('Zoom in');
    for (let i = 0; i < 3; i++) await step('Earlier');
    const [a, b] = await shown();
    assert.equal(a, 0, 'at the start');
    assert.ok(Math.abs(b - end / 2) <= 1, `half the recording still shown after panning past the start: ${a}–${b} of ${end} s`);
    for (let i = 0; i < 4; i++) await step('Later');
    const [c, d] = await shown();
    assert.equal(d, end, 'at the end');
    assert.ok(Math.abs(d - c - end / 2) <= 1, `half the recording still shown after panning past the end: ${c}–${d}`);
    // The module itself: a range past either end keeps its width.
    const r = await page.evaluate(async () => {
      const { headingChart } = await import('/js/charts/heading.js');
      const box = document.createElement('div');
      box.style.width = '800px';
      document.body.appendChild(box);
      const frame = () => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
      const deg = Float64Array.from({ length: 501 }, (_, i) => Math.sin(i / 20) * 90);
      const chart = headingChart(box, { heading: { t0_s: 0, rate_hz: 5, deg }, turns: [], segments: [], levels: new Set([90]) });
      await frame();
      const out = [];
      for (const [lo, hi] of [[-10, 10], [90, 110], [20, 40], [-50, 500]]) {
        chart.zoom(lo, hi);
        await frame();
        out.push(chart.range());
      }
      chart.destroy();
      box.remove();
      return out;
    });
    assert.deepEqual(r, [[0, 20], [80, 100], [20, 40], [0, 100]]);
  });

  test('left and right have one colour each, the same on every page, with 4.5:1 contrast', async () => {
    const colours = async () => page.evaluate(() => {
      const cs = getComputedStyle(document.documentElement);
      const left = document.querySelector('.c-left');
      const right = document.querySelector('.c-right');
      return {
        left: cs.getPropertyValue('--left').trim(),
        right: cs.getPropertyValue('--right').trim(),
        leftText: left && getComputedStyle(left).color,
        rightText: right && getComputedStyle(right).color,
      };
    });
    const onRecording = await colours();
    assert.ok(contrastRatio(onRecording.left, '#ffffff') >= 4.5, `left ${onRecording.left}`);
    assert.ok(contrastRatio(onRecording.right, '#ffffff') >= 4.5, `right ${onRecording.right}`);
    assert.notEqual(onRecording.left, onRecording.right);
    assert.equal(contrastRatio(onRecording.leftText, onRecording.left), 1);
    assert.equal(contrastRatio(onRecording.rightText, onRecording.right), 1);
    await page.goto(`${server.url}/#/s/${seed.study.id}/c/${seed.cohortA.id}`);
    await page.waitForSelector('#cohort-dots');
    const onCohort = await colours();
    assert.deepEqual(onCohort, onRecording);
  });

  test('the participant view pools counts with binomial p, lists recordings and LI per day', async () => {
    const p1 = seed.participants[0];
    await page.goto(`${server.url}/#/s/${seed.study.id}/p/${p1.id}`);
    await page.waitForSelector('#pooled-table');
    const sum = await api.get(`/api/v1/studies/${seed.study.id}/participants/${p1.id}/summary`);
    const rows = page.locator('#pooled-table tbody tr');
    assert.equal(await rows.count(), sum.levels.length);
    // P01 has one recording that leans left.
    for (let i = 0; i < sum.levels.length; i++) {
      const l = sum.levels[i];
      const [left, right] = TRUE_COUNTS.lefty[l.level_deg];
      assert.deepEqual([l.left, l.right], [left, right], `API's pooled counts at ${l.level_deg}°`);
      const row = rows.nth(i);
      assert.equal(await row.locator('.count-left').innerText(), String(left), `pooled left at ${l.level_deg}°`);
      assert.equal(await row.locator('.count-right').innerText(), String(right), `pooled right at ${l.level_deg}°`);
      assert.equal(await row.locator('.li').innerText(), EXPECTED_LI.lefty[l.level_deg], `pooled LI at ${l.level_deg}°`);
      assert.equal(await row.locator('.binomial-p').innerText(), fmtP(l.binomial_p));
      // The clustered uncertainty from the server's answer.
      const u = sum.uncertainty.levels.find((x) => x.level_deg === l.level_deg);
      const ci = u.li_ci_bootstrap;
      assert.equal(await row.locator('.li-ci').innerText(), ci ? `[${fmtLI(ci.lower)}, ${fmtLI(ci.upper)}]` : '—');
      assert.equal(await row.locator('.quasi-p').innerText(), fmtP(u.p_value));
    }
    // Per recording: Recording, Start, Walking, then L, R, LI for each level.
    const recRows = page.locator('#recordings-table tbody tr');
    assert.equal(await recRows.count(), 1);
    const cells = await recRows.first().locator('td').allInnerTexts();
    LEVELS.forEach((level, k) => {
      const [left, right] = TRUE_COUNTS.lefty[level];
      assert.deepEqual(cells.slice(3 + 3 * k, 6 + 3 * k), [String(left), String(right), EXPECTED_LI.lefty[level]], `recording row at ${level}°`);
    });
    // LI per day (90°): one dot, drawn below the zero line (down = more left turns).
    const dot = page.locator('#li-per-day .dot');
    assert.equal(await dot.count(), 1);
    assert.ok(Number(await dot.getAttribute('data-li')) < 0, 'LI per day < 0');
    const y = async (loc) => { const b = await loc.boundingBox(); return b.y + b.height / 2; };
    assert.ok(await y(dot.locator('circle')) > await y(page.locator('#li-per-day line.zero')), 'the day dot is below 0');
    await screenshot(page, '05-participant');
  });

  test('the cohort view shows each participant’s LI, mean with CI and the Wilcoxon result', async () => {
    await page.goto(`${server.url}/#/s/${seed.study.id}/c/${seed.cohortA.id}`);
    await page.waitForSelector('#cohort-participants');
    const sum = await api.get(`/api/v1/studies/${seed.study.id}/cohorts/${seed.cohortA.id}/summary`);
    // P01, P02 (seeded) and P05 (uploaded above) have analysed recordings.
    assert.deepEqual(sum.participant_summaries.map((p) => p.code).sort(), ['P01', 'P02', 'P05']);
    // Each participant's LI in the table and as a dot: the value the API reports, and on the
    // side of 0 its kind of walk leans to (left of the zero line = more left turns).
    const kindOf = { P01: 'lefty', P02: 'righty', P05: 'righty' };
    for (const p of sum.participant_summaries) {
      const kind = kindOf[p.code];
      const row = page.locator(`#cohort-participants tr[data-code="${p.code}"]`);
      for (const l of p.levels) {
        const level = l.level_deg;
        assert.equal(await row.locator(`.li[data-level="${level}"]`).innerText(), EXPECTED_LI[kind][level], `${p.code} LI at ${level}°`);
        const dot = page.locator(`#cohort-dots .dot[data-code="${p.code}"][data-level="${level}"]`);
        assert.equal(await dot.count(), 1, `${p.code}'s dot at ${level}°`);
        assert.equal(Number(await dot.getAttribute('data-li')), l.laterality_index, `${p.code}'s dot's LI at ${level}°`);
        assert.equal(Math.sign(l.laterality_index), kind === 'lefty' ? -1 : 1, `sign of ${p.code}'s LI at ${level}° (API)`);
        assert.equal(await sideOfZero(dot), kind === 'lefty' ? 'left' : 'right', `${p.code}'s dot at ${level}°`);
      }
    }
    const level90 = sum.levels.find((l) => l.level_deg === 90);
    const withLi = sum.participant_summaries.filter((p) => p.levels.find((l) => l.level_deg === 90)?.laterality_index !== null).length;
    assert.equal(level90.n, withLi);
    const statsRow = page.locator('#cohort-stats tbody tr').first();
    if (level90.wilcoxon) assert.match(await statsRow.locator('.wilcoxon').innerText(), new RegExp(`p = ${fmtP(level90.wilcoxon.p_value).replace(/[.<]/g, '\\$&')}`));
    // Escape every regex metacharacter of the formatted value (a sign, the decimal point).
    // Mean of −1/3, +1/3, +1/3.
    assert.match(await statsRow.locator('.mean-li').innerText(), /^\+0\.11 \[/);
    // The reliability table: one row per level, the random-effects LI of the server's answer.
    const relRows = page.locator('#cohort-reliability tbody tr');
    assert.equal(await relRows.count(), sum.reliability.levels.length);
    const re90 = sum.reliability.levels.find((l) => l.level_deg === 90).random_effects;
    assert.match(await relRows.first().locator('.re-li').innerText(), re90 ? new RegExp(`^${fmtLI(re90.laterality_index).replace(/[.+]/g, '\\$&')} \\[`) : /^—$/);
    await screenshot(page, '06-cohort');

    // The export buttons download CSV.
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#export-summary')]);
    const text = fs.readFileSync(await dl.path(), 'utf8');
    assert.match(text.split('\n')[0], /^participant_code,cohort,recordings,walking_hours,level_deg,left,right,laterality_index/);
    const [dl2] = await Promise.all([page.waitForEvent('download'), page.click('#export-cohort')]);
    const cohortCsv = fs.readFileSync(await dl2.path(), 'utf8').trim().split('\r\n');
    assert.equal(cohortCsv.length, 1 + sum.participant_summaries.length);
  });

  test('two cohorts are compared with the rank-sum test', async () => {
    await page.selectOption('#compare-with', seed.cohortB.id);
    await page.waitForSelector('#compare-table');
    const cmp = await api.get(`/api/v1/studies/${seed.study.id}/compare?a=${seed.cohortA.id}&b=${seed.cohortB.id}`);
    const rows = page.locator('#compare-table tbody tr');
    assert.equal(await rows.count(), cmp.levels.length);
    for (let i = 0; i < cmp.levels.length; i++) {
      const l = cmp.levels[i];
      const text = await rows.nth(i).innerText();
      if (l.mann_whitney) assert.ok(text.includes(`p = ${fmtP(l.mann_whitney.p_value)}`), `${text} has p of ${l.level_deg}°`);
    }
    // Both cohorts' participants are dots: A as circles, B as squares; P04 (cohort B) leans left.
    assert.ok(await page.locator('#cohort-dots .dot circle').count() >= 1);
    const p04 = page.locator('#cohort-dots .dot[data-code="P04"][data-level="90"]');
    assert.equal(await p04.locator('rect').count(), 1);
    assert.equal(await sideOfZero(p04), 'left');
    assert.equal(await sideOfZero(page.locator('#cohort-dots .dot[data-code="P02"][data-level="90"]')), 'right');
    await screenshot(page, '07-cohort-compare');
  });

  test('devices and calibrations: a profile JSON upload adds a version with its quality report', async () => {
    await page.click('#nav >> text=Devices & calibrations');
    await page.waitForSelector('#devices-table');
    await page.locator('#device-detail .notice-warn').waitFor();
    const profile = {
      schema_version: 1,
      device_id: 'BELT-001',
      calibrated_at: '2026-01-01T00:00:00Z',
      accelerometer: { k: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], b: [0, 0, 0] },
      gyroscope: { k: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], b: [0.45, 0, 0] },
      quality: { verdict: { passed: true, magnetometer_passed: false, reasons: [{ code: 'mag_no_coverage', sensor: 'magnetometer', fatal: false, message: 'magnetometer not calibrated in this test profile' }] } },
    };
    const file = path.join(tmp, 'profile.json');
    fs.writeFileSync(file, JSON.stringify(profile));
    await page.setInputFiles('#calibration-file', file);
    await page.click('#calibration-submit');
    await page.locator('#calibration-message .notice-ok').waitFor();
    await page.waitForSelector('#profiles-table');
    assert.equal(await page.locator('#profiles-table tbody tr').count(), 1);
    assert.match(await page.locator('#profiles-table tbody tr').innerText(), /v1/);
    await page.locator('#quality-summary').getByText('magnetometer not calibrated in this test profile').waitFor();
    const list = await api.get(`/api/v1/devices/${seed.device.id}/calibrations`);
    assert.equal(list.items.length, 1);
    await screenshot(page, '08-devices');
  });

  test('tablet width: no page scrolls sideways', async () => {
    await page.setViewportSize(TABLET);
    for (const [name, hash, ready] of [
      ['overview', `#/s/${seed.study.id}`, '#cohorts-table'],
      ['recording', `#/s/${seed.study.id}/r/${seed.uploaded}`, '[data-chart-ready="true"]'],
      ['cohort', `#/s/${seed.study.id}/c/${seed.cohortA.id}`, '#cohort-dots'],
    ]) {
      await page.goto(`${server.url}/${hash}`);
      await page.waitForSelector(ready);
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
      assert.ok(overflow <= 0, `${name} overflows by ${overflow} px at ${TABLET.width} px`);
      await screenshot(page, `09-tablet-${name}`);
    }
    await page.setViewportSize(LAPTOP);
  });

  test('a 24-hour heading series is decimated to the plot width and re-decimated on zoom', async (t) => {
    // The chart module on its own, with a synthetic day at the server's 5 Hz (432 000 points)
    // and 3 000 turns: what is drawn must stay bounded by the pixel width whatever the length.
    await page.goto(`${server.url}/#/studies`);
    await page.waitForSelector('#studies-table');
    const r = await page.evaluate(async () => {
      const { headingChart } = await import('/js/charts/heading.js');
      const rate = 5;
      const n = 24 * 3600 * rate;
      const deg = new Float64Array(n);
      let h = 0;
      for (let i = 0; i < n; i++) {
        h += Math.sin(i / 700) * 0.4 + (i % 9000 === 0 ? 180 : 0);
        deg[i] = h;
      }
      const turns = Array.from({ length: 3000 }, (_, k) => {
        const end = (k + 1) * 28.7;
        return { level_deg: [90, 180, 270, 360][k % 4], direction: k % 3 ? 'right' : 'left', start_s: end - 4, end_s: end, angle_deg: 0 };
      });
      const box = document.createElement('div');
      box.style.width = '1200px';
      document.body.appendChild(box);
      const frame = () => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
      const t0 = performance.now();
      const chart = headingChart(box, { heading: { t0_s: 0, rate_hz: rate, deg }, turns, segments: [{ start_s: 0, end_s: 43200 }], levels: new Set([90, 180, 270, 360]) });
      await frame();
      const firstMs = performance.now() - t0;
      const whole = { points: chart.drawnPoints(), range: chart.range(), width: chart.uplot.bbox.width / devicePixelRatio };
      const t1 = performance.now();
      chart.zoom(3600, 7200);
      await frame();
      const zoomMs = performance.now() - t1;
      const zoomed = { points: chart.drawnPoints(), range: chart.range() };
      chart.zoom(3600, 3660);
      await frame();
      const minute = { points: chart.drawnPoints(), range: chart.range() };
      chart.reset();
      await frame();
      box.id = 'long-chart';
      window.longChart = chart;
      return { n, whole, zoomed, minute, firstMs, zoomMs };
    });
    const maxPoints = 2 * Math.ceil(r.whole.width) + 4;
    assert.deepEqual(r.whole.range, [0, (r.n - 1) / 5]);
    assert.ok(r.whole.points <= maxPoints && r.whole.points > 500, `whole day: ${r.whole.points} points for ${r.whole.width} px`);
    assert.deepEqual(r.zoomed.range, [3600, 7200]);
    assert.ok(r.zoomed.points <= maxPoints && r.zoomed.points > 500, `2 h: ${r.zoomed.points} points`);
    // One minute at 5 Hz is 300 samples: every one is drawn (plus the neighbours at the edges).
    assert.ok(r.minute.points >= 300 && r.minute.points <= 304, `1 min: ${r.minute.points} points`);
    await page.locator('#long-chart').screenshot({ path: path.join(SCREENSHOTS, '10-heading-24h.png') });
    await page.evaluate(() => {
      window.longChart.destroy();
      document.getElementById('long-chart').remove();
    });
    t.diagnostic(`24-h series (${r.n} points): first draw ${r.firstMs.toFixed(0)} ms, zoom to 1 h ${r.zoomMs.toFixed(0)} ms in headless Chromium (not asserted)`);
  });

  test('upload: a gzip-compressed CSV and an Axivity CWA file are read and analysed', async () => {
    // A participant of its own (no cohort), so the cohort and participant views above keep
    // their numbers.
    const p6 = await api.post(`/api/v1/studies/${seed.study.id}/participants`, { code: 'P06', handedness: 'left' });
    const gz = path.join(tmp, 'walk-seed6.csv.gz');
    const plain = path.join(tmp, 'walk-seed6.csv');
    execFileSync(BIN, ['simulate', '--preset', 'walk', '--seed', '6', '--out', plain], { stdio: 'ignore' });
    fs.writeFileSync(gz, zlib.gzipSync(fs.readFileSync(plain)));
    // A real AX6 recording from the shared data, read in place.
    const cwa = path.join(SHARED, 'axivity', 'HA_001_Test11_Trial1.ax6.cwa');
    assert.ok(fs.existsSync(cwa), `shared recording ${cwa}`);
    await page.goto(`${server.url}/#/s/${seed.study.id}/upload`);
    await page.waitForSelector(`#upload-participant option[value="${p6.id}"]`, { state: 'attached' });
    await page.selectOption('#upload-participant', p6.id);
    await page.selectOption('#upload-device', seed.device.id);
    await page.setInputFiles('#upload-files', [gz, cwa]);
    for (const f of [gz, cwa]) {
      const sel = `#upload-list tr[data-file="${path.basename(f)}"]`;
      await page.waitForSelector(`${sel}[data-state]`, { timeout: JOB_TIMEOUT_MS });
      assert.equal(await page.locator(sel).getAttribute('data-state'), 'succeeded', `${path.basename(f)}: ${await page.locator(sel).innerText()}`);
    }
    // The server stored both with their formats, and the CWA's samples are the AX6's.
    const recs = await api.get(`/api/v1/studies/${seed.study.id}/recordings?participant=${p6.id}`);
    const items = recs.items || recs;
    assert.equal(items.length, 2);
    const byName = Object.fromEntries(items.map((r) => [r.file_name, r]));
    assert.match(JSON.stringify(byName['walk-seed6.csv.gz']), /gzip|gz/);
    assert.match(JSON.stringify(byName['HA_001_Test11_Trial1.ax6.cwa']), /cwa/i);
    // The compressed upload counts exactly what the same bytes uncompressed count offline.
    const offline = JSON.parse(execFileSync(BIN, ['analyze', '--json', plain], { encoding: 'utf8' }));
    const result = await api.get(`/api/v1/recordings/${byName['walk-seed6.csv.gz'].id}/result`);
    for (const level of LEVELS) {
      assert.equal(result.counts[level].left, offline.counts[level].left, `${level}° left`);
      assert.equal(result.counts[level].right, offline.counts[level].right, `${level}° right`);
    }
    await screenshot(page, '03b-upload-gz-cwa');
  });

  test('devices and calibrations: a calibration session upload runs a job that adds a profile version', async () => {
    const session = path.join(tmp, 'session-BELT-001.csv');
    execFileSync(BIN, ['simulate', '--out', path.join(tmp, 'unused.csv'), '--calibration-session-out', session, '--session-device-id', 'BELT-001'], { stdio: 'ignore' });
    await page.goto(`${server.url}/#/s/${seed.study.id}/devices?device=${seed.device.id}`);
    await page.waitForSelector('#calibration-file');
    await page.fill('#calibration-valid-from', '2026-02-01');
    await page.setInputFiles('#calibration-file', session);
    await page.click('#calibration-submit');
    await page.locator('#calibration-message .notice-ok', { hasText: 'Calibration computed' }).waitFor({ timeout: JOB_TIMEOUT_MS });
    await page.waitForSelector('#profiles-table');
    await page.waitForFunction(() => document.querySelectorAll('#profiles-table tbody tr').length === 2);
    assert.match(await page.locator('#profiles-table').innerText(), /v2/);
    const list = await api.get(`/api/v1/devices/${seed.device.id}/calibrations`);
    assert.equal(list.items.length, 2);
    const v2 = list.items.find((p) => p.version === 2);
    assert.equal(v2.source, 'session');
    // The session's blocks on a time line with their verdicts, and nothing to repeat.
    await page.click('#profiles-table >> text=v2');
    await page.locator('#profile-detail h3', { hasText: 'Profile v2' }).waitFor();
    const rows = page.locator('#calibration-timeline tbody tr');
    await rows.first().waitFor();
    const texts = await rows.allInnerTexts();
    assert.ok(texts.length >= 20, `${texts.length} blocks`);
    assert.equal(texts.filter((t) => /\trotation\t/.test(t)).length, 6, texts.join('\n'));
    assert.ok(texts.filter((t) => /\trotation\t/.test(t)).every((t) => /\tok\t/.test(t)), texts.join('\n'));
    assert.equal(await page.locator('#calibration-bar .cal-seg').count(), texts.length);
    assert.match(await page.locator('#calibration-repeat').innerText(), /Nothing to repeat/);
    assert.match(await page.locator('#quality-summary').innerText(), /limit 1\.00 mg/);
    await screenshot(page, '08b-devices-session');
  });

  test('leaving the devices page during a calibration job stops following it and stays away', async () => {
    const session = path.join(tmp, 'session-BELT-001-seed9.csv');
    execFileSync(BIN, ['simulate', '--seed', '9', '--out', path.join(tmp, 'unused9.csv'), '--calibration-session-out', session, '--session-device-id', 'BELT-001'], { stdio: 'ignore' });
    // The job shows as running for as long as the page is on the devices page.
    const jobUrl = /\/api\/v1\/jobs\/[^/?]+$/;
    const fakeRunning = async (route) => {
      const id = new URL(route.request().url()).pathname.split('/').pop();
      await route.fulfill({ json: { id, kind: 'calibrate', state: 'running', progress: 0.5, attempts: 1, max_attempts: 5 } });
    };
    await page.route(jobUrl, fakeRunning);
    await page.goto(`${server.url}/#/s/${seed.study.id}/devices?device=${seed.device.id}`);
    await page.waitForSelector('#calibration-file');
    await page.setInputFiles('#calibration-file', session);
    await page.click('#calibration-submit');
    await page.locator('#calibration-message .badge', { hasText: 'running' }).waitFor();
    const jobId = await page.locator('#calibration-message .mono').innerText();
    await page.click('#nav >> text=Overview');
    await page.waitForSelector('[data-page="overview"] h1');
    let polls = 0;
    const count = (r) => { if (new URL(r.url()).pathname === `/api/v1/jobs/${jobId}`) polls += 1; };
    page.on('request', count);
    await page.unroute(jobUrl, fakeRunning);
    const job = await api.waitJob(jobId);
    assert.equal(job.state, 'succeeded', job.error);
    await page.waitForTimeout(1500);
    page.off('request', count);
    assert.equal(new URL(page.url()).hash, `#/s/${seed.study.id}`, 'still on the overview');
    assert.ok(polls <= 1, `${polls} polls of the job after the page was left`);
  });

  test('files still queued when the upload page is left are uploaded in the background', async () => {
    const p7 = await api.post(`/api/v1/studies/${seed.study.id}/participants`, { code: 'P07' });
    const files = [21, 22, 23].map((n) => {
      const f = path.join(tmp, `bg-walk-seed${n}.csv`);
      execFileSync(BIN, ['simulate', '--preset', 'walk', '--seed', String(n), '--duration-s', '30', '--out', f], { stdio: 'ignore' });
      return f;
    });
    // The uploads are held at the network until the test lets them go, so the page is left
    // while the first is in flight and the other two are still queued.
    let release;
    const gate = new Promise((r) => { release = r; });
    let held = 0;
    const hold = async (route) => {
      if (route.request().method() !== 'PUT') return route.continue();
      held += 1;
      await gate;
      return route.continue().catch(() => {}); // the route may be gone when the test failed
    };
    const uploads = /\/api\/v1\/studies\/[^/]+\/participants\/[^/]+\/recordings/;
    await page.route(uploads, hold);
    const closingAsks = () => page.evaluate(() => {
      const e = new Event('beforeunload', { cancelable: true });
      window.dispatchEvent(e);
      return e.defaultPrevented;
    });
    try {
      await page.goto(`${server.url}/#/s/${seed.study.id}/upload`);
      await page.waitForSelector(`#upload-participant option[value="${p7.id}"]`, { state: 'attached' });
      await page.selectOption('#upload-participant', p7.id);
      await page.setInputFiles('#upload-files', files);
      await page.waitForFunction(() => document.querySelectorAll('#upload-list tr[data-file^="bg-walk"]').length === 3);
      for (let t = Date.now(); held < 1 && Date.now() - t < UI_TIMEOUT_MS;) await page.waitForTimeout(50);
      assert.equal(held, 1, 'the first upload is in flight');
      assert.equal(await closingAsks(), true, 'closing the tab asks first while files are unsent');
      await page.click('#nav >> text=Overview');
      await page.waitForSelector('[data-page="overview"] h1');
      release();
      let items = [];
      for (let t = Date.now(); items.length < 3 && Date.now() - t < 30000; await page.waitForTimeout(200)) {
        items = (await api.get(`/api/v1/studies/${seed.study.id}/recordings?participant=${p7.id}`)).items;
      }
      assert.deepEqual(items.map((r) => r.file_name).sort(), files.map((f) => path.basename(f)));
      await page.waitForFunction(() => {
        const e = new Event('beforeunload', { cancelable: true });
        window.dispatchEvent(e);
        return !e.defaultPrevented;
      });
      // Back on the upload page the rows are there, with their jobs' outcome.
      await page.click('#nav >> text=Upload');
      for (const f of files) {
        const row = `#upload-list tr[data-file="${path.basename(f)}"]`;
        await page.waitForSelector(`${row}[data-state]`);
        assert.equal(await page.locator(row).getAttribute('data-state'), 'succeeded');
      }
    } finally {
      release();
      await page.unroute(uploads, hold);
    }
  });

  /**
   * Routes the overview's job lists: while `held.active`, one queued job that failed twice;
   * always one job that failed on bad input. Returns the route's undo.
   */
  async function fakeJobLists(held) {
    const retrying = { id: 'jb_retrying', kind: 'analyze', state: 'queued', progress: 0, attempts: 2, max_attempts: 5, error: 'database is locked', recording_id: seed.recordings[0].id };
    const failed = { id: 'jb_failed', kind: 'analyze', state: 'failed', progress: 0, attempts: 1, max_attempts: 5, error: 'invalid recording: line 3', recording_id: seed.recordings[1].id };
    const page1 = (items) => ({ items, limit: 1000, offset: 0, next_offset: null });
    const handler = async (route) => {
      const state = new URL(route.request().url()).searchParams.get('state');
      if (state === 'queued') return route.fulfill({ json: page1(held.active ? [retrying] : []) });
      if (state === 'failed') return route.fulfill({ json: page1([failed]) });
      return route.continue();
    };
    const jobLists = /\/api\/v1\/studies\/[^/]+\/jobs\?/;
    await page.route(jobLists, handler);
    return () => page.unroute(jobLists, handler);
  }

  test('overview: a retrying job shows its error and attempts; a failed one no "of max"', async () => {
    const undo = await fakeJobLists({ active: true });
    try {
      await page.goto(`${server.url}/#/s/${seed.study.id}`);
      const active = page.locator('#jobs-active tbody tr');
      await active.first().waitFor();
      const a = await active.first().innerText();
      assert.match(a, /queued\s+retrying/);
      assert.match(a, /2\/5/);
      assert.match(a, /database is locked/);
      const f = await page.locator('#jobs-failed tbody tr').first().innerText();
      assert.match(f, /1 \(not retried\)/);
      assert.doesNotMatch(f, /1\/5/);
    } finally {
      await undo();
    }
  });

  test('overview: the study data is loaded again when a job leaves the active list', async () => {
    const held = { active: true };
    const undo = await fakeJobLists(held);
    try {
      await page.goto(`${server.url}/#/s/${seed.study.id}`);
      await page.locator('#jobs-active tbody tr').first().waitFor();
      // A recording arrives (another tab, another user); the overview learns of it when the
      // set of active jobs shrinks.
      const before = Number(await page.locator('[data-card="recordings"] .num').innerText());
      const p8 = await api.post(`/api/v1/studies/${seed.study.id}/participants`, { code: 'P08' });
      const file = path.join(tmp, 'walk-seed31.csv');
      execFileSync(BIN, ['simulate', '--preset', 'walk', '--seed', '31', '--duration-s', '30', '--out', file], { stdio: 'ignore' });
      const res = await api.upload(seed.study.id, p8.id, file);
      assert.equal((await api.waitJob(res.body.job.id)).state, 'succeeded');
      held.active = false;
      await page.waitForFunction((n) => Number(document.querySelector('[data-card="recordings"] .num')?.textContent) === n, before + 1, { timeout: UI_TIMEOUT_MS });
      await page.locator('#recordings-table').getByText('walk-seed31.csv').waitFor();
    } finally {
      await undo();
    }
  });

  test('a deep link opened without a token comes back after sign-in', async () => {
    const ctx2 = await browser.newContext({ viewport: LAPTOP });
    try {
      const p2 = await ctx2.newPage();
      p2.setDefaultTimeout(UI_TIMEOUT_MS);
      const hash = `#/s/${seed.study.id}/r/${seed.recordings[1].id}`;
      await p2.goto(`${server.url}/${hash}`);
      await p2.waitForSelector('#token');
      assert.equal(new URL(p2.url()).hash, '#/signin');
      await p2.fill('#token', server.token);
      await p2.click('#signin-submit');
      await p2.waitForSelector('[data-page="recording"]');
      assert.equal(new URL(p2.url()).hash, hash);
      // P02's recording leans right.
      assert.equal(await p2.locator('#counts-table tr[data-level="90"] .li').innerText(), '+0.33');
    } finally {
      await ctx2.close();
    }
  });

  test('write controls are shown only to roles that may use them; a malformed link is "not found"', async () => {
    const s = seed.study.id;
    const signInAs = async (role) => {
      const { token } = await api.post(`/api/v1/studies/${s}/tokens`, { role, label: `browser-${role}` });
      const ctx2 = await browser.newContext({ viewport: LAPTOP });
      const p2 = await ctx2.newPage();
      p2.setDefaultTimeout(UI_TIMEOUT_MS);
      p2.on('pageerror', (e) => pageErrors.push(`${role} tab: ${e.message}`));
      await p2.goto(`${server.url}/#/s/${s}`);
      await p2.fill('#token', token);
      await p2.click('#signin-submit');
      await p2.waitForSelector('[data-page="overview"] h1');
      return { p2, ctx2 };
    };
    const viewer = await signInAs('viewer');
    try {
      const v = viewer.p2;
      await v.waitForSelector('#jobs-panel h3');
      assert.equal(await v.locator('#manage').count(), 0, 'no forms to add cohorts or participants');
      assert.equal(await v.locator('#nav a', { hasText: 'Upload' }).count(), 0, 'no Upload link');
      await v.goto(`${server.url}/#/s/${s}/upload`);
      await v.locator('[data-page="upload"] .notice').getByText(/only view this study \(role: viewer\)/).waitFor();
      assert.equal(await v.locator('#upload-files').count(), 0);
      await v.goto(`${server.url}/#/s/${s}/devices`);
      await v.waitForSelector('#devices-table');
      assert.equal(await v.locator('#add-device').count(), 0);
      assert.equal(await v.locator('#calibration-file').count(), 0);
      await v.goto(`${server.url}/#/s/${s}/p/${seed.participants[0].id}`);
      await v.waitForSelector('#pooled-table');
      assert.equal(await v.getByText('Upload recordings for this participant').count(), 0);
      // A malformed escape in a link is a page that does not exist, not a script error.
      await v.goto(`${server.url}/#/s/%E0`);
      await v.locator('h1', { hasText: 'Page not found' }).waitFor();
    } finally {
      await viewer.ctx2.close();
    }
    const uploader = await signInAs('uploader');
    try {
      const u = uploader.p2;
      await u.waitForSelector('#manage');
      assert.equal(await u.locator('#new-participant-code').count(), 1, 'uploaders add participants');
      assert.equal(await u.locator('#new-cohort-name').count(), 0, 'only admins add cohorts');
      assert.equal(await u.locator('#nav a', { hasText: 'Upload' }).count(), 1);
    } finally {
      await uploader.ctx2.close();
    }
  });

  test('no script error on any page, and no failed request but the provoked ones', () => {
    assert.deepEqual(pageErrors, []);
    // The bad token (401 on /me), P01's bytes for P05 (409) and the broken file (422) on their
    // uploads, nothing else.
    assert.deepEqual(failedRequests.map((r) => r.replace(/\/st_\w+\/participants\/pa_\w+\//, '/S/participants/P/')), [
      '401 GET /api/v1/me',
      '409 PUT /api/v1/studies/S/participants/P/recordings',
      '422 PUT /api/v1/studies/S/participants/P/recordings',
    ]);
  });

  // Last: the violation it provokes is logged as a console error.
  test('the dashboard runs under its Content-Security-Policy: an injected inline script is refused', async () => {
    const outcome = await page.evaluate(() => new Promise((resolve) => {
      document.addEventListener('securitypolicyviolation', (e) => resolve({ refused: e.effectiveDirective, ran: window.__inlineRan === true }), { once: true });
      const s = document.createElement('script');
      s.textContent = 'window.__inlineRan = true';
      document.body.append(s);
      setTimeout(() => resolve({ refused: null, ran: window.__inlineRan === true }), 5000);
    }));
    assert.deepEqual(outcome, { refused: 'script-src-elem', ran: false });
  });
});
