// The compact decoder on messages made by hand (the format: CompactFrames in
// proto/gazecast/v1/service.proto). Against a live server's streams it is tested by
// client_examples/node/test/compact.test.js.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { CompactDecoder, ENUMS } from '../src/compact.js';

test('the decoder names every enum as types.proto does', () => {
  const proto = readFileSync(new URL('../../../proto/gazecast/v1/types.proto', import.meta.url), 'utf8');
  for (const [name, names] of Object.entries(ENUMS)) {
    const body = proto.match(new RegExp(`enum ${name} \\{([^}]*)\\}`))?.[1];
    assert.ok(body, `enum ${name} in types.proto`);
    const values = [...body.matchAll(/^\s*([A-Z0-9_]+)\s*=\s*(\d+)\s*;/gm)].map(([, n, number]) => [n, Number(number)]);
    assert.equal(names.length, values.length, name);
    for (const [n, number] of values) assert.equal(names[number], n, `${name} ${number}`);
  }
});

// Field numbers of CompactFrames' records.
const F = { LEFT_YAW: 6, ENUMS: 18, FOCUS: 19, LOOKING_AT: 20, LOOKED_AT_BY: 22, COLLISIONS: 23 };
const bits = (...fields) => fields.reduce((mask, f) => mask | (1 << f), 0);
// kind OBJECT, source IMMEDIATE, look GAZE, phase FIXATING, has lids.
const PACKED = 2 | (1 << 3) | (2 << 6) | (2 << 8) | (1 << 10);

const first = {
  tick: 5,
  compact: {
    ids: { 0: 'ann', 1: 'bo', 2: 'cup' },
    // ann (key 0, one past -1): eye yaw 10 deg, the packed enums, focus on key 2, looked at
    // by key 1. bo (key 1): looking at key 0, on a collision course with key 2 in 1.5 s.
    masks: [bits(F.LEFT_YAW, F.ENUMS, F.FOCUS, F.LOOKED_AT_BY), bits(F.LOOKING_AT, F.COLLISIONS)],
    records: [1, 1000, PACKED, 3, 1, 1, /* bo */ 1, 1, 1, 2, 1500],
    // ann became aware of the cup this tick (object key 2, times 2, plus 1 for aware).
    awareness: [0, 0, 5],
  },
};

test('a message decodes to full frames and awareness changes', () => {
  const decoder = new CompactDecoder();
  const { frames, awareness } = decoder.apply(first);
  const [ann, bo] = frames;
  assert.equal(ann.character_id, 'ann');
  assert.deepEqual(
    [ann.focus.kind, ann.focus.object_id, ann.source, ann.look, ann.phase, ann.has_lids],
    ['FOCUS_KIND_OBJECT', 'cup', 'SOURCE_IMMEDIATE', 'LOOK_CLASS_GAZE', 'PHASE_FIXATING', true],
  );
  assert.equal(ann.left_eye.yaw_deg, 10);
  assert.equal(ann.right_eye.yaw_deg, 10, 'the right eye is the left plus a difference (0 here)');
  assert.deepEqual(ann.looked_at_by, ['bo']);
  assert.equal(bo.looking_at, 'ann');
  assert.deepEqual(bo.collisions, [{ object_id: 'cup', ttc_s: 1.5 }]);
  assert.deepEqual(awareness, [{ tick: 5, character_id: 'ann', object_id: 'cup', aware: true }]);

  // The next message: bo has gone; ann's eye moves by a change.
  const { frames: next } = decoder.apply({ tick: 6, compact: { gone: [1], masks: [bits(F.LEFT_YAW)], records: [1, -250] } });
  assert.equal(next.length, 1);
  assert.equal(next[0].left_eye.yaw_deg, 7.5);
  assert.equal(next[0].focus.object_id, 'cup', 'what did not change stays');

  // A snapshot restores to the same frames, in another decoder (a relay's late reader).
  const late = new CompactDecoder();
  assert.deepEqual(late.restore(JSON.parse(JSON.stringify(decoder.snapshot()))), next);
});

test('a message that breaks the format throws', () => {
  const broken = (compact) => () => new CompactDecoder().apply({ tick: 1, compact: { ids: { 0: 'ann' }, ...compact } });
  assert.throws(broken({ masks: [bits(F.LEFT_YAW)], records: [1] }), /cut short/);
  assert.throws(broken({ masks: [0], records: [1, 7] }), /values left/);
  assert.throws(broken({ awareness: [0, 0] }), /in threes/);
  assert.throws(broken({ masks: [0], records: [2] }), /key 1 has no id/);
  assert.throws(broken({ masks: [1 << 25], records: [1] }), /bad key or mask/);
});

// R36, R38: a tracked head's roll (mask bit 24, after the lists) and where tracked eyes come
// from (state bits 14, 15-16).
test('a tracked head carries its roll and its eyes say where they come from', () => {
  const decoder = new CompactDecoder();
  const state = (1 << 14) | (2 << 15); // has a roll; eyes from the samples
  const { frames } = decoder.apply({
    tick: 1,
    compact: { ids: { 0: 'me' }, masks: [bits(F.ENUMS, 24)], records: [1, state, -1250] },
  });
  assert.equal(frames[0].head.roll_deg, -12.5);
  assert.equal(frames[0].eyes_tracked, true);
  const { frames: later } = decoder.apply({
    tick: 2,
    compact: { masks: [bits(F.ENUMS, 24)], records: [1, -(1 << 15), 250] }, // the model's eyes now
  });
  assert.equal(later[0].head.roll_deg, -10);
  assert.equal(later[0].eyes_tracked, false);
  const { frames: model } = new CompactDecoder().apply({ tick: 1, compact: { ids: { 0: 'm' }, masks: [0], records: [1] } });
  assert.equal(model[0].head.roll_deg, undefined);
  assert.equal(model[0].eyes_tracked, undefined);
});
