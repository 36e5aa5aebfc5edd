// What a token may do in a study, from GET /api/v1/me ({server_admin, roles: [{study_id, role}]}).
// Pages hide the write controls a role cannot use (the server refuses them with 403 anyway).
// Pure (unit-tested in tests/browser/unit/roles.test.mjs).

const RANK = { viewer: 1, uploader: 2, admin: 3 };

/** The token's role in the study: 'viewer' | 'uploader' | 'admin' (server admin), or null. */
export function roleIn(me, studyId) {
  if (me?.server_admin) return 'admin';
  return me?.roles?.find((r) => r.study_id === studyId)?.role ?? null;
}

/** Whether the token has at least `role` in the study. */
export function can(me, studyId, role) {
  return (RANK[roleIn(me, studyId)] || 0) >= RANK[role];
}
