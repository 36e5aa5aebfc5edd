// Study overview: cohorts with participant counts, recordings, walking hours, jobs in progress
// and failed jobs with their errors, data-quality warnings; forms to add cohorts/participants.

import { get, listAll, me, post, seg } from '../api.js';
import { badge, h, mount, notice, table } from '../dom.js';
import { PARALLEL_REQUESTS, jobsIn, latestResult, loadStudy, mapLimit, recordingName } from '../data.js';
import { fmtBytes, fmtDuration, fmtHours, fmtInstant, fmtInt } from '../format.js';
import { deviceWarnings, groupByKind, recordingWarnings, SHORT_WALKING_S } from '../quality.js';
import { link } from '../router.js';
import { attemptsText, isRetrying } from '../jobs.js';
import { can } from '../roles.js';
import { jobStateBadge, progressBar } from '../widgets.js';

/** How often the jobs panel refreshes while jobs are queued or running, ms. */
const JOB_POLL_MS = 2000;

/**
 * Full analysis documents (which carry input.warnings, e.g. magnetometer_unreliable) fetched
 * for the warnings scan by default: the newest this many recordings. Why a cap: the document
 * includes the heading series (~8 MB for a 24-hour recording); "Check all" lifts it.
 */
const WARNING_SCAN_DEFAULT = 50;

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const s = seg(studyId);
  const [data, recordings, who] = await Promise.all([loadStudy(studyId), listAll(`/api/v1/studies/${s}/recordings`), me()]);
  const { study, cohorts, participants, devices, cohortById, participantById } = data;
  const [results, calibrations] = await Promise.all([
    mapLimit(recordings, PARALLEL_REQUESTS, (r) => latestResult(r.id)),
    mapLimit(devices, PARALLEL_REQUESTS, (d) => get(`/api/v1/devices/${seg(d.id)}/calibrations?limit=1`)),
  ]);
  const resultOf = new Map(recordings.map((r, i) => [r.id, results[i]]));
  const walkingS = results.reduce((a, r) => a + (r ? r.walking_s : 0), 0);
  const analysed = results.filter(Boolean).length;

  const recsOf = (pid) => recordings.filter((r) => r.participant_id === pid);
  const walkingOf = (pids) => recordings.filter((r) => pids.has(r.participant_id)).reduce((a, r) => a + (resultOf.get(r.id)?.walking_s || 0), 0);

  // Cohorts table (plus participants without a cohort).
  const groups = cohorts.map((c) => ({ cohort: c, members: participants.filter((p) => p.cohort_id === c.id) }));
  const loose = participants.filter((p) => !p.cohort_id);
  if (loose.length) groups.push({ cohort: null, members: loose });
  const cohortRows = groups.map((g) => {
    const ids = new Set(g.members.map((p) => p.id));
    const recs = recordings.filter((r) => ids.has(r.participant_id));
    return { ...g, recordings: recs.length, walking_s: walkingOf(ids) };
  });
  const cohortTable = cohortRows.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Cohort', cell: (r) => (r.cohort ? h('a', { href: link('s', studyId, 'c', r.cohort.id) }, r.cohort.name) : h('span', { class: 'muted' }, 'no cohort')) },
        { label: 'Participants', class: 'num', cell: (r) => fmtInt(r.members.length) },
        { label: 'Recordings', class: 'num', cell: (r) => fmtInt(r.recordings) },
        { label: 'Walking', class: 'num', cell: (r) => fmtHours(r.walking_s) },
      ], cohortRows, { id: 'cohorts-table' }))
    : notice('info', 'No cohort or participant yet: add them below, then upload recordings.');

  // Cards.
  const cards = h('div', { class: 'cards', id: 'study-cards' },
    card(cohorts.length, 'cohorts'),
    card(participants.length, 'participants'),
    card(recordings.length, 'recordings', `${analysed} analysed`),
    card((walkingS / 3600).toFixed(2), 'walking hours', 'sum of ambulation segments'),
    card(devices.length, 'devices'),
  );

  // Jobs.
  const jobsBox = h('div', { id: 'jobs-panel', 'aria-live': 'polite' });
  const recById = new Map(recordings.map((r) => [r.id, r]));
  async function refreshJobs() {
    const [active, failed] = await Promise.all([jobsIn(studyId, ['running', 'queued']), jobsIn(studyId, ['failed', 'dead'])]);
    if (ctx.stale()) return;
    const target = (j) => {
      if (j.recording_id) {
        const r = recById.get(j.recording_id);
        return h('a', { href: link('s', studyId, 'r', j.recording_id) }, r ? recordingName(r) : j.recording_id);
      }
      const d = j.device_id ? data.deviceById.get(j.device_id) : null;
      return d ? h('a', { href: link('s', studyId, 'devices', { device: d.id }) }, `calibration of ${d.serial}`) : j.kind;
    };
    mount(jobsBox,
      h('h3', {}, `In progress (${active.length})`),
      active.length
        ? h('div', { class: 'table-wrap' }, table([
            { label: 'Job', cell: (j) => h('span', { class: 'mono' }, j.id) },
            { label: 'Kind', cell: (j) => j.kind },
            { label: 'Input', cell: target },
            { label: 'State', cell: (j) => [jobStateBadge(j.state), isRetrying(j) ? [' ', badge('retrying', 'warn')] : null] },
            { label: 'Progress', cell: (j) => progressBar(j.progress, 'job') },
            { label: 'Attempts', class: 'num', cell: (j) => (j.attempts ? attemptsText(j) : '') },
            { label: 'Last error', cell: (j) => (j.error ? h('span', { class: 'job-error' }, j.error) : '') },
          ], active, { id: 'jobs-active' }))
        : h('p', { class: 'muted' }, 'No job is queued or running.'),
      h('h3', {}, `Failed (${failed.length})`),
      failed.length
        ? h('div', { class: 'table-wrap' }, table([
            { label: 'Job', cell: (j) => h('span', { class: 'mono' }, j.id) },
            { label: 'Input', cell: target },
            { label: 'State', cell: (j) => jobStateBadge(j.state) },
            { label: 'Attempts', class: 'num', cell: attemptsText },
            { label: 'Error', cell: (j) => h('span', { class: 'job-error' }, j.error || '(no message)') },
          ], failed, { id: 'jobs-failed' }))
        : h('p', { class: 'muted' }, 'No failed job.'));
    return new Set(active.map((j) => j.id));
  }
  let activeIds = await refreshJobs();
  let timer = null;
  const poll = async () => {
    if (ctx.stale()) return;
    try {
      const now = await refreshJobs();
      // A job that left queued/running added a result or a profile (or failed): the cards,
      // cohorts, recordings and warnings are stale, so the page loads its data again.
      if ([...activeIds].some((id) => !now.has(id))) {
        ctx.reload();
        return;
      }
      activeIds = now;
    } catch {
      // keep the last view; the next poll retries
    }
    if (!ctx.stale()) timer = setTimeout(poll, JOB_POLL_MS);
  };
  timer = setTimeout(poll, JOB_POLL_MS);
  ctx.onCleanup(() => clearTimeout(timer));

  // Data-quality warnings.
  const code = (r) => participantById.get(r.participant_id)?.code || r.participant_id;
  const recInfo = (r) => ({ recording_id: r.id, participant_code: code(r), file_name: recordingName(r) });
  const devWarn = deviceWarnings(devices.map((d, i) => ({ ...d, profiles: calibrations[i].items.length })));
  const baseWarnings = () => recordings.flatMap((r) => {
    const res = resultOf.get(r.id);
    return res ? recordingWarnings(recInfo(r), { ...res, warnings: fullWarnings.get(r.id) ?? res.warnings }) : [];
  });
  const fullWarnings = new Map();
  const warnBox = h('div', { id: 'quality-panel' });
  const scanLine = h('p', { class: 'muted small', id: 'warning-scan', 'aria-live': 'polite' });
  function drawWarnings() {
    const groups = groupByKind([...devWarn, ...baseWarnings()]);
    mount(warnBox, groups.length
      ? groups.map((g) => h('details', { open: true, class: 'quality-group', dataset: { kind: g.kind } },
          h('summary', {}, `${g.title} (${g.items.length})`),
          h('ul', {}, g.items.map((w) => h('li', {},
            w.recording_id ? [h('a', { href: link('s', studyId, 'r', w.recording_id) }, `${w.participant_code} · ${w.file_name}`), ': '] : null,
            w.message)))))
      : notice('ok', 'No data-quality warning in the analysed recordings.'));
  }
  drawWarnings();
  // The analysis documents (input.warnings) unless the result rows already carry warnings.
  const analysedRecs = recordings.filter((r) => resultOf.get(r.id) && resultOf.get(r.id).warnings === undefined)
    .sort((a, b) => (b.uploaded_at || '').localeCompare(a.uploaded_at || ''));
  async function scan(limit) {
    const todo = analysedRecs.filter((r) => !fullWarnings.has(r.id)).slice(0, limit);
    let done = 0;
    await mapLimit(todo, 2, async (r) => {
      try {
        const doc = await get(`/api/v1/recordings/${seg(r.id)}/result`);
        fullWarnings.set(r.id, doc.input?.warnings || []);
      } catch {
        fullWarnings.set(r.id, []);
      }
      done += 1;
      if (!ctx.stale()) scanLine.textContent = `Checking analysis documents for input warnings… ${done}/${todo.length}`;
    });
    if (ctx.stale()) return;
    const left = analysedRecs.filter((r) => !fullWarnings.has(r.id)).length;
    mount(scanLine, `Input warnings (magnetometer, gaps, …) checked in ${fullWarnings.size} of ${analysedRecs.length} analysed recordings. `,
      left ? h('button', { type: 'button', onclick: () => scan(Infinity) }, `Check the other ${left}`) : null);
    drawWarnings();
  }
  scan(WARNING_SCAN_DEFAULT);

  // Participants.
  const participantTable = participants.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Code', cell: (p) => h('a', { href: link('s', studyId, 'p', p.id) }, p.code) },
        { label: 'Cohort', cell: (p) => cohortById.get(p.cohort_id)?.name || '' },
        { label: 'Handedness', cell: (p) => p.handedness || '' },
        { label: 'Sex', cell: (p) => p.sex || '' },
        { label: 'Age band', cell: (p) => p.age_band || '' },
        { label: 'Recordings', class: 'num', cell: (p) => fmtInt(recsOf(p.id).length) },
      ], participants, { id: 'participants-table' }))
    : null;

  // Recordings (newest first).
  const recent = [...recordings].sort((a, b) => (b.uploaded_at || '').localeCompare(a.uploaded_at || ''));
  const recordingTable = recent.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Recording', cell: (r) => h('a', { href: link('s', studyId, 'r', r.id) }, recordingName(r)) },
        { label: 'Participant', cell: (r) => h('a', { href: link('s', studyId, 'p', r.participant_id) }, code(r)) },
        { label: 'Start', cell: (r) => fmtInstant(r.start_time) },
        { label: 'Duration', class: 'num', cell: (r) => fmtDuration(r.duration_s) },
        { label: 'Walking', class: 'num', cell: (r) => (resultOf.get(r.id) ? fmtDuration(resultOf.get(r.id).walking_s) : h('span', { class: 'muted' }, 'not analysed')) },
        { label: 'Size', class: 'num', cell: (r) => fmtBytes(r.size_bytes) },
        { label: 'Format', cell: (r) => r.format || '' },
      ], recent, { id: 'recordings-table' }))
    : h('p', { class: 'muted' }, 'No recording yet. ', can(who, studyId, 'uploader') ? [h('a', { href: link('s', studyId, 'upload') }, 'Upload one'), '.'] : null);

  mount(el,
    h('h1', {}, study.name),
    study.description ? h('p', { class: 'muted' }, study.description) : null,
    cards,
    h('h2', {}, 'Cohorts'), cohortTable,
    cohorts.length >= 2 ? h('p', {}, h('a', { href: link('s', studyId, 'c', cohorts[0].id, { vs: cohorts[1].id }) }, 'Compare two cohorts')) : null,
    h('h2', {}, 'Jobs'), jobsBox,
    h('h2', {}, 'Data-quality warnings'),
    h('p', { class: 'muted small' }, `Calibration missing or older than the server's limit, walking time under the analysis's limit (min_walking_s_for_laterality, ${Math.round(SHORT_WALKING_S / 60)} min by default), magnetometer flagged unreliable, and other warnings of the readers.`),
    warnBox, scanLine,
    h('h2', {}, 'Participants'), participantTable,
    manageForms(studyId, cohorts, { cohorts: can(who, studyId, 'admin'), participants: can(who, studyId, 'uploader') }),
    h('h2', {}, 'Recordings'), recordingTable,
  );
}

