// Formatting shared by every page (web-static/js/format.js) and CSV writing (csv.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fmtClock, fmtDuration, fmtLI, fmtP, lateralityIndex, liLean, dateOf, fmtBytes } from '../../../web-static/js/format.js';
import { toCsv } from '../../../web-static/js/csv.js';
import { parseHash, link, returnTarget } from '../../../web-static/js/router.js';

test('laterality index follows the core: (R − L)/(R + L), LI < 0 = more left', () => {
  assert.equal(lateralityIndex(3, 1), -0.5);
  assert.equal(lateralityIndex(1, 3), 0.5);
  assert.equal(lateralityIndex(0, 0), null);
  assert.equal(liLean(-0.5), 'more left');
  assert.equal(liLean(0.5), 'more right');
  assert.equal(liLean(null), 'no turns');
});

test('LI and p formatting', () => {
  assert.equal(fmtLI(0.5), '+0.50');
  assert.equal(fmtLI(-0.123), '-0.12');
  assert.equal(fmtLI(-0.001), '0.00');
  assert.equal(fmtLI(0.001), '0.00', 'no sign for a tiny positive LI either');
  assert.equal(fmtLI(0.005), '+0.01');
  assert.equal(fmtLI(-0.006), '-0.01');
  assert.equal(fmtLI(null), '—');
  assert.equal(fmtP(0.0341), '0.034');
  assert.equal(fmtP(0.5), '0.5');
  assert.equal(fmtP(1), '1');
  assert.equal(fmtP(0.0004), '< 0.001');
  assert.equal(fmtP(null), '—');
});

test('times and sizes', () => {
  assert.equal(fmtClock(3725), '1:02:05');
  assert.equal(fmtClock(5.25, true), '0:00:05.3');
  assert.equal(fmtDuration(12.34), '12.3 s');
  assert.equal(fmtDuration(185), '3 min 05 s');
  assert.equal(fmtDuration(3 * 3600 + 120), '3 h 02 min');
  assert.equal(fmtBytes(1536), '1.5 KB');
  assert.equal(dateOf('2026-11-01T23:59:00.000000Z'), '2026-11-01');
  assert.equal(dateOf(null), null);
});

test('CSV quoting', () => {
  assert.equal(toCsv(['a', 'b'], [['x,y', 'say "hi"'], [1.5, null]]), 'a,b\r\n"x,y","say ""hi"""\r\n1.5,\r\n');
});

test('hash routes round-trip', () => {
  assert.deepEqual(parseHash(link('s', 'st 1', 'c', 'co_2', { vs: 'co_3' })), { page: 'cohort', params: { study: 'st 1', cohort: 'co_2' }, query: { vs: 'co_3' } });
  assert.equal(parseHash('#/s/st_1').page, 'overview');
  assert.equal(parseHash('#/s/st_1/r/re_1').params.recording, 're_1');
  assert.equal(parseHash('').page, 'home');
  assert.equal(parseHash('#/nope/x/y').page, 'notfound');
  assert.equal(parseHash('#/s/%E0').page, 'notfound', 'a malformed escape does not throw');
  assert.equal(parseHash('#/s/%E0/r/x?vs=%E0').page, 'notfound');
});

test('sign-in returns only to the dashboard’s own pages', () => {
  assert.equal(returnTarget('#/s/st_1/r/re_2?result=rs_3'), '#/s/st_1/r/re_2?result=rs_3');
  assert.equal(returnTarget('#/studies'), '#/studies');
  for (const bad of ['#/signin', '', '#', '#/', '#/nope', 'https://evil.example/#/studies', '//evil.example', 'javascript:alert(1)', null, undefined]) {
    assert.equal(returnTarget(bad), null, String(bad));
  }
});
