// A calibration session's time line (web-static/js/calibration.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { barSegments, blockWhat, repeatSteps, timelineRows } from '../../../web-static/js/calibration.js';

const blocks = [
  { kind: 'static', start_s: 0, end_s: 4, up: '+z', source: 'detected' },
  { kind: 'rotation', start_s: 4, end_s: 34, axis: 'z', direction: 'positive', up: '+z', start_edge: 'rest', end_edge: 'rest', source: 'detected' },
  { kind: 'static', start_s: 34, end_s: 38, up: '+z', source: 'detected' },
  { kind: 'rotation', start_s: 38, end_s: 66, axis: 'z', direction: 'negative', up: '+z', start_edge: 'rest', end_edge: 'handling', source: 'detected' },
  { kind: 'transition', start_s: 66, end_s: 68, source: 'detected' },
];

test('an older report without a time line gets one from its blocks and reasons', () => {
  const q = {
    blocks,
    verdict: { passed: false, reasons: [{ code: 'turn_count', sensor: 'gyroscope', fatal: true, block: 3, message: 'measured 9.08 turns' }] },
    gyroscope: { turns: [{ block: 1, used: true, measured_turns: 10.09, error_deg: 0.1 }, { block: 3, used: false, measured_turns: 9.08, error_deg: 360 }] },
  };
  const rows = timelineRows(q);
  assert.equal(rows.length, 5);
  assert.deepEqual(rows.map((r) => r.verdict), ['ok', 'ok', 'ok', 'failed', 'unused']);
  assert.equal(rows[3].reason, 'measured 9.08 turns');
  assert.deepEqual(rows[3].reasons, ['turn_count']);
  assert.equal(rows[3].turns, 9.08);
  assert.equal(blockWhat(rows[0]), '+z up');
  assert.equal(blockWhat(rows[3]), '−z turns, +z up');
  assert.deepEqual(repeatSteps(q), []);
});

test('a report with a time line is shown as the server built it', () => {
  const timeline = [{ block: 0, kind: 'static', start_s: 0, end_s: 4, up: '+z', used: true, verdict: 'ok' }];
  const repeat = [{ step: 1, required: true, message: 'repeat step 1' }];
  assert.equal(timelineRows({ blocks, timeline }), timeline);
  assert.equal(repeatSteps({ repeat }), repeat);
  assert.deepEqual(timelineRows(null), []);
});

test('bar segments are placed in percent of the session', () => {
  const segs = barSegments(timelineRows({ blocks, verdict: { reasons: [] }, gyroscope: { turns: [] } }), 68);
  assert.equal(segs.length, 5);
  assert.equal(segs[0].left_pct, 0);
  assert.ok(Math.abs(segs[1].left_pct - (100 * 4) / 68) < 1e-9);
  assert.ok(Math.abs(segs[1].width_pct - (100 * 30) / 68) < 1e-9);
  // A rotation left out (no turns entry) is a warning.
  assert.equal(segs[1].verdict, 'warning');
});
