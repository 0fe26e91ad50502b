// EyeContact (R40): a character fixating the viewer's character has its eyes re-aimed at the
// viewer's current eye midpoint, at most 3 deg from the server's angles; other frames pass.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { EyeContact } from '../src/eye_contact.js';

const DEG = Math.PI / 180;
// A character at the origin facing +Z, eyes at 1.6 m, its head turned 10 deg to the left.
const character = { eyes: [0, 1.6, 0], headingDeg: 0 };
const frameAt = (yawDeg, pitchDeg, extra = {}) => ({
  looking_at: 'me',
  phase: 'PHASE_FIXATING',
  shoulder_yaw_deg: 0,
  head: { yaw_deg: 10, pitch_deg: 0 },
  left_eye: { yaw_deg: yawDeg, pitch_deg: pitchDeg },
  right_eye: { yaw_deg: yawDeg, pitch_deg: pitchDeg },
  ...extra,
});
// The viewer's eyes 2 m away at `yawDeg` from the body's forward, level.
const viewerAt = (yawDeg) => [2 * Math.sin(yawDeg * DEG), 1.6, 2 * Math.cos(yawDeg * DEG)];

test('the eyes follow the viewer now, within what the server shows', () => {
  const contact = new EyeContact({ viewer: 'me' });
  // The server aimed where the viewer was (yaw 10 deg: straight out of the turned head); the
  // viewer has since moved 1.5 deg further left.
  const shown = contact.apply(frameAt(0, 0), character, viewerAt(11.5));
  for (const eye of [shown.left_eye, shown.right_eye]) assert.ok(Math.abs(eye.pitch_deg) < 1e-9);
  const cyclopean = (shown.left_eye.yaw_deg + shown.right_eye.yaw_deg) / 2;
  assert.ok(Math.abs(cyclopean - 1.5) < 0.01, `yaw ${cyclopean}`);
  assert.ok(shown.left_eye.yaw_deg < shown.right_eye.yaw_deg); // converging on a near viewer
});

test('the correction is at most 3 deg', () => {
  const contact = new EyeContact({ viewer: 'me' });
  const shown = contact.apply(frameAt(0, 0), character, viewerAt(40));
  for (const eye of [shown.left_eye, shown.right_eye]) {
    assert.ok(Math.abs(Math.hypot(eye.yaw_deg, eye.pitch_deg) - 3) < 1e-9, `moved ${eye.yaw_deg}`);
  }
});

test('frames not fixating the viewer pass unchanged', () => {
  const contact = new EyeContact({ viewer: 'me' });
  for (const frame of [frameAt(0, 0, { looking_at: 'other' }), frameAt(0, 0, { phase: 'PHASE_SHIFTING' })]) {
    assert.equal(contact.apply(frame, character, viewerAt(12)), frame);
  }
  assert.equal(new EyeContact({}).apply(frameAt(0, 0), character, viewerAt(12)).left_eye.yaw_deg, 0);
});
