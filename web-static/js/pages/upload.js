// Upload: choose participant and device, drop one or many files (CSV, CSV.gz, CWA); each file
// shows its upload progress (XMLHttpRequest upload events), then its analysis job's progress
// until the result is ready. A duplicate (same bytes already in the study) is shown as such; the
// same bytes for another participant or device are refused by the server (409) and shown with
// the recording and participant that have them.

import { me, uploadFile, waitForJob, seg } from '../api.js';
import { badge, h, mount, notice } from '../dom.js';
import { loadStudy } from '../data.js';
import { fmtBytes, fmtLI } from '../format.js';
import { link } from '../router.js';
import { jobStateBadge, progressBar } from '../widgets.js';
import { isRetrying, retryText } from '../jobs.js';
import { can, roleIn } from '../roles.js';

/** File name endings the server reads (by content, these names only help the picker). */
export const ACCEPT = '.csv,.gz,.zst,.cwa,.CWA';

/** Orientation methods offered; '' lets the server choose (MARG when the magnetometer passed). */
const METHODS = [
  ['', 'automatic (MARG when the magnetometer calibration passed, else IMU)'],
  ['imu', 'IMU (accelerometer + gyroscope)'],
  ['marg', 'MARG (with magnetometer)'],
  ['raw', 'raw gyroscope integration'],
  ['mag', 'magnetometer heading only'],
];

/**
 * This tab's uploads per study: {rows, queue, busy}. They go on when the page is left (only
 * closing or reloading the tab stops them), and coming back shows their rows again.
 */
const sessions = new Map();
/** Files queued or being sent, in every study. */
let unsent = 0;

// Closing or reloading the tab would drop the files not sent yet: the browser asks first.
window.addEventListener('beforeunload', (e) => {
  if (unsent > 0) {
    e.preventDefault();
    e.returnValue = '';
  }
});

