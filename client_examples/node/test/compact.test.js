// The compact decoder (gazecast-client's src/compact.js) against a running gazecast-server: a world's
// compact stream, decoded, gives its full stream's frames within the quantum at every tick
// both streams delivered. Needs GAZECAST_SERVER (HOST:PORT) and GAZECAST_TOKEN for the
// server's start-up world "columns"; skipped without them.
// (The decoder's own tests, its enums against types.proto among them, are the package's:
// client_examples/js/test/compact.test.js.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { CompactDecoder, connect } from '../gazecast.js';

const server = process.env.GAZECAST_SERVER;
const token = process.env.GAZECAST_TOKEN;

const near = (a, b, tolerance, what) =>
  assert.ok(Math.abs(a - b) <= tolerance, `${what}: ${a} vs ${b} (tolerance ${tolerance})`);

function expectSameFrame(full, decoded) {
  const angle = 0.005 + 1e-9;
  const metre = 0.0005 + 1e-9;
  for (const key of ['character_id', 'look_seq', 'source', 'look', 'phase', 'has_lids', 'looking_at', 'eye_contact']) {
    assert.equal(decoded[key], full[key], key);
  }
  assert.deepEqual(decoded.looked_at_by, full.looked_at_by);
  for (const key of ['kind', 'object_id', 'character_id', 'part']) assert.equal(decoded.focus[key], full.focus[key], `focus.${key}`);
  assert.equal(decoded.focus.point_m === null, full.focus.point_m === null, 'focus.point_m');
  for (const axis of ['x', 'y', 'z']) {
    if (full.focus.point_m) near(decoded.focus.point_m[axis], full.focus.point_m[axis], metre, `focus ${axis}`);
    near(decoded.fixation_m[axis], full.fixation_m[axis], metre, `fixation ${axis}`);
    near(decoded.gaze_dir[axis], full.gaze_dir[axis], 1.3e-4, `gaze_dir ${axis}`);
  }
  for (const eye of ['left_eye', 'right_eye', 'head']) {
    near(decoded[eye].yaw_deg, full[eye].yaw_deg, angle, `${eye} yaw`);
    near(decoded[eye].pitch_deg, full[eye].pitch_deg, angle, `${eye} pitch`);
  }
  near(decoded.shoulder_yaw_deg, full.shoulder_yaw_deg, angle, 'shoulder');
  near(decoded.left_lid_closure, full.left_lid_closure, metre, 'left lid');
  near(decoded.right_lid_closure, full.right_lid_closure, metre, 'right lid');
  assert.equal(decoded.collisions.length, full.collisions.length);
}

test('compact frames decode to the full frames within the quantum', { skip: !server && 'no GAZECAST_SERVER' }, async () => {
  const client = connect(server, token, 'columns');
  const full = new Map();
  const decoded = new Map();
  const decoder = new CompactDecoder();
  let compared = 0;
  const compare = (tick) => {
    if (!full.has(tick) || !decoded.has(tick)) return;
    const a = full.get(tick);
    const b = decoded.get(tick);
    assert.equal(b.length, a.length);
    a.forEach((f, i) => expectSameFrame(f, b[i]));
    compared += 1;
    full.delete(tick);
    decoded.delete(tick);
  };
  const streams = [];
  await new Promise((resolve, reject) => {
    const watch = (encoding, onMessage) => {
      const s = client.watch({ world_id: 'columns', encoding });
      s.on('data', (m) => {
        try {
          onMessage(m);
          if (compared >= 60) resolve();
        } catch (error) {
          reject(error);
        }
      });
      s.on('error', (error) => error.code !== 1 && reject(error));
      streams.push(s);
    };
    watch('FRAME_ENCODING_FULL', (m) => {
      full.set(m.tick.tick, m.tick.frames);
      compare(m.tick.tick);
    });
    watch('FRAME_ENCODING_COMPACT', (m) => {
      assert.equal(m.tick.frames.length, 0);
      decoded.set(m.tick.tick, decoder.apply(m).frames);
      compare(m.tick.tick);
    });
    setTimeout(() => reject(new Error(`only ${compared} ticks compared in 20 s`)), 20000);
  });
  for (const s of streams) s.cancel();
  client.close();
  assert.ok(compared >= 60);
});
