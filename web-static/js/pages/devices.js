// Devices and calibrations: the study's devices, each device's calibration profile versions
// (validity, magnetometer verdict, quality report with the session's blocks on a time line and
// the steps to repeat), a form to add a device, and the upload of a calibration session
// (→ calibrate job) or a profile JSON.

import { ApiError, get, listAll, me, post, seg, uploadFile, waitForJob } from '../api.js';
import { badge, h, mount, notice, table } from '../dom.js';
import { fmtBytes, fmtInstant, fmtInt, fmtNum } from '../format.js';
import { link } from '../router.js';
import { jobStateBadge, progressBar } from '../widgets.js';
import { can } from '../roles.js';
import { barSegments, blockWhat, kindName, repeatSteps, timelineRows } from '../calibration.js';

/** Whether a profile version applies now: valid_from ≤ now < valid_to (open-ended when null). */
export function validNow(p, now = new Date().toISOString()) {
  return p.valid_from <= now && (!p.valid_to || now < p.valid_to);
}

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const s = seg(studyId);
  const [study, devices, who] = await Promise.all([get(`/api/v1/studies/${s}`), listAll(`/api/v1/studies/${s}/devices`), me()]);
  // Devices and calibration profiles are added by uploaders and admins.
  const mayWrite = can(who, studyId, 'uploader');
  const profiles = await Promise.all(devices.map((d) => listAll(`/api/v1/devices/${seg(d.id)}/calibrations`)));
  const selected = devices.find((d) => d.id === ctx.query.device) || devices[0] || null;

  const deviceTable = devices.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Serial', cell: (d) => h('a', { href: link('s', studyId, 'devices', { device: d.id }), 'aria-current': d === selected ? 'true' : null }, d.serial) },
        { label: 'Model', cell: (d) => d.model || '' },
        { label: 'Default mounting', cell: (d) => h('span', { class: 'mono' }, d.mounting) },
        { label: 'Profiles', class: 'num', cell: (d) => fmtInt(profiles[devices.indexOf(d)].length) },
        { label: 'Current profile', cell: (d) => {
          const cur = current(profiles[devices.indexOf(d)]);
          return cur ? [`v${cur.version} since ${fmtInstant(cur.valid_from)} `, cur.magnetometer_passed ? badge('magnetometer passed', 'ok') : badge('magnetometer not passed', 'warn')] : badge('none', 'warn');
        } },
      ], devices, { id: 'devices-table' }))
    : notice('info', 'No device yet: add the first one below.');

  const detail = selected ? await deviceDetail(studyId, selected, profiles[devices.indexOf(selected)], ctx, mayWrite) : null;
  mount(el, h('h1', {}, `Devices & calibrations · ${study.name}`), deviceTable, detail, mayWrite ? addDeviceForm(studyId) : null);
}

/** The newest version valid now. */
function current(list) {
  return list.filter((p) => validNow(p)).sort((a, b) => b.version - a.version)[0] || null;
}

async function deviceDetail(studyId, d, list, ctx, mayWrite) {
  const pickId = ctx.query.profile || current(list)?.id || list[list.length - 1]?.id;
  const versions = list.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Version', cell: (p) => h('a', { href: link('s', studyId, 'devices', { device: d.id, profile: p.id }), 'aria-current': p.id === pickId ? 'true' : null }, `v${p.version}`) },
        { label: 'Valid from', cell: (p) => fmtInstant(p.valid_from) },
        { label: 'Valid to', cell: (p) => (p.valid_to ? fmtInstant(p.valid_to) : 'open-ended') },
        { label: 'Now', cell: (p) => (validNow(p) ? badge('valid', 'ok') : badge('not valid now', 'neutral')) },
        { label: 'Source', cell: (p) => p.source },
        { label: 'Magnetometer', cell: (p) => (p.magnetometer_passed ? badge('passed', 'ok') : badge('not passed', 'warn')) },
        { label: 'Created', cell: (p) => fmtInstant(p.created_at) },
        { label: 'Id', cell: (p) => h('span', { class: 'mono small' }, p.id) },
      ], list, { id: 'profiles-table' }))
    : notice('warn', 'This device has no calibration profile: its recordings are analysed uncalibrated (and flagged).');

  let profileBox = null;
  if (pickId) {
    const view = await get(`/api/v1/devices/${seg(d.id)}/calibrations/${seg(pickId)}`);
    profileBox = h('div', { class: 'panel', id: 'profile-detail' },
      h('h3', {}, `Profile v${view.version} (${view.id})`),
      qualitySummary(view.quality),
      h('details', {}, h('summary', {}, 'Quality report (all fields)'), view.quality ? jsonView(view.quality) : h('p', { class: 'muted' }, 'This profile carries no quality report.')),
      h('details', {}, h('summary', {}, 'Profile JSON'), h('pre', { class: 'mono small' }, JSON.stringify(view.profile, null, 2))));
  }

  return h('section', { id: 'device-detail' },
    h('h2', {}, `Device ${d.serial}${d.model ? ` (${d.model})` : ''}`),
    versions, profileBox, mayWrite ? calibrationUpload(d, ctx) : null);
}

