// Participant view: all analysed recordings pooled (counts and LI per level with the binomial
// p-value, counts per walking hour), one row per recording, and the LI per day.

import { ApiError, get, listAll, me, seg } from '../api.js';
import { h, mount, notice, table } from '../dom.js';
import { PARALLEL_REQUESTS, latestResult, mapLimit, recordingName, resultCounts } from '../data.js';
import { liPerDay } from '../daily.js';
import { fmtDuration, fmtHours, fmtInstant, fmtInt, fmtLI, fmtNum, fmtP, liLean } from '../format.js';
import { link } from '../router.js';
import { liPerDayPlot } from '../charts/dots.js';
import { can } from '../roles.js';

const LEVELS = [90, 180, 270, 360];

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const pid = ctx.params.participant;
  const s = seg(studyId);
  const [p, recordings, who] = await Promise.all([
    get(`/api/v1/studies/${s}/participants/${seg(pid)}`),
    listAll(`/api/v1/studies/${s}/recordings?participant=${encodeURIComponent(pid)}`),
    me(),
  ]);
  const [cohort, summary] = await Promise.all([
    p.cohort_id ? get(`/api/v1/studies/${s}/cohorts/${seg(p.cohort_id)}`).catch(() => null) : null,
    get(`/api/v1/studies/${s}/participants/${seg(pid)}/summary`).catch((e) => {
      if (e instanceof ApiError && e.status === 404) return { missing: e.detail || e.title };
      throw e;
    }),
  ]);
  const rows = await mapLimit(recordings, PARALLEL_REQUESTS, async (r) => {
    const res = await latestResult(r.id);
    const c = await resultCounts(res);
    return { rec: r, result: res, counts: c?.counts ?? null };
  });

  const head = [
    h('h1', {}, `Participant ${p.code}`),
    h('dl', { class: 'kv', id: 'participant-meta' },
      h('dt', {}, 'Cohort'), h('dd', {}, cohort ? h('a', { href: link('s', studyId, 'c', cohort.id) }, cohort.name) : 'none'),
      h('dt', {}, 'Handedness'), h('dd', {}, p.handedness || '—'),
      h('dt', {}, 'Sex · age band'), h('dd', {}, `${p.sex || '—'} · ${p.age_band || '—'}`),
      h('dt', {}, 'Diagnosis · affected side'), h('dd', { id: 'participant-diagnosis' }, `${p.diagnosis || '—'} · ${p.affected_side || '—'}`),
      p.attributes && Object.keys(p.attributes).length
        ? [h('dt', {}, 'Attributes'), h('dd', { id: 'participant-attributes' }, Object.entries(p.attributes).map(([k, v]) => `${k}: ${v}`).join(' · '))]
        : null,
      p.notes ? [h('dt', {}, 'Notes'), h('dd', {}, p.notes)] : null),
    can(who, studyId, 'uploader') ? h('p', {}, h('a', { class: 'btn', href: link('s', studyId, 'upload', { participant: pid }) }, 'Upload recordings for this participant')) : null,
  ];

  const clustered = (level) => summary.uncertainty?.levels?.find((u) => u.level_deg === level) ?? null;

  // Pooled summary (from the server's statistics).
  let pooled;
  if (summary.missing) {
    pooled = notice('warn', `The server has no participant summary endpoint (${summary.missing}).`);
  } else {
    pooled = [
      h('p', { id: 'pooled-totals' }, `${fmtInt(summary.recordings)} analysed recording${summary.recordings === 1 ? '' : 's'}, ${fmtHours(summary.walking_s)} of walking.`),
      h('div', { class: 'table-wrap' }, table([
        { label: 'Level', cell: (l) => `${l.level_deg}°` },
        { label: 'Left (L)', class: 'num c-left', cell: (l) => h('span', { class: 'count-left' }, fmtInt(l.left)) },
        { label: 'Right (R)', class: 'num c-right', cell: (l) => h('span', { class: 'count-right' }, fmtInt(l.right)) },
        { label: 'LI', class: 'num', cell: (l) => h('span', { class: 'li' }, fmtLI(l.laterality_index)) },
        { label: 'Lean', cell: (l) => liLean(l.laterality_index) },
        { label: 'Binomial p (two-sided)', class: 'num', cell: (l) => h('span', { class: 'binomial-p' }, fmtP(l.binomial_p)) },
        { label: 'LI 95 % CI (bouts within days)', class: 'num', cell: (l) => {
          const ci = clustered(l.level_deg)?.li_ci_bootstrap;
          return h('span', { class: 'li-ci' }, ci ? `[${fmtLI(ci.lower)}, ${fmtLI(ci.upper)}]` : '—');
        } },
        { label: 'Overdispersion φ', class: 'num', cell: (l) => h('span', { class: 'phi' }, fmtNum(clustered(l.level_deg)?.overdispersion?.phi ?? null, 2)) },
        { label: 'Quasi-binomial p', class: 'num', cell: (l) => h('span', { class: 'quasi-p' }, fmtP(clustered(l.level_deg)?.p_value ?? null)) },
        { label: 'Left / walking h', class: 'num c-left', cell: (l) => fmtNum(l.left_per_hour, 1) },
        { label: 'Right / walking h', class: 'num c-right', cell: (l) => fmtNum(l.right_per_hour, 1) },
      ], summary.levels, { id: 'pooled-table' })),
      h('p', { class: 'muted small' }, 'Counts of all recordings summed per level; LI = (R − L)/(R + L) of the sums; p of the exact binomial test of R against L with p = ½. ',
        'Turns come in walking bouts: the CI resamples whole bouts within each day (2000 resamples, fixed seed); φ > 1 means bouts differ more than coin flips, and the quasi-binomial p widens the binomial test by √φ.'),
      dayTable(summary.uncertainty),
    ];
  }

  // Per-recording rows.
  const cell = (r, level, what) => {
    const c = r.counts?.[String(level)];
    if (!c) return '—';
    return what === 'li' ? fmtLI(c.laterality_index) : fmtInt(c[what]);
  };
  const perRecording = rows.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Recording', cell: (r) => h('a', { href: link('s', studyId, 'r', r.rec.id) }, recordingName(r.rec)) },
        { label: 'Start', cell: (r) => fmtInstant(r.rec.start_time) },
        { label: 'Walking', class: 'num', cell: (r) => (r.result ? fmtDuration(r.result.walking_s) : h('span', { class: 'muted' }, 'not analysed')) },
        ...LEVELS.flatMap((l) => [
          { label: `${l}° L`, class: 'num c-left', cell: (r) => cell(r, l, 'left') },
          { label: `${l}° R`, class: 'num c-right', cell: (r) => cell(r, l, 'right') },
          { label: `${l}° LI`, class: 'num', cell: (r) => cell(r, l, 'li') },
        ]),
      ], rows, { id: 'recordings-table' }))
    : h('p', { class: 'muted' }, 'No recording yet.');

  // LI per day, one level at a time.
  const daily = h('div', { id: 'daily' });
  const levelSel = h('select', { id: 'daily-level' }, LEVELS.map((l) => h('option', { value: String(l) }, `${l}°`)));
  const analysed = rows.filter((r) => r.counts).map((r) => ({ start_time: r.rec.start_time, uploaded_at: r.rec.uploaded_at, counts: r.counts }));
  const drawDaily = () => {
    const level = Number(levelSel.value);
    const days = liPerDay(analysed, level);
    mount(daily, days.length
      ? [liPerDayPlot(days, { level }),
        h('div', { class: 'table-wrap' }, table([
          { label: 'Day', cell: (d) => d.day },
          { label: 'Recordings', class: 'num', cell: (d) => fmtInt(d.recordings) },
          { label: 'Left (L)', class: 'num c-left', cell: (d) => fmtInt(d.left) },
          { label: 'Right (R)', class: 'num c-right', cell: (d) => fmtInt(d.right) },
          { label: 'LI', class: 'num', cell: (d) => fmtLI(d.li) },
        ], days, { id: 'daily-table' })),
        days.some((d) => d.byUpload) ? h('p', { class: 'muted small' }, 'Days marked “(upload)” belong to recordings without a start time in the file; their upload day is used.') : null]
      : h('p', { class: 'muted' }, 'No analysed recording yet.'));
  };
  levelSel.addEventListener('change', drawDaily);
  drawDaily();

  mount(el, ...head,
    h('h2', {}, 'Pooled over all recordings'), pooled,
    h('h2', {}, 'Recordings'), perRecording,
    h('h2', {}, 'Laterality index per day'),
    h('div', { class: 'form-row' }, h('label', {}, 'Level', levelSel)),
    h('p', { class: 'muted small' }, 'Each recording counts on the day it starts; counts of a day are summed before the LI is taken.'),
    daily);
}

// The server's day-to-day LIs at 90° (the days the test–retest statistics use are marked).
function dayTable(u) {
  const at90 = u?.levels?.find((l) => l.level_deg === 90);
  if (!at90 || !at90.days.length) return null;
  return [
    h('h3', {}, 'LI per day at 90° (server)'),
    h('div', { class: 'table-wrap' }, table([
      { label: 'Day', cell: (d) => d.day },
      { label: 'Walking', class: 'num', cell: (d) => fmtDuration(d.walking_s) },
      { label: 'Left (L)', class: 'num c-left', cell: (d) => fmtInt(d.left) },
      { label: 'Right (R)', class: 'num c-right', cell: (d) => fmtInt(d.right) },
      { label: 'LI', class: 'num', cell: (d) => fmtLI(d.laterality_index) },
      { label: 'Used', cell: (d) => (d.included ? 'yes' : h('span', { class: 'muted' }, 'no')) },
    ], at90.days, { id: 'server-days-table' })),
    h('p', { class: 'muted small' }, `A day is used for the day-to-day statistics when the participant walked at least ${fmtDuration(u.min_walking_s_per_day)} and turned.`),
  ];
}
