// Cohort view: per level each participant's LI as a dot with the cohort's mean and 95 % CI and
// the Wilcoxon signed-rank test of LI against 0; optional comparison with a second cohort
// (Wilcoxon rank-sum / Mann–Whitney U); CSV exports.

import { ApiError, download, get, listAll, saveBlob, seg } from '../api.js';
import { h, mount, notice, table } from '../dom.js';
import { fmtDuration, fmtHours, fmtInt, fmtLI, fmtNum, fmtP, fmtPercent } from '../format.js';
import { toCsv } from '../csv.js';
import { link } from '../router.js';
import { dotPlot } from '../charts/dots.js';

const METHOD_TEXT = {
  exact: 'exact',
  exact_conditional: 'exact (conditional on ties)',
  asymptotic: 'normal approximation',
};

async function summaryOf(studyId, cohortId) {
  return get(`/api/v1/studies/${seg(studyId)}/cohorts/${seg(cohortId)}/summary`);
}

/** A file-name-safe version of a cohort name. */
const safe = (name) => name.replace(/[^\w.-]+/g, '_');

const liAt = (ps, level) => ps.levels.find((l) => l.level_deg === level)?.laterality_index ?? null;

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const cohortId = ctx.params.cohort;
  const vs = ctx.query.vs || '';
  const s = seg(studyId);
  const [cohorts, study] = await Promise.all([listAll(`/api/v1/studies/${s}/cohorts`), get(`/api/v1/studies/${s}`)]);
  const cohort = cohorts.find((c) => c.id === cohortId);
  if (!cohort) throw new ApiError(404, 'Not found', `cohort '${cohortId}' is not in this study`);
  let sum;
  try {
    sum = await summaryOf(studyId, cohortId);
  } catch (e) {
    if (e instanceof ApiError && e.status === 404) {
      mount(el, h('h1', {}, `Cohort ${cohort.name}`), notice('warn', `The server has no cohort summary endpoint (${e.detail || e.title}).`));
      return;
    }
    throw e;
  }
  const other = vs ? cohorts.find((c) => c.id === vs) : null;
  const [sumB, cmp] = other
    ? await Promise.all([summaryOf(studyId, other.id), get(`/api/v1/studies/${s}/compare?a=${encodeURIComponent(cohortId)}&b=${encodeURIComponent(other.id)}`)])
    : [null, null];

  const levels = sum.levels.map((l) => l.level_deg);
  const hrefOf = (p) => link('s', studyId, 'p', p.participant_id);
  const pointsOf = (ps, level) => ps.participant_summaries.map((p) => ({ li: liAt(p, level), label: p.code, href: hrefOf(p) }));

  // Dot plot: one row per level (two groups when comparing).
  const rows = sum.levels.map((l) => {
    const groups = [{ name: cohort.name, points: pointsOf(sum, l.level_deg), mean: l.mean_li, ci: l.mean_li_ci }];
    if (sumB) {
      const lb = sumB.levels.find((x) => x.level_deg === l.level_deg);
      groups.push({ name: other.name, points: pointsOf(sumB, l.level_deg), mean: lb?.mean_li ?? null, ci: lb?.mean_li_ci ?? null });
    }
    return { label: `${l.level_deg}°`, level: l.level_deg, groups };
  });
  const plot = sum.participants
    ? h('figure', { class: 'chart-box', id: 'cohort-dots', style: { margin: '0.6rem 0' } },
        dotPlot(rows, { title: `LI per participant, ${cohort.name}${other ? ` vs ${other.name}` : ''}` }),
        h('figcaption', { class: 'muted small' }, 'Each dot is a participant’s pooled LI at that level (hover for the code; click to open). The thick bar is the cohort mean, the whisker its 95 % t interval.',
          other ? ` ● ${cohort.name}, ■ ${other.name}.` : ''))
    : notice('info', 'No participant of this cohort has an analysed recording yet.');

  // Per-level statistics.
  const statsTable = h('div', { class: 'table-wrap' }, table([
    { label: 'Level', cell: (l) => `${l.level_deg}°` },
    { label: 'n (with turns)', class: 'num', cell: (l) => `${l.n}${l.n_without_turns ? ` (+${l.n_without_turns} without)` : ''}` },
    { label: 'Mean LI [95 % CI]', class: 'num', cell: (l) => h('span', { class: 'mean-li' }, `${fmtLI(l.mean_li)}${l.mean_li_ci ? ` [${fmtLI(l.mean_li_ci.lower)}, ${fmtLI(l.mean_li_ci.upper)}]` : ''}`) },
    { label: 'Median LI [95 % CI]', class: 'num', cell: (l) => `${fmtLI(l.median_li)}${l.median_li_ci ? ` [${fmtLI(l.median_li_ci.lower)}, ${fmtLI(l.median_li_ci.upper)}]` : ''}` },
    { label: 'SD', class: 'num', cell: (l) => fmtNum(l.sd_li, 2) },
    { label: 'Left-biased (LI < 0)', class: 'num c-left', cell: (l) => fmtPercent(l.share_left_biased) },
    { label: 'Wilcoxon signed-rank vs 0', cell: (l) => (l.wilcoxon
      ? h('span', { class: 'wilcoxon' }, `W = ${fmtNum(l.wilcoxon.statistic, 1)}${l.wilcoxon.z !== null && l.wilcoxon.z !== undefined ? `, z = ${fmtNum(l.wilcoxon.z, 2)}` : ''}, p = ${fmtP(l.wilcoxon.p_value)} (${METHOD_TEXT[l.wilcoxon.method] || l.wilcoxon.method})`)
      : '—') },
  ], sum.levels, { id: 'cohort-stats' }));

  // Is the bias a trait? Reliability of the day LIs, and the random-effects estimate.
  const rel = sum.reliability?.levels ?? [];
  const iccText = (i) => (i ? `${fmtNum(i.icc, 2)} [${fmtNum(i.lower, 2)}, ${fmtNum(i.upper, 2)}]` : '—');
  const reliabilityTable = rel.length
    ? [
        h('div', { class: 'table-wrap' }, table([
          { label: 'Level', cell: (l) => `${l.level_deg}°` },
          { label: 'ICC(2,1) of day LIs [95 % CI]', class: 'num', cell: (l) => h('span', { class: 'icc2' }, iccText(l.icc_days?.icc2_1)) },
          { label: 'ICC(3,1) [95 % CI]', class: 'num', cell: (l) => iccText(l.icc_days?.icc3_1) },
          { label: 'Participants × days', class: 'num', cell: (l) => (l.icc_days ? `${l.icc_days.n} × ${l.icc_days.k}` : '—') },
          { label: 'Split-half (Spearman–Brown)', class: 'num', cell: (l) => (l.split_half ? `${fmtNum(l.split_half.spearman_brown, 2)} (n = ${l.split_half.n})` : '—') },
          { label: 'Random-effects LI [95 % CI]', class: 'num', cell: (l) => h('span', { class: 're-li' }, l.random_effects ? `${fmtLI(l.random_effects.laterality_index)} [${fmtLI(l.random_effects.li_lower)}, ${fmtLI(l.random_effects.li_upper)}]` : '—') },
        ], rel, { id: 'cohort-reliability' })),
        h('p', { class: 'muted small' }, `ICC of the participants’ day LIs (days with at least ${fmtDuration(sum.reliability.min_walking_s_per_day)} of walking); split-half: odd against even walking bouts; random effects: DerSimonian–Laird pooling of the participants’ log-odds of turning right.`),
      ]
    : null;

  // Participants × levels.
  const partTable = h('div', { class: 'table-wrap' }, table([
    { label: 'Participant', cell: (p) => h('a', { href: hrefOf(p) }, p.code) },
    { label: 'Recordings', class: 'num', cell: (p) => fmtInt(p.recordings) },
    { label: 'Walking', class: 'num', cell: (p) => fmtHours(p.walking_s) },
    ...levels.map((lv) => ({ label: `LI ${lv}°`, class: 'num', cell: (p) => h('span', { class: 'li', dataset: { level: String(lv) } }, fmtLI(liAt(p, lv))) })),
  ], sum.participant_summaries, { id: 'cohort-participants' }));
  partTable.querySelectorAll('tbody tr').forEach((tr, i) => { tr.dataset.code = sum.participant_summaries[i].code; });

  // Comparison.
  const vsSel = h('select', { id: 'compare-with' }, h('option', { value: '' }, '(none)'),
    cohorts.filter((c) => c.id !== cohortId).map((c) => h('option', { value: c.id, selected: c.id === vs }, c.name)));
  vsSel.addEventListener('change', () => {
    location.hash = link('s', studyId, 'c', cohortId, vsSel.value ? { vs: vsSel.value } : {});
  });
  let compareBox = null;
  if (cmp) {
    compareBox = h('div', { class: 'table-wrap' }, table([
      { label: 'Level', cell: (l) => `${l.level_deg}°` },
      { label: `n ${cohort.name}`, class: 'num', cell: (l) => fmtInt(l.n_a) },
      { label: `n ${other.name}`, class: 'num', cell: (l) => fmtInt(l.n_b) },
      { label: `Median LI ${cohort.name}`, class: 'num', cell: (l) => fmtLI(l.median_li_a) },
      { label: `Median LI ${other.name}`, class: 'num', cell: (l) => fmtLI(l.median_li_b) },
      { label: 'Rank-sum (Mann–Whitney U)', cell: (l) => (l.mann_whitney
        ? h('span', { class: 'mann-whitney' }, `U = ${fmtNum(l.mann_whitney.u_x, 1)}${l.mann_whitney.z !== null && l.mann_whitney.z !== undefined ? `, z = ${fmtNum(l.mann_whitney.z, 2)}` : ''}, p = ${fmtP(l.mann_whitney.p_value)} (${METHOD_TEXT[l.mann_whitney.method] || l.mann_whitney.method})`)
        : '—') },
    ], cmp.levels, { id: 'compare-table' }));
  }

  // Exports.
  const exportMsg = h('div', { 'aria-live': 'polite' });
  const guard = (fn) => async () => {
    try {
      await fn();
    } catch (e) {
      mount(exportMsg, notice('error', e.message));
    }
  };
  const cohortCsv = () => {
    const header = ['cohort', 'participant_code', 'recordings', 'walking_hours', ...levels.flatMap((l) => [`left_${l}`, `right_${l}`, `li_${l}`, `binomial_p_${l}`])];
    const body = sum.participant_summaries.map((p) => [cohort.name, p.code, p.recordings, p.walking_hours,
      ...levels.flatMap((lv) => {
        const x = p.levels.find((q) => q.level_deg === lv);
        return [x?.left, x?.right, x?.laterality_index, x?.binomial_p];
      })]);
    saveBlob(new Blob([toCsv(header, body)], { type: 'text/csv' }), `cohort-${safe(cohort.name)}-participants.csv`);
  };
  const statsCsv = () => {
    const header = ['cohort', 'level_deg', 'n', 'n_without_turns', 'mean_li', 'mean_li_ci_lower', 'mean_li_ci_upper', 'median_li',
      'median_li_ci_lower', 'median_li_ci_upper', 'sd_li', 'share_left_biased', 'wilcoxon_statistic', 'wilcoxon_z', 'wilcoxon_p', 'wilcoxon_method'];
    const body = sum.levels.map((l) => [cohort.name, l.level_deg, l.n, l.n_without_turns, l.mean_li, l.mean_li_ci?.lower, l.mean_li_ci?.upper,
      l.median_li, l.median_li_ci?.lower, l.median_li_ci?.upper, l.sd_li, l.share_left_biased,
      l.wilcoxon?.statistic, l.wilcoxon?.z, l.wilcoxon?.p_value, l.wilcoxon?.method]);
    saveBlob(new Blob([toCsv(header, body)], { type: 'text/csv' }), `cohort-${safe(cohort.name)}-statistics.csv`);
  };
  const exports = h('div', { class: 'actions', id: 'exports' },
    h('button', { type: 'button', id: 'export-cohort', onclick: guard(cohortCsv) }, 'This cohort’s participants (CSV)'),
    h('button', { type: 'button', id: 'export-stats', onclick: guard(statsCsv) }, 'This cohort’s statistics (CSV)'),
    h('button', { type: 'button', id: 'export-summary', onclick: guard(() => download(`/api/v1/studies/${s}/export/summary.csv`, 'summary.csv')) }, 'All participants’ summaries (CSV)'),
    h('button', { type: 'button', id: 'export-days', onclick: guard(() => download(`/api/v1/studies/${s}/export/days.csv`, 'days.csv')) }, 'LI per participant and day (CSV)'),
    h('button', { type: 'button', id: 'export-reliability', onclick: guard(() => download(`/api/v1/studies/${s}/export/reliability.csv`, 'reliability.csv')) }, 'Reliability per cohort (CSV)'),
    h('button', { type: 'button', id: 'export-turns', onclick: guard(() => download(`/api/v1/studies/${s}/export/turns.csv`, 'turns.csv')) }, 'All turn events (CSV)'));

  mount(el,
    h('h1', {}, `Cohort ${cohort.name}`),
    h('p', { class: 'muted' }, `${study.name} · ${fmtInt(sum.participants)} participant${sum.participants === 1 ? '' : 's'} with analysed recordings`, cohort.description ? ` · ${cohort.description}` : ''),
    h('div', { class: 'form-row' }, h('label', {}, 'Compare with cohort', vsSel)),
    h('h2', {}, 'Laterality index per participant'), plot,
    h('h2', {}, other ? `${cohort.name} vs ${other.name}` : 'Per-level statistics'),
    compareBox,
    other ? h('h3', {}, `${cohort.name} alone`) : null,
    statsTable,
    reliabilityTable ? h('h2', {}, 'Reliability') : null, reliabilityTable,
    h('h2', {}, 'Participants'), partTable,
    h('h2', {}, 'Export'), exports, exportMsg);
}
