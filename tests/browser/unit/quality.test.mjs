// Data-quality warnings (web-static/js/quality.js) and LI per day (daily.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { recordingWarnings, deviceWarnings, groupByKind, SHORT_WALKING_S, walkingLimitS } from '../../../web-static/js/quality.js';
import { liPerDay } from '../../../web-static/js/daily.js';

const rec = { recording_id: 're_1', participant_code: 'P01', file_name: 'a.csv' };

test('missing vs stale calibration is told by whether a profile was used', () => {
  const missing = recordingWarnings(rec, { walking_s: 1e5, calibration_profile_id: null, calibration_warning: 'no calibration profile for this device' });
  assert.deepEqual(missing.map((w) => w.kind), ['calibration_missing']);
  const stale = recordingWarnings(rec, { walking_s: 1e5, calibration_profile_id: 'cp_1', calibration_warning: 'is 40 days older' });
  assert.deepEqual(stale.map((w) => w.kind), ['calibration_stale']);
  assert.deepEqual(recordingWarnings(rec, { walking_s: 1e5, calibration_profile_id: 'cp_1', calibration_warning: null }), []);
});

test('short walking time and reader warnings', () => {
  const w = recordingWarnings(rec, {
    walking_s: SHORT_WALKING_S - 1,
    calibration_warning: null,
    warnings: [
      { kind: 'magnetometer_unreliable', message: 'mean field 20 µT' },
      { kind: 'calibration', message: 'duplicate of calibration_warning' },
      { kind: 'gap', message: '3 s gap' },
    ],
  });
  assert.deepEqual(w.map((x) => x.kind), ['short_walking', 'magnetometer_unreliable', 'input']);
  assert.equal(w[0].participant_code, 'P01');
});

test('the short-walking limit is the one the analysis ran with, as in its report', () => {
  const kinds = (r) => recordingWarnings(rec, { calibration_warning: null, ...r }).map((w) => w.kind);
  // No parameters: the pipeline's default, 15 min (the report's min_walking_s_for_laterality).
  assert.equal(SHORT_WALKING_S, 900);
  assert.deepEqual(kinds({ walking_s: 899 }), ['short_walking']);
  assert.deepEqual(kinds({ walking_s: 900 }), []);
  // A result row's params_json with its own limit: flagged below it, not below the default.
  const params_json = JSON.stringify({ ambulation: 'on', ambulation_params: { min_walking_s_for_laterality: 3600 } });
  assert.equal(walkingLimitS({ params_json }), 3600);
  assert.deepEqual(kinds({ walking_s: 1800, params_json }), ['short_walking']);
  assert.match(recordingWarnings(rec, { walking_s: 1800, params_json })[0].message, /30\.0 min of walking \(less than the analysis's 60 min\)/);
  assert.deepEqual(kinds({ walking_s: 1800, params_json: JSON.stringify({ ambulation_params: { min_walking_s_for_laterality: 600 } }) }), []);
  // Counted over all data: no walking-time flag.
  assert.equal(walkingLimitS({ params_json: JSON.stringify({ ambulation: 'off' }) }), null);
  assert.deepEqual(kinds({ walking_s: 0, params_json: JSON.stringify({ ambulation: 'off' }) }), []);
  // Unreadable parameters fall back to the default.
  assert.equal(walkingLimitS({ params_json: '{not json' }), 900);
});

test('devices without profiles, grouping in a fixed order', () => {
  const dw = deviceWarnings([{ id: 'de_1', serial: 'S1', profiles: 0 }, { id: 'de_2', serial: 'S2', profiles: 2 }]);
  assert.equal(dw.length, 1);
  assert.match(dw[0].message, /S1/);
  const groups = groupByKind([{ kind: 'short_walking' }, { kind: 'calibration_missing' }, { kind: 'short_walking' }]);
  assert.deepEqual(groups.map((g) => [g.kind, g.items.length]), [['calibration_missing', 1], ['short_walking', 2]]);
});

test('LI per day sums counts of the day before taking the LI', () => {
  const rows = [
    { start_time: '2026-11-01T08:00:00Z', counts: { 90: { left: 10, right: 0 } } },
    { start_time: '2026-11-01T20:00:00Z', counts: { 90: { left: 0, right: 30 } } },
    { start_time: '2026-11-02T08:00:00Z', counts: { 90: { left: 5, right: 5 } } },
    { start_time: null, uploaded_at: '2026-12-01T10:00:00Z', counts: { 90: { left: 1, right: 0 } } },
    { start_time: '2026-11-03T08:00:00Z', counts: null },
  ];
  const d = liPerDay(rows, 90);
  assert.deepEqual(d.map((x) => [x.day, x.recordings, x.left, x.right, x.li]), [
    ['2026-11-01', 2, 10, 30, 0.5],
    ['2026-11-02', 1, 5, 5, 0],
    ['2026-12-01 (upload)', 1, 1, 0, -1],
  ]);
});
