// What a token may do in a study (web-static/js/roles.js), from GET /api/v1/me.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { can, roleIn } from '../../../web-static/js/roles.js';

test('roles rank viewer < uploader < admin, per study; a server admin may do everything', () => {
  const me = { server_admin: false, roles: [{ study_id: 'st_a', role: 'viewer' }, { study_id: 'st_b', role: 'uploader' }] };
  assert.equal(roleIn(me, 'st_a'), 'viewer');
  assert.equal(can(me, 'st_a', 'viewer'), true);
  assert.equal(can(me, 'st_a', 'uploader'), false);
  assert.equal(can(me, 'st_b', 'uploader'), true);
  assert.equal(can(me, 'st_b', 'admin'), false);
  assert.equal(roleIn(me, 'st_c'), null);
  assert.equal(can(me, 'st_c', 'viewer'), false);
  assert.equal(can({ server_admin: true, roles: [] }, 'st_c', 'admin'), true);
  assert.equal(can(null, 'st_a', 'viewer'), false);
});