/** The verdict of a quality report: passed or not, magnetometer, reasons; key figures. */
function qualitySummary(q) {
  if (!q) return notice('info', 'No quality report (profile uploaded as JSON without one).');
  const v = q.verdict || {};
  const reasons = v.reasons || [];
  const figures = [];
  if (q.accelerometer?.g_residual_rms_g !== undefined) {
    const limit = q.accelerometer.g_residual_rms_limit_g;
    figures.push(['Accelerometer |g| residual, RMS', `${fmtNum(q.accelerometer.g_residual_rms_g * 1000, 2)} mg${limit ? ` (limit ${fmtNum(limit * 1000, 2)} mg)` : ''}`]);
  }
  if (q.gyroscope?.scale_error_pct) figures.push(['Gyroscope scale error', `${q.gyroscope.scale_error_pct.map((x) => fmtNum(x, 2)).join(', ')} %`]);
  if (q.gyroscope?.turn_error_rms_deg !== undefined) figures.push(['Gyroscope turn error, RMS', `${fmtNum(q.gyroscope.turn_error_rms_deg, 2)}°`]);
  if (q.magnetometer?.field_ut !== undefined && q.magnetometer?.field_ut !== null) figures.push(['Magnetic field strength', `${fmtNum(q.magnetometer.field_ut, 1)} µT`]);
  if (q.duration_s !== undefined) figures.push(['Session', `${fmtNum(q.duration_s, 0)} s, ${fmtInt(q.samples)} samples`]);
  const part = (name, ok) => (ok === undefined ? null : [` · ${name}: `, ok ? badge('passed', 'ok') : badge('failed', 'err')]);
  return h('div', { id: 'quality-summary' },
    h('p', {}, 'Verdict: ', v.passed ? badge('passed', 'ok') : badge('not passed', 'err'),
      part('accelerometer', v.accelerometer_passed), part('gyroscope', v.gyroscope_passed), ' · magnetometer: ',
      v.magnetometer_passed ? badge('passed', 'ok') : badge('not passed', 'warn')),
    figures.length ? h('dl', { class: 'kv' }, figures.map(([k, val]) => [h('dt', {}, k), h('dd', {}, val)])) : null,
    reasons.length ? h('ul', {}, reasons.map((r) => h('li', {}, r.fatal ? badge('fatal', 'err') : badge(r.sensor || 'note', 'neutral'), ' ', r.message))) : null,
    sessionTimeline(q));
}

const VERDICT_BADGE = { ok: ['ok', 'ok'], warning: ['warning', 'warn'], failed: ['failed', 'err'], unused: ['not used', 'neutral'] };

