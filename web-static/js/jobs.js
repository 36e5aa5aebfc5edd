// How jobs read in the tables (pure; unit-tested in tests/browser/unit/jobs.test.mjs).
// States: queued → running → succeeded | failed | dead. A transient failure puts the job back
// to `queued` with its error kept, until --job-max-attempts (then `dead`); bad input is
// `failed` at once and never retried.

/** A queued job that carries an error is waiting to be tried again after a failure. */
export function isRetrying(job) {
  return job.state === 'queued' && Boolean(job.error);
}

/** Attempts as shown: "2/5"; a `failed` job is never retried, so no "of max" for it. */
export function attemptsText(job) {
  if (job.state === 'failed') return `${job.attempts} (not retried)`;
  return `${job.attempts}/${job.max_attempts}`;
}

/** One line for a retrying job: which attempt failed, and why. */
export function retryText(job) {
  return `attempt ${attemptsText(job)} failed, retrying: ${job.error}`;
}