function card(value, label, sub) {
  return h('div', { class: 'card', dataset: { card: label } }, h('div', { class: 'num' }, String(value)), h('div', { class: 'lbl' }, label), sub ? h('div', { class: 'lbl' }, sub) : null);
}

/**
 * Forms to add a cohort (study admins) and a participant (uploaders and admins), those the
 * token may use (`allowed`); they re-render the page on success.
 */
function manageForms(studyId, cohorts, allowed) {
  if (!allowed.cohorts && !allowed.participants) return null;
  const s = seg(studyId);
  const msg = h('div', { 'aria-live': 'polite' });
  const cName = h('input', { id: 'new-cohort-name', required: true });
  const cohortForm = h('form', {
    class: 'form-row',
    onsubmit: async (ev) => {
      ev.preventDefault();
      try {
        await post(`/api/v1/studies/${s}/cohorts`, { name: cName.value.trim() });
        window.dispatchEvent(new HashChangeEvent('hashchange'));
      } catch (e) {
        mount(msg, notice('error', e.message));
      }
    },
  }, h('label', {}, 'Cohort name', cName), h('button', { type: 'submit' }, 'Add cohort'));

  const pCode = h('input', { id: 'new-participant-code', required: true, pattern: '\\S+', title: 'a pseudonymous code without spaces — never a name' });
  const pCohort = h('select', { id: 'new-participant-cohort' }, h('option', { value: '' }, '(none)'), cohorts.map((c) => h('option', { value: c.id }, c.name)));
  const pHand = h('select', { id: 'new-participant-handedness' }, ['', 'right', 'left', 'ambidextrous'].map((v) => h('option', { value: v }, v || '(unknown)')));
  const participantForm = h('form', {
    class: 'form-row',
    onsubmit: async (ev) => {
      ev.preventDefault();
      try {
        await post(`/api/v1/studies/${s}/participants`, {
          code: pCode.value.trim(),
          cohort_id: pCohort.value || null,
          handedness: pHand.value || null,
        });
        window.dispatchEvent(new HashChangeEvent('hashchange'));
      } catch (e) {
        mount(msg, notice('error', e.message));
      }
    },
  }, h('label', {}, 'Participant code (pseudonym)', pCode), h('label', {}, 'Cohort', pCohort), h('label', {}, 'Handedness', pHand),
  h('button', { type: 'submit' }, 'Add participant'));
  return h('details', { class: 'panel', id: 'manage' }, h('summary', {}, allowed.cohorts ? 'Add cohorts and participants' : 'Add participants'),
    allowed.cohorts ? cohortForm : null, allowed.participants ? participantForm : null, msg);
}