/** The session's blocks on a time line (a bar, then a table) and the steps to repeat. */
function sessionTimeline(q) {
  const rows = timelineRows(q);
  if (!rows.length) return null;
  const steps = repeatSteps(q);
  const bar = h('div', { class: 'cal-bar', id: 'calibration-bar', role: 'img', 'aria-label': 'The session\'s blocks over time' },
    barSegments(rows, q.duration_s).map((seg) => {
      const r = rows.find((x) => x.block === seg.block);
      return h('span', {
        class: `cal-seg cal-${seg.kind} cal-v-${seg.verdict}`,
        style: { left: `${seg.left_pct}%`, width: `${seg.width_pct}%` },
        title: `${r.block}: ${kindName(r.kind)} ${blockWhat(r)} ${fmtNum(r.start_s, 1)}–${fmtNum(r.end_s, 1)} s (${r.verdict})`,
      });
    }));
  const list = h('div', { class: 'table-wrap' }, table([
    { label: 'Block', class: 'num', cell: (r) => String(r.block) },
    { label: 'Start, s', class: 'num', cell: (r) => fmtNum(r.start_s, 2) },
    { label: 'End, s', class: 'num', cell: (r) => fmtNum(r.end_s, 2) },
    { label: 'Kind', cell: (r) => kindName(r.kind) },
    { label: 'What', cell: (r) => blockWhat(r) },
    { label: 'Turns', class: 'num', cell: (r) => (r.turns === undefined || r.turns === null ? '' : fmtNum(r.turns, 2)) },
    { label: 'Error', class: 'num', cell: (r) => (r.error_deg === undefined || r.error_deg === null ? '' : `${fmtNum(r.error_deg, 1)}°`) },
    { label: 'Edges', cell: (r) => (r.start_edge && r.end_edge ? `${r.start_edge} / ${r.end_edge}` : '') },
    { label: 'Verdict', cell: (r) => badge(...(VERDICT_BADGE[r.verdict] || [r.verdict, 'neutral'])) },
    { label: 'Reason', cell: (r) => r.reason || '' },
  ], rows, { id: 'calibration-timeline' }));
  return h('div', { id: 'calibration-blocks' },
    h('h4', {}, 'Blocks of the session'),
    bar,
    list,
    steps.length
      ? h('ul', { id: 'calibration-repeat' }, steps.map((st) => h('li', {}, st.required ? badge('repeat', 'err') : badge('advice', 'warn'), ' ', st.message)))
      : h('p', { id: 'calibration-repeat', class: 'muted' }, 'Nothing to repeat.'));
}

/** Any JSON value as nested lists (objects: key/value; arrays of scalars inline). */
function jsonView(v, depth = 0) {
  if (v === null || typeof v !== 'object') return h('span', { class: 'mono' }, typeof v === 'number' ? String(Number(v.toPrecision(6))) : String(v));
  if (Array.isArray(v)) {
    if (v.every((x) => x === null || typeof x !== 'object')) return h('span', { class: 'mono' }, `[${v.map((x) => (typeof x === 'number' ? Number(x.toPrecision(6)) : x)).join(', ')}]`);
    return h('ol', { start: 0 }, v.map((x) => h('li', {}, jsonView(x, depth + 1))));
  }
  return h('dl', { class: 'kv' }, Object.entries(v).map(([k, x]) => [h('dt', {}, k), h('dd', {}, jsonView(x, depth + 1))]));
}

