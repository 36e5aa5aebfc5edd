// How jobs read in the tables (web-static/js/jobs.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { attemptsText, isRetrying, retryText } from '../../../web-static/js/jobs.js';

test('a queued job with an error is retrying, and says which attempt failed', () => {
  const j = { state: 'queued', attempts: 2, max_attempts: 5, error: 'database is locked' };
  assert.equal(isRetrying(j), true);
  assert.equal(attemptsText(j), '2/5');
  assert.equal(retryText(j), 'attempt 2/5 failed, retrying: database is locked');
  assert.equal(isRetrying({ state: 'queued', attempts: 0, max_attempts: 5, error: null }), false);
  assert.equal(isRetrying({ state: 'running', attempts: 3, max_attempts: 5, error: 'x' }), false);
});

test('a failed job is never retried: no "of max" attempts; a dead one used them all', () => {
  assert.equal(attemptsText({ state: 'failed', attempts: 1, max_attempts: 5 }), '1 (not retried)');
  assert.equal(attemptsText({ state: 'dead', attempts: 5, max_attempts: 5 }), '5/5');
});
