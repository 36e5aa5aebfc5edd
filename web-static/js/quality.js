// Data-quality warnings of a study, derived from what the API reports per recording. Pure
// functions (unit-tested in tests/browser/unit/quality.test.mjs); the overview page renders them.

/**
 * Walking time below which a recording's counts are flagged as thin, s (default 30 min).
 * Why: at the paper's rates (tens of 90° turns, a handful of 360° turns per walking hour) half an
 * hour of walking leaves single-digit counts at the higher levels, where one turn more or less
 * moves the LI by 0.1 or more.
 */
export const SHORT_WALKING_S = 30 * 60;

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
 * `rec`: {recording_id, participant_code, file_name}; `result`: {walking_s,
 * calibration_profile_id, calibration_warning, warnings?: [{kind, message}]} — `warnings` is the
 * analysis document's input.warnings when it was loaded, else absent.
 */
export function recordingWarnings(rec, result, { shortWalkingS = SHORT_WALKING_S } = {}) {
  const out = [];
  const base = { recording_id: rec.recording_id, participant_code: rec.participant_code, file_name: rec.file_name };
  if (result.calibration_warning) {
    out.push({
      ...base,
      kind: result.calibration_profile_id ? 'calibration_stale' : 'calibration_missing',
      message: result.calibration_warning,
    });
  }
  if (Number.isFinite(result.walking_s) && result.walking_s < shortWalkingS) {
    const min = (result.walking_s / 60).toFixed(1);
    out.push({
      ...base,
      kind: 'short_walking',
      message: `${min} min of walking (less than ${Math.round(shortWalkingS / 60)} min): counts at the higher levels are few`,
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