/** Upload of a calibration session (raw file → calibrate job) or a profile JSON. */
function calibrationUpload(d, ctx) {
  const file = h('input', { type: 'file', id: 'calibration-file', accept: '.csv,.gz,.zst,.cwa,.json' });
  const from = h('input', { type: 'date', id: 'calibration-valid-from' });
  const to = h('input', { type: 'date', id: 'calibration-valid-to' });
  const bar = progressBar(0);
  const jobBar = progressBar(0, 'job');
  const msg = h('div', { id: 'calibration-message', 'aria-live': 'polite' });
  const submit = h('button', { type: 'submit', class: 'primary', id: 'calibration-submit' }, 'Upload');
  // Leaving the page stops following the job (it runs on anyway) and any navigation back here.
  const leave = new AbortController();
  ctx.onCleanup(() => leave.abort());
  const showLater = (profileId) => setTimeout(() => {
    if (!ctx.stale()) location.hash = link('s', d.study_id, 'devices', { device: d.id, profile: profileId });
  }, 400);
  const form = h('form', {
    class: 'panel',
    onsubmit: async (ev) => {
      ev.preventDefault();
      const f = file.files[0];
      if (!f) {
        mount(msg, notice('error', 'Choose a calibration session file or a profile JSON first.'));
        return;
      }
      const isJson = /\.json$/i.test(f.name);
      const q = new URLSearchParams();
      if (from.value) q.set('valid_from', from.value);
      if (to.value) q.set('valid_to', to.value);
      if (!isJson) q.set('file_name', f.name);
      submit.disabled = true;
      mount(msg, h('p', {}, `Uploading ${f.name} (${fmtBytes(f.size)})…`));
      try {
        const res = await uploadFile('POST', `/api/v1/devices/${seg(d.id)}/calibrations?${q}`, f, {
          contentType: isJson ? 'application/json' : 'application/octet-stream',
          onProgress: (a, b) => setBar(bar, b ? a / b : 0),
        });
        setBar(bar, 1);
        const { profile, job } = res.body;
        if (profile) {
          mount(msg, notice('ok', `Profile v${profile.version} stored (${profile.id}).`));
          showLater(profile.id);
          return;
        }
        mount(msg, h('p', {}, 'Calibration job ', h('span', { class: 'mono' }, job.id), ' ', jobStateBadge(job.state)));
        const done = await waitForJob(job.id, {
          signal: leave.signal,
          onUpdate: (j) => {
            if (ctx.stale()) return;
            setBar(jobBar, j.state === 'succeeded' ? 1 : j.progress || 0);
            mount(msg, h('p', {}, 'Calibration job ', h('span', { class: 'mono' }, j.id), ' ', jobStateBadge(j.state)));
          },
        });
        if (done.state === 'succeeded') {
          mount(msg, notice('ok', 'Calibration computed: profile ', h('span', { class: 'mono' }, done.calibration_profile_id || ''), ' stored.'));
          showLater(done.calibration_profile_id || '');
        } else {
          mount(msg, notice('error', `Calibration failed: ${done.error || done.state}`));
        }
      } catch (e) {
        if (ctx.stale()) return;
        const text = e instanceof ApiError && e.status === 501
          ? `This server cannot compute profiles from sessions yet: ${e.detail}`
          : e.message;
        mount(msg, notice('error', text));
      } finally {
        submit.disabled = false;
      }
    },
  },
  h('h3', {}, 'Add a calibration'),
  h('p', { class: 'muted small' }, 'A calibration session recording (the six-face and turn protocol) runs a calibration job; a profile JSON (', h('code', {}, 'rotometer calibrate'), ' output) is stored directly. Versions are immutable: a new upload adds a version.'),
  h('div', { class: 'form-row' },
    h('label', {}, 'Session file or profile JSON', file),
    h('label', {}, 'Valid from (default: session start / calibrated_at)', from),
    h('label', {}, 'Valid to (optional)', to),
    submit),
  h('div', { class: 'form-row' }, h('span', { class: 'small' }, 'Upload'), bar, h('span', { class: 'small' }, 'Calibration job'), jobBar),
  msg);
  return form;
}

function setBar(bar, fraction) {
  const pct = Math.round(Math.max(0, Math.min(1, fraction)) * 100);
  bar.setAttribute('aria-valuenow', pct);
  bar.firstChild.style.width = `${pct}%`;
}

function addDeviceForm(studyId) {
  const serial = h('input', { id: 'new-device-serial', required: true });
  const model = h('input', { id: 'new-device-model' });
  const mounting = h('input', { id: 'new-device-mounting', value: 'auto', title: 'auto, or three signed sensor axes for body x,y,z, e.g. -z,y,x' });
  const msg = h('div', { 'aria-live': 'polite' });
  return h('form', {
    class: 'panel',
    id: 'add-device',
    onsubmit: async (ev) => {
      ev.preventDefault();
      try {
        const d = await post(`/api/v1/studies/${seg(studyId)}/devices`, { serial: serial.value.trim(), model: model.value.trim() || null, mounting: mounting.value.trim() || 'auto' });
        location.hash = link('s', studyId, 'devices', { device: d.id });
      } catch (e) {
        mount(msg, notice('error', e.message));
      }
    },
  }, h('h2', {}, 'Add a device'),
  h('div', { class: 'form-row' },
    h('label', {}, 'Serial (as the logger reports it)', serial),
    h('label', {}, 'Model', model),
    h('label', {}, 'Default mounting', mounting),
    h('button', { type: 'submit' }, 'Add device')), msg);
}
