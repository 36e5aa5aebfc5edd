// Recording view: heading over time with turns and ambulation segments, counts per level
// (left, right, LI), the method, parameters and calibration used, the reader's warnings.

import { ApiError, get, seg } from '../api.js';
import { badge, h, mount, notice, table } from '../dom.js';
import { recordingName } from '../data.js';
import { fmtBytes, fmtClock, fmtDuration, fmtInstant, fmtInt, fmtLI, fmtNum, liLean } from '../format.js';
import { link } from '../router.js';
import { headingChart } from '../charts/heading.js';
import { jobStateBadge } from '../widgets.js';

const LEVELS = [90, 180, 270, 360];
/** Turn events listed in the table at most (the chart shows all). */
const MAX_EVENT_ROWS = 500;

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const recId = ctx.params.recording;
  const rec = await get(`/api/v1/recordings/${seg(recId)}`);
  const [participant, device, results] = await Promise.all([
    get(`/api/v1/studies/${seg(studyId)}/participants/${seg(rec.participant_id)}`),
    rec.device_id ? get(`/api/v1/studies/${seg(studyId)}/devices/${seg(rec.device_id)}`).catch(() => null) : null,
    get(`/api/v1/recordings/${seg(recId)}/results`),
  ]);
  const resultId = ctx.query.result;
  let doc = null;
  try {
    doc = await get(`/api/v1/recordings/${seg(recId)}/result${resultId ? `?result=${encodeURIComponent(resultId)}` : ''}`);
  } catch (e) {
    if (!(e instanceof ApiError && e.status === 404)) throw e;
  }

  const title = h('h1', {}, `Recording ${recordingName(rec)}`);
  const meta = h('dl', { class: 'kv', id: 'recording-meta' },
    h('dt', {}, 'Participant'), h('dd', {}, h('a', { href: link('s', studyId, 'p', participant.id) }, participant.code)),
    h('dt', {}, 'Device'), h('dd', {}, device ? `${device.serial}${device.model ? ` (${device.model})` : ''}` : rec.device_serial ? `${rec.device_serial} (not registered)` : 'none'),
    h('dt', {}, 'Start'), h('dd', {}, rec.start_time ? fmtInstant(rec.start_time) : 'no absolute start time in the file'),
    h('dt', {}, 'Duration'), h('dd', {}, `${fmtDuration(rec.duration_s)} · ${fmtInt(rec.samples)} samples`),
    h('dt', {}, 'File'), h('dd', {}, `${rec.format || 'unknown format'} · ${fmtBytes(rec.size_bytes)} · SHA-256 `, h('span', { class: 'mono small' }, rec.sha256)),
    h('dt', {}, 'Uploaded'), h('dd', {}, fmtInstant(rec.uploaded_at)));

  if (!doc) {
    const jobs = await get(`/api/v1/recordings/${seg(recId)}/jobs`);
    const j = jobs[0];
    mount(el, title, meta, j
      ? notice(j.state === 'failed' || j.state === 'dead' ? 'error' : 'info', 'No result yet. Analysis job ', h('span', { class: 'mono' }, j.id), ' is ', jobStateBadge(j.state),
          j.error ? ` — ${j.error}` : '', j.state === 'queued' || j.state === 'running' ? ' Reload this page when it has finished.' : '')
      : notice('info', 'This recording has no analysis job.'));
    return;
  }

  const { input, method, segments, turns, counts, heading, provenance } = doc;

  // Counts per level.
  const countRows = LEVELS.filter((l) => counts[String(l)]).map((l) => ({ level: l, ...counts[String(l)] }));
  const countsTable = h('div', { class: 'table-wrap' }, table([
    { label: 'Level', cell: (r) => `${r.level}°` },
    { label: 'Left turns (L)', class: 'num c-left', cell: (r) => h('span', { class: 'count-left' }, fmtInt(r.left)) },
    { label: 'Right turns (R)', class: 'num c-right', cell: (r) => h('span', { class: 'count-right' }, fmtInt(r.right)) },
    { label: 'LI = (R − L)/(R + L)', class: 'num', cell: (r) => h('span', { class: 'li' }, fmtLI(r.laterality_index)) },
    { label: 'Lean', cell: (r) => liLean(r.laterality_index) },
  ], countRows, { id: 'counts-table' }));
  countsTable.querySelectorAll('tbody tr').forEach((tr, i) => { tr.dataset.level = String(countRows[i].level); });

  // Chart with level toggles and zoom controls.
  const chartBox = h('div', { class: 'heading-chart', id: 'heading-chart' });
  const shown = new Set(LEVELS);
  let chart = null;
  const levelToggles = LEVELS.map((l) => {
    const cb = h('input', { type: 'checkbox', checked: true, value: String(l), dataset: { level: String(l) } });
    cb.addEventListener('change', () => {
      if (cb.checked) shown.add(l);
      else shown.delete(l);
      chart?.setLevels(shown);
      drawEvents();
    });
    return h('label', { class: 'inline' }, cb, `${l}°`);
  });
  const zoomBy = (factor) => {
    const [a, b] = chart.range();
    const c = (a + b) / 2;
    const half = ((b - a) * factor) / 2;
    chart.zoom(c - half, c + half);
  };
  const pan = (frac) => {
    const [a, b] = chart.range();
    const d = (b - a) * frac;
    chart.zoom(a + d, b + d);
  };
  const tools = h('div', { class: 'chart-tools' },
    h('span', {}, 'Levels shown: ', levelToggles),
    h('span', { class: 'actions', style: { margin: 0 } },
      h('button', { type: 'button', onclick: () => zoomBy(0.5), 'aria-label': 'Zoom in' }, 'Zoom in'),
      h('button', { type: 'button', onclick: () => zoomBy(2), 'aria-label': 'Zoom out' }, 'Zoom out'),
      h('button', { type: 'button', onclick: () => pan(-0.5), 'aria-label': 'Earlier' }, '← Earlier'),
      h('button', { type: 'button', onclick: () => pan(0.5), 'aria-label': 'Later' }, 'Later →'),
      h('button', { type: 'button', id: 'zoom-reset', onclick: () => chart.reset() }, 'Whole recording')),
    h('span', { class: 'muted small' }, 'Drag across the chart to zoom; double-click for the whole recording.'));
  const legend = h('div', { class: 'legend', id: 'chart-legend' },
    h('span', { class: 'key' }, h('span', { class: 'swatch swatch-left' }), h('strong', { class: 'c-left' }, '◀ left turn (L, counter-clockwise)')),
    h('span', { class: 'key' }, h('span', { class: 'swatch swatch-right' }), h('strong', { class: 'c-right' }, 'right turn (R, clockwise) ▶')),
    h('span', { class: 'key' }, h('span', { class: 'swatch swatch-walk' }), 'walking (ambulation segment)'),
    h('span', { class: 'key muted' }, 'lanes: one per level, a bar from the turn’s start to where it was counted'));
  const decimationNote = h('p', { class: 'muted small', id: 'decimation-note' });

  // Events table.
  const eventsBox = h('div', { id: 'events' });
  function drawEvents() {
    const sel = turns.filter((t) => shown.has(t.level_deg));
    const rows = sel.slice(0, MAX_EVENT_ROWS);
    mount(eventsBox,
      h('p', { class: 'muted small' }, `${fmtInt(sel.length)} turn events at the levels shown${sel.length > rows.length ? ` (first ${rows.length} listed; the export has all)` : ''}. Click a time to zoom there.`),
      h('div', { class: 'table-wrap' }, table([
        { label: 'Level', cell: (t) => `${t.level_deg}°` },
        { label: 'Direction', cell: (t) => h('span', { class: t.direction === 'left' ? 'c-left' : 'c-right' }, t.direction === 'left' ? '◀ left' : 'right ▶') },
        { label: 'Start', class: 'num', cell: (t) => h('a', { href: '#', onclick: (e) => { e.preventDefault(); chart.zoom(t.start_s - 10, t.end_s + 10); chartBox.scrollIntoView({ block: 'center' }); } }, fmtClock(t.start_s, true)) },
        { label: 'Counted at', class: 'num', cell: (t) => fmtClock(t.end_s, true) },
        { label: 'Angle (+ = left)', class: 'num', cell: (t) => `${fmtNum(t.angle_deg, 1)}°` },
      ], rows, { id: 'events-table' })));
  }
  drawEvents();

  // Whole turns: one row per turn (not per counter level).
  const wholeTurns = doc.turn_list || [];
  const wholeBox = wholeTurns.length
    ? [
        h('p', { class: 'muted small' }, `${fmtInt(wholeTurns.length)} turns of at least 45° while walking${wholeTurns.length > MAX_EVENT_ROWS ? ` (first ${MAX_EVENT_ROWS} listed; the export has all)` : ''}: start and end where the turn rate crosses a fifth of its peak, the angle over the whole turn.`),
        h('div', { class: 'table-wrap' }, table([
          { label: 'Start', class: 'num', cell: (t) => h('a', { href: '#', onclick: (e) => { e.preventDefault(); chart.zoom(t.start_s - 10, t.end_s + 10); chartBox.scrollIntoView({ block: 'center' }); } }, fmtClock(t.start_s, true)) },
          { label: 'Duration', class: 'num', cell: (t) => `${fmtNum(t.duration_s, 1)} s` },
          { label: 'Direction', cell: (t) => h('span', { class: t.direction === 'left' ? 'c-left' : 'c-right' }, t.direction === 'left' ? '◀ left' : 'right ▶') },
          { label: 'Angle (+ = left)', class: 'num', cell: (t) => h('span', { class: 'turn-angle' }, `${fmtNum(t.angle_deg, 1)}°`) },
          { label: 'Peak rate', class: 'num', cell: (t) => `${fmtNum(t.peak_rate_dps, 0)} °/s` },
          { label: 'Mean rate', class: 'num', cell: (t) => `${fmtNum(t.mean_rate_dps, 0)} °/s` },
          { label: 'Steps', class: 'num', cell: (t) => (t.steps === null || t.steps === undefined ? '—' : fmtInt(t.steps)) },
          { label: 'Counter level', class: 'num', cell: (t) => (t.level_deg ? `${t.level_deg}°` : '—') },
        ], wholeTurns.slice(0, MAX_EVENT_ROWS), { id: 'turn-list-table' })),
      ]
    : h('p', { class: 'muted small', id: 'turn-list-none' }, 'No whole turn of 45° or more while walking (recordings analysed before turns were listed have none: re-analyse them).');

  // Method, parameters, calibration.
  const cal = method.calibration;
  const methodBox = h('dl', { class: 'kv', id: 'method' },
    h('dt', {}, 'Orientation method'), h('dd', {}, h('strong', {}, method.name.toUpperCase()), method.method_reason ? ` — ${method.method_reason}` : ''),
    h('dt', {}, 'Madgwick gain β'), h('dd', {}, `${fmtNum(method.beta, 3)} rad/s`),
    h('dt', {}, 'Mounting'), h('dd', {}, h('span', { class: 'mono' }, method.mounting), ` (${method.mounting_source})`),
    h('dt', {}, 'Gyroscope offset'), h('dd', {}, `${method.gyro_bias.mode}; initial [${method.gyro_bias.initial_dps.map((v) => fmtNum(v, 3)).join(', ')}] °/s from ${fmtInt(method.gyro_bias.rest_windows)} rest windows`),
    h('dt', {}, 'Counters'), h('dd', {}, method.counter.levels.map((l) => `${l.level_deg}°: threshold ${fmtNum(l.threshold_deg, 0)}°, hysteresis ${fmtNum(l.hysteresis_deg, 0)}°`).join(' · ')),
    h('dt', {}, 'Gap limit'), h('dd', {}, `${fmtNum(method.max_gap_s, 2)} s (the filter restarts after a longer gap; ${fmtInt(input.gaps.length)} gap${input.gaps.length === 1 ? '' : 's'} in this file)`),
    h('dt', {}, 'Sampling'), h('dd', {}, `${fmtNum(input.rate_hz, 2)} Hz; heading kept at ${fmtNum(heading.rate_hz, 1)} Hz`),
    h('dt', {}, 'Algorithm'), h('dd', {}, provenance?.algorithm_version || method.algorithm_version),
    h('dt', {}, 'Calibration profile'), h('dd', { id: 'calibration-used' },
      provenance?.calibration_profile_id
        ? [h('a', { href: link('s', studyId, 'devices', { device: rec.device_id || '', profile: provenance.calibration_profile_id }) }, provenance.calibration_profile_id),
          cal ? ` (device ${cal.device_id || '?'}, calibrated ${fmtInstant(cal.calibrated_at)}, magnetometer ${cal.magnetometer_passed ? 'passed' : 'not passed'})` : '']
        : badge('none: analysed uncalibrated', 'warn'),
      provenance?.calibration_warning ? h('div', {}, badge('warning', 'warn'), ' ', provenance.calibration_warning) : null),
    h('dt', {}, 'Result'), h('dd', {}, h('span', { class: 'mono' }, provenance?.result_id || ''), ` of job `, h('span', { class: 'mono' }, provenance?.job_id || ''), `, ${fmtInstant(provenance?.created_at)}`));
  const paramsJson = h('details', {}, h('summary', {}, 'All parameters (JSON)'), h('pre', { class: 'mono small' }, JSON.stringify(provenance?.params ?? method, null, 2)));

  const warnings = input.warnings.length
    ? notice('warn', h('strong', {}, `${input.warnings.length} warning${input.warnings.length === 1 ? '' : 's'} for this recording`),
        h('ul', { id: 'input-warnings' }, input.warnings.map((w) => h('li', { dataset: { kind: w.kind } }, h('code', {}, w.kind), ': ', w.message, w.t_s !== undefined ? ` (at ${fmtClock(w.t_s)})` : ''))))
    : null;

  const history = results.length > 1
    ? h('details', {}, h('summary', {}, `${results.length} analyses of this recording`),
        h('ul', {}, results.map((r) => h('li', {}, h('a', { href: link('s', studyId, 'r', recId, { result: r.id }) }, `${fmtInstant(r.created_at)} · ${r.method} · ${r.id}`),
          r.id === provenance?.result_id ? ' (shown)' : ''))))
    : null;

  const walking = segments.reduce((a, s) => a + Math.max(0, s.end_s - s.start_s), 0);
  mount(el, title, meta, warnings,
    h('h2', {}, 'Turn counts'), countsTable,
    h('p', { class: 'muted small' }, `From ${fmtDuration(walking)} of walking in ${fmtInt(segments.length)} segments.`),
    h('h2', {}, 'Heading over time'), legend, tools,
    h('div', { class: 'chart-box' }, chartBox), decimationNote,
    h('h2', {}, 'Method, parameters and calibration'), methodBox, paramsJson, history,
    h('h2', {}, 'Turns'), wholeBox,
    h('h2', {}, 'Turn events (counters)'), eventsBox);

  // The chart needs its container in the document to measure its width.
  requestAnimationFrame(() => {
    if (ctx.stale()) return;
    if (!heading.deg.length) {
      mount(chartBox, notice('info', 'This result has no heading series.'));
      return;
    }
    const note = () => {
      const [a, b] = chart.range();
      decimationNote.textContent = `Showing ${fmtClock(a)}–${fmtClock(b)}: ${fmtInt(chart.drawnPoints())} points drawn of ${fmtInt(heading.deg.length)} stored (${fmtNum(heading.rate_hz, 1)} Hz; min/max per pixel column when zoomed out).`;
    };
    chart = headingChart(chartBox, { heading, turns, segments, levels: shown, onRange: note });
    note();
    el.dataset.chartReady = 'true';
    ctx.onCleanup(() => chart.destroy());
  });
}
