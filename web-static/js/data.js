// Loading helpers shared by the pages: a study's lists, and per-recording result rows.

import { get, listAll, seg } from './api.js';

/** Runs `fn` over `items` with at most `limit` requests in flight; keeps the order. */
export async function mapLimit(items, limit, fn) {
  const out = new Array(items.length);
  let next = 0;
  async function worker() {
    while (next < items.length) {
      const i = next++;
      out[i] = await fn(items[i], i);
    }
  }
  await Promise.all(Array.from({ length: Math.min(limit, items.length) }, worker));
  return out;
}

/** Requests in flight at once when a page loads one row per recording. */
export const PARALLEL_REQUESTS = 6;

/** The study with its cohorts, participants and devices. */
export async function loadStudy(studyId) {
  const s = seg(studyId);
  const [study, cohorts, participants, devices] = await Promise.all([
    get(`/api/v1/studies/${s}`),
    listAll(`/api/v1/studies/${s}/cohorts`),
    listAll(`/api/v1/studies/${s}/participants`),
    listAll(`/api/v1/studies/${s}/devices`),
  ]);
  const cohortById = new Map(cohorts.map((c) => [c.id, c]));
  const participantById = new Map(participants.map((p) => [p.id, p]));
  const deviceById = new Map(devices.map((d) => [d.id, d]));
  return { study, cohorts, participants, devices, cohortById, participantById, deviceById };
}

/** The newest result row of a recording (provenance, walking_s, calibration), or null. */
export async function latestResult(recordingId) {
  const rows = await get(`/api/v1/recordings/${seg(recordingId)}/results`);
  return rows.length ? rows[0] : null;
}

/**
 * Counts per level of a result, through its job (`GET /jobs/{id}` carries the counts; the
 * results list does not). Returns {counts, walking_s} or null.
 */
export async function resultCounts(row) {
  if (!row) return null;
  const job = await get(`/api/v1/jobs/${seg(row.job_id)}`);
  return job.result ? { counts: job.result.counts, walking_s: job.result.walking_s } : null;
}

/** Jobs of a study in the given states (newest first as the server lists them). */
export async function jobsIn(studyId, states) {
  const lists = await Promise.all(states.map((st) => listAll(`/api/v1/studies/${seg(studyId)}/jobs?state=${st}`)));
  return lists.flat();
}

/** The display name of a recording: its file name, else its id. */
export function recordingName(r) {
  return r.file_name || r.id;
}
