// Data-quality warnings of a study, derived from what the API reports per recording. Pure
// functions (unit-tested in tests/browser/unit/quality.test.mjs); the overview page renders them.

/**
 * Walking time below which a recording's counts are flagged as thin, s, when its analysis does
 * not say: the pipeline's default `min_walking_s_for_laterality` (15 min,
 * `rotometer_core::ambulation::AmbulationParams`).
 * Why one limit: the report sets `ambulation.walking_too_short` at the limit of the parameters it
 * ran with; the dashboard flags the same recordings (it once used 30 min of its own, so a
 * recording could be "too short" on one page and fine in its report).
 */
export const SHORT_WALKING_S = 15 * 60;

/**
 * The walking-time limit a result was analysed with, s: `ambulation_params.
 * min_walking_s_for_laterality` of its parameters (`params_json` on a result row, or `params`),
 * else [`SHORT_WALKING_S`]. `null` when the analysis counted over all data (`ambulation: off`):
 * its counts do not rest on walking time.
 */
export function walkingLimitS(result) {
  let params = result.params;
  if (params === undefined && typeof result.params_json === 'string') {
    try {
      params = JSON.parse(result.params_json);
    } catch {
      params = undefined;
    }
  }
  if (params?.ambulation === 'off') return null;
  const limit = params?.ambulation_params?.min_walking_s_for_laterality;
  return Number.isFinite(limit) ? limit : SHORT_WALKING_S;
}

/** Warning kinds, in the order the overview lists them. */
export const KINDS = {
  calibration_missing: 'Calibration missing',
  calibration_stale: 'Calibration stale or uncertain',
  device_uncalibrated: 'Device without a calibration profile',
  short_walking: 'Short walking time',
  magnetometer_unreliable: 'Magnetometer flagged unreliable',
  input: 'Other input warnings',
};

/**
 * Warnings of one analysed recording.
 * `rec`: {recording_id, participant_code, file_name}; `result`: {walking_s, params_json,
 * calibration_profile_id, calibration_warning, warnings?: [{kind, message}]} — `warnings` is the
 * analysis document's input.warnings when it was loaded, else absent; the walking-time limit is
 * the result's own ([`walkingLimitS`]).
 */
export function recordingWarnings(rec, result, { shortWalkingS = walkingLimitS(result) } = {}) {
  const out = [];
  const base = { recording_id: rec.recording_id, participant_code: rec.participant_code, file_name: rec.file_name };
  if (result.calibration_warning) {
    out.push({
      ...base,
      kind: result.calibration_profile_id ? 'calibration_stale' : 'calibration_missing',
      message: result.calibration_warning,
    });
  }
  if (shortWalkingS !== null && Number.isFinite(result.walking_s) && result.walking_s < shortWalkingS) {
    const min = (result.walking_s / 60).toFixed(1);
    out.push({
      ...base,
      kind: 'short_walking',
      message: `${min} min of walking (less than the analysis's ${+(shortWalkingS / 60).toFixed(1)} min): too few turns for a laterality estimate`,
    });
  }
  for (const w of result.warnings || []) {
    if (w.kind === 'calibration') continue; // already reported from calibration_warning
    out.push({ ...base, kind: w.kind === 'magnetometer_unreliable' ? 'magnetometer_unreliable' : 'input', message: w.message });
  }
  return out;
}

/** Devices that have no calibration profile at all. `devices`: [{id, serial, profiles: n}]. */
export function deviceWarnings(devices) {
  return devices
    .filter((d) => d.profiles === 0)
    .map((d) => ({
      kind: 'device_uncalibrated',
      device_id: d.id,
      message: `device ${d.serial} has no calibration profile: its recordings are analysed uncalibrated`,
    }));
}

/** Groups warnings by kind, in KINDS order, dropping empty groups. */
export function groupByKind(warnings) {
  const groups = [];
  for (const kind of Object.keys(KINDS)) {
    const items = warnings.filter((w) => w.kind === kind);
    if (items.length) groups.push({ kind, title: KINDS[kind], items });
  }
  return groups;
}
