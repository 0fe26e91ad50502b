// EyeContact (R40, per-viewer eye contact): the server's pose of a person in a headset is at
// least a round trip old, so a character the server has looking into that person's eyes looks
// a little beside them by the time the frame is shown. When a frame's `looking_at` is the
// viewer's own character and its phase is fixating, EyeContact re-aims that character's eyes
// at the viewer's eye midpoint now (the headset's local pose), by at most `maxDeg` (3) from
// the server's angles. Anything else passes through unchanged. No dependencies: plain arrays.
//
//   const contact = new EyeContact({ viewer: 'me' });
//   const shown = contact.apply(frame, { eyes: [x, y, z], headingDeg }, headsetPosition);
//
// Frames are the bridge's JSON frames (snake_case keys, as FramePlayer gives them); `eyes` is
// the character's eye midpoint in the world and `headingDeg` its body's heading, as the
// world's state says; the frame gives the shoulders' and head's angles on top of it.

const DEG = Math.PI / 180;

function headFrame(yawDeg, pitchDeg, rollDeg) {
  // gazecast's conventions: +Z forward, +Y up, +X left; yaw about +Y, then pitch up about the
  // left axis, then roll about forward (right-handed).
  const y = yawDeg * DEG;
  const p = pitchDeg * DEG;
  const forward = [Math.cos(p) * Math.sin(y), Math.sin(p), Math.cos(p) * Math.cos(y)];
  let left = [Math.cos(y), 0, -Math.sin(y)];
  let up = cross(forward, left);
  if (rollDeg) {
    const c = Math.cos(rollDeg * DEG);
    const s = Math.sin(rollDeg * DEG);
    [left, up] = [add(scale(left, c), scale(up, s)), add(scale(up, c), scale(left, -s))];
  }
  return { left, up, forward };
}

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const scale = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

export class EyeContact {
  constructor({ viewer, maxDeg = 3, ipdM = 0.064 } = {}) {
    this.viewer = viewer;
    this.maxDeg = maxDeg;
    this.ipdM = ipdM;
  }

  // The frame to show: `frame` itself, or a copy with its eyes re-aimed at `viewerEyes`.
  apply(frame, { eyes, headingDeg = 0 }, viewerEyes) {
    if (!frame || !eyes || !viewerEyes || !this.viewer) return frame;
    if (frame.looking_at !== this.viewer || !String(frame.phase).endsWith('FIXATING')) return frame;
    const head = headFrame(
      headingDeg + (frame.shoulder_yaw_deg ?? 0) + (frame.head?.yaw_deg ?? 0),
      frame.head?.pitch_deg ?? 0,
      frame.head?.roll_deg ?? 0,
    );
    const aimed = (side, eye) => {
      const offset = scale(head.left, (side === 'left' ? 0.5 : -0.5) * this.ipdM);
      const to = sub(viewerEyes, add(eyes, offset));
      const local = [dot(to, head.left), dot(to, head.up), dot(to, head.forward)];
      const yaw = Math.atan2(local[0], local[2]) / DEG;
      const pitch = Math.atan2(local[1], Math.hypot(local[0], local[2])) / DEG;
      // At most maxDeg from the server's angles (the direction of the correction kept).
      const dYaw = yaw - eye.yaw_deg;
      const dPitch = pitch - eye.pitch_deg;
      const size = Math.hypot(dYaw, dPitch);
      const k = size > this.maxDeg ? this.maxDeg / size : 1;
      return { ...eye, yaw_deg: eye.yaw_deg + dYaw * k, pitch_deg: eye.pitch_deg + dPitch * k };
    };
    return {
      ...frame,
      left_eye: aimed('left', frame.left_eye),
      right_eye: aimed('right', frame.right_eye),
    };
  }
}
