// LI per day of a participant: the counts of the recordings that start on a day are summed per
// level, then LI = (R − L)/(R + L) of the sums (every turn weighs the same, as in the server's
// pooled summary). A recording is assigned to the calendar day of its start time as written in
// the file (UTC as stored); a recording without a start time to its upload day, marked as such.
// Pure (unit-tested in tests/browser/unit/daily.test.mjs).

import { dateOf, lateralityIndex } from './format.js';

/**
 * rows: [{start_time?, uploaded_at, counts: {"90": {left, right}, …}}] (rows without counts
 * are skipped). Returns [{day, byUpload, recordings, left, right, li}] ascending by day, for
 * `level` (degrees).
 */
export function liPerDay(rows, level) {
  const days = new Map();
  for (const r of rows) {
    const c = r.counts?.[String(level)];
    if (!c) continue;
    const day = dateOf(r.start_time) || dateOf(r.uploaded_at);
    if (!day) continue;
    const byUpload = !dateOf(r.start_time);
    const key = `${day}${byUpload ? ' (upload)' : ''}`;
    const d = days.get(key) || { day: key, byUpload, recordings: 0, left: 0, right: 0 };
    d.recordings += 1;
    d.left += c.left;
    d.right += c.right;
    days.set(key, d);
  }
  return [...days.values()]
    .sort((a, b) => a.day.localeCompare(b.day))
    .map((d) => ({ ...d, li: lateralityIndex(d.left, d.right) }));
}