export async function render(el, ctx) {
  const studyId = ctx.params.study;
  const [{ study, participants, devices, cohortById, participantById }, who] = await Promise.all([loadStudy(studyId), me()]);
  if (!can(who, studyId, 'uploader')) {
    mount(el, h('h1', {}, `Upload · ${study.name}`),
      notice('info', `This token may only view this study (role: ${roleIn(who, studyId) || 'none'}); uploading needs the uploader or admin role.`));
    return;
  }
  if (!participants.length) {
    mount(el, h('h1', {}, `Upload · ${study.name}`),
      notice('info', 'Add a participant first (', h('a', { href: link('s', studyId) }, 'study overview'), ' → “Add cohorts and participants”).'));
    return;
  }
  const pSel = h('select', { id: 'upload-participant', required: true },
    participants.map((p) => h('option', { value: p.id, selected: p.id === ctx.query.participant },
      p.cohort_id ? `${p.code} (${cohortById.get(p.cohort_id)?.name || ''})` : p.code)));
  const dSel = h('select', { id: 'upload-device' },
    h('option', { value: '' }, '(the device whose serial the file reports)'),
    devices.map((d) => h('option', { value: d.id }, d.model ? `${d.serial} — ${d.model}` : d.serial)));
  if (devices.length === 1) dSel.value = devices[0].id;
  const mSel = h('select', { id: 'upload-method' }, METHODS.map(([v, label]) => h('option', { value: v }, label)));

  const input = h('input', { type: 'file', id: 'upload-files', multiple: true, accept: ACCEPT, class: 'visually-hidden' });
  if (!sessions.has(studyId)) sessions.set(studyId, { rows: h('tbody', {}), queue: [], busy: false });
  const session = sessions.get(studyId);
  const { rows } = session;
  const list = h('div', { class: 'table-wrap' }, h('table', { class: 'filelist', id: 'upload-list' },
    h('thead', {}, h('tr', {}, ['File', 'Size', 'Upload', 'Analysis', 'Status'].map((t) => h('th', { scope: 'col' }, t)))), rows));
  const drop = h('div', { class: 'dropzone', id: 'dropzone' },
    h('p', {}, h('strong', {}, 'Drop recordings here'), ' — CSV, CSV.gz, CWA; one or many files.'),
    h('p', {}, h('label', { class: 'inline file-pick' }, h('span', { class: 'btn' }, 'Choose files…'), input)));
  drop.addEventListener('dragover', (e) => {
    e.preventDefault();
    drop.classList.add('over');
  });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    enqueue([...e.dataTransfer.files]);
  });
  input.addEventListener('change', () => {
    enqueue([...input.files]);
    input.value = '';
  });

  // Files go up one at a time (the server streams each to disk; two at once would only split
  // the bandwidth), while the analysis jobs of earlier files already run.
  function enqueue(files) {
    for (const file of files) {
      const item = makeRow(file, {
        participant: pSel.value,
        device: dSel.value,
        method: mSel.value,
      });
      rows.appendChild(item.row);
      session.queue.push(item);
      unsent += 1;
    }
    pump();
  }

  async function pump() {
    if (session.busy) return;
    session.busy = true;
    while (session.queue.length) {
      const item = session.queue.shift();
      try {
        await send(item);
      } finally {
        unsent -= 1;
      }
    }
    session.busy = false;
  }

  function makeRow(file, opts) {
    const up = progressBar(0);
    const job = progressBar(0, 'job');
    const status = h('td', { class: 'status', 'aria-live': 'polite' }, badge('waiting'));
    const row = h('tr', { dataset: { file: file.name } },
      h('td', { class: 'mono' }, file.name), h('td', { class: 'num' }, fmtBytes(file.size)),
      h('td', {}, up), h('td', {}, job), status);
    return { file, opts, row, up, job, status };
  }

  function setBar(bar, fraction) {
    const pct = Math.round(Math.max(0, Math.min(1, fraction)) * 100);
    bar.setAttribute('aria-valuenow', pct);
    bar.title = `${pct} %`;
    bar.firstChild.style.width = `${pct}%`;
  }

  async function send(item) {
    const { file, opts } = item;
    const q = new URLSearchParams({ file_name: file.name });
    if (opts.device) q.set('device', opts.device);
    if (opts.method) q.set('method', opts.method);
    const url = `/api/v1/studies/${seg(studyId)}/participants/${seg(opts.participant)}/recordings?${q}`;
    mount(item.status, badge('uploading', 'run'));
    let res;
    try {
      res = await uploadFile('PUT', url, file, {
        onProgress: (loaded, total) => {
          setBar(item.up, total ? loaded / total : 0);
          item.row.dataset.uploadedBytes = loaded; // what the browser reported sending
        },
      });
    } catch (e) {
      item.up.classList.add('failed');
      if (e.status === 409) {
        // The same bytes belong to another participant (or device): a mix-up to see at once.
        item.row.dataset.duplicate = 'true';
        mount(item.status, badge('duplicate', 'warn'), ' ', h('span', { class: 'dup-note' }, e.detail || e.message));
        return;
      }
      mount(item.status, badge('rejected', 'err'), ' ', h('span', { class: 'upload-error' }, e.detail || e.message),
        e.issues?.length ? h('ul', { class: 'small' }, e.issues.slice(0, 5).map((i) => h('li', {}, issueText(i)))) : null);
      return;
    }
    setBar(item.up, 1);
    const { recording, job, duplicate } = res.body;
    const recLink = h('a', { href: link('s', studyId, 'r', recording.id) }, 'open recording');
    if (duplicate) {
      const owner = participantById.get(recording.participant_id)?.code || recording.participant_id;
      item.row.dataset.duplicate = 'true';
      mount(item.status, badge('duplicate', 'warn'), ' ',
        h('span', { class: 'dup-note' }, `already uploaded as recording ${recording.id}`,
          recording.participant_id !== opts.participant ? ` of participant ${owner}` : '', ` (${recording.file_name || 'no name'}) — `), recLink);
      if (job) setBar(item.job, job.progress || (job.state === 'succeeded' ? 1 : 0));
      return;
    }
    item.row.dataset.recording = recording.id;
    if (!job) {
      mount(item.status, badge('stored', 'ok'), ' ', recLink);
      return;
    }
    item.row.dataset.job = job.id;
    mount(item.status, jobStateBadge(job.state));
    // Follow the job without blocking the next upload.
    waitForJob(job.id, {
      onUpdate: (j) => {
        setBar(item.job, j.state === 'succeeded' ? 1 : j.progress || 0);
        mount(item.status, jobStateBadge(j.state), j.state === 'running' ? ` ${Math.round((j.progress || 0) * 100)} %` : '',
          isRetrying(j) ? [' ', badge('retrying', 'warn'), ' ', h('span', { class: 'job-error' }, retryText(j))] : null);
      },
    }).then((j) => {
      item.row.dataset.state = j.state;
      if (j.state === 'succeeded') {
        const c = j.result?.counts?.['90'];
        mount(item.status, jobStateBadge(j.state), ' ',
          c ? h('span', { class: 'small' }, '90°: ', h('span', { class: 'c-left' }, `L ${c.left}`), ' / ', h('span', { class: 'c-right' }, `R ${c.right}`), ` (LI ${fmtLI(c.laterality_index)}) `) : null,
          recLink);
      } else {
        item.job.classList.add('failed');
        mount(item.status, jobStateBadge(j.state), ' ', h('span', { class: 'job-error' }, j.error || 'the analysis failed'), ' ', recLink);
      }
    }).catch((e) => {
      mount(item.status, badge('unknown', 'err'), ` ${e.message}`);
    });
  }

  mount(el,
    h('h1', {}, `Upload · ${study.name}`),
    h('form', { class: 'panel', onsubmit: (e) => e.preventDefault() },
      h('div', { class: 'form-row' },
        h('label', {}, 'Participant', pSel),
        h('label', {}, 'Device', dSel),
        h('label', {}, 'Orientation method', mSel)),
      h('p', { class: 'muted small' }, 'The choice applies to the files dropped next. The same bytes uploaded twice are stored once: the second upload shows the existing recording. ',
        'Uploads go on while you look at other pages of this tab (their rows are here when you come back); closing or reloading the tab stops them.')),
    drop,
    list);
}

function issueText(i) {
  const where = [i.file, i.line ? `line ${i.line}` : null, i.field, i.byte_offset !== undefined ? `byte ${i.byte_offset}` : null].filter(Boolean).join(', ');
  return `${where}: ${i.reason}`;
}
