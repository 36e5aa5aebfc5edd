// Min/max decimation of the heading series (web-static/js/charts/decimate.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decimateMinMax, visibleRange } from '../../../web-static/js/charts/decimate.js';

const RATE = 5;

test('small ranges are returned sample by sample', () => {
  const v = [0, 1, 2, 3, 4, 5];
  const d = decimateMinMax(0, RATE, v, 0, 1, 100);
  assert.equal(d.decimated, false);
  assert.deepEqual(d.y, v);
  assert.deepEqual(d.x, [0, 0.2, 0.4, 0.6000000000000001, 0.8, 1]);
  assert.equal(d.ymin, 0);
  assert.equal(d.ymax, 5);
});

test('a day at 5 Hz decimates to at most two points per bucket and keeps every peak', () => {
  const n = 24 * 3600 * RATE;
  const v = new Float64Array(n);
  // Slow drift plus narrow spikes (single samples) that plain subsampling would miss.
  for (let i = 0; i < n; i++) v[i] = Math.sin(i / 5000) * 100;
  const spikes = [1234, 98765, 300001, 431999];
  for (const i of spikes) v[i] = i % 2 ? -720 : 720;
  const buckets = 1000;
  const d = decimateMinMax(0, RATE, v, 0, (n - 1) / RATE, buckets);
  assert.equal(d.decimated, true);
  assert.ok(d.x.length <= 2 * buckets, `${d.x.length} points`);
  assert.ok(d.x.length >= buckets, `${d.x.length} points`);
  for (const i of spikes) {
    const t = i / RATE;
    const j = d.x.findIndex((x) => Math.abs(x - t) < 1e-9);
    assert.ok(j >= 0, `spike at sample ${i} kept`);
    assert.equal(d.y[j], v[i]);
  }
  assert.equal(d.ymin, -720);
  assert.equal(d.ymax, 720);
  // Time order is preserved.
  for (let k = 1; k < d.x.length; k++) assert.ok(d.x[k] > d.x[k - 1]);
});

test('zoomed ranges only look at the visible samples', () => {
  const v = Array.from({ length: 10000 }, (_, i) => i);
  const d = decimateMinMax(0, RATE, v, 100, 200, 2000);
  assert.equal(d.decimated, false);
  assert.ok(d.x[0] >= 99.8 && d.x[0] <= 100);
  assert.ok(d.x[d.x.length - 1] >= 200 && d.x[d.x.length - 1] <= 200.2 + 1e-9);
  assert.equal(d.ymin, d.y[0]);
});

test('missing samples become gaps, never zeros', () => {
  const v = [1, null, NaN, 4];
  const d = decimateMinMax(10, 1, v, 10, 13, 100);
  assert.deepEqual(d.y, [1, null, null, 4]);
  const all = Array.from({ length: 4000 }, (_, i) => (i >= 1000 && i < 3000 ? null : 7));
  const dd = decimateMinMax(0, 1, all, 0, 3999, 100);
  assert.ok(dd.y.includes(null));
  assert.ok(!dd.y.includes(0));
});

test('visibleRange clamps to the series and widens by one sample', () => {
  assert.deepEqual(visibleRange(0, 5, 100, -50, 1000), [0, 99]);
  assert.deepEqual(visibleRange(0, 5, 100, 2, 4), [9, 21]);
  assert.deepEqual(visibleRange(0, 5, 0, 0, 1), [0, -1]);
  assert.deepEqual(visibleRange(0, 5, 100, 500, 600), [0, -1]);
});
