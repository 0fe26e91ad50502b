// Latest-wins fan-out to browsers: a slow socket gets the newest tick with every event.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { AWARENESS, SNAPSHOT, fanOut, supersede } from '../fanout.js';

const tick = (n, events = []) => ({ type: 'tick', tick: n, skipped: 0, frames: [], events, awareness: [] });
const socket = (bufferedAmount = 0) => ({ bufferedAmount, sent: [], send(t) { this.sent.push(JSON.parse(t)); } });

test('a slow socket skips ticks but not their events; others are not touched', () => {
  const fast = socket();
  const slow = socket(1e9);
  const first = tick(1, ['e1']);
  fanOut([slow, fast], first);
  fanOut([slow, fast], tick(2, ['e2']));
  assert.deepEqual(fast.sent.map((t) => [t.tick, t.events]), [[1, ['e1']], [2, ['e2']]]);
  assert.deepEqual(first.events, ['e1'], 'the shared tick is not changed');
  assert.equal(slow.sent.length, 0);
  slow.bufferedAmount = 0;
  fanOut([slow, fast], tick(3, ['e3']));
  assert.deepEqual(slow.sent, [{ ...tick(3, ['e1', 'e2', 'e3']), skipped: 2 }]);
  assert.deepEqual(fast.sent.at(-1).events, ['e3'], 'the fast socket gets only its own');
});

test('supersede keeps the newest frames and every event in order', () => {
  const merged = supersede(tick(1, ['a']), { ...tick(2, ['b']), frames: ['f2'] });
  assert.equal(merged.tick, 2);
  assert.deepEqual(merged.frames, ['f2']);
  assert.deepEqual(merged.events, ['a', 'b']);
  assert.equal(supersede(null, tick(4)).tick, 4);
});

// A compact tick as the bridge makes it: changes, the awareness decoded, the relay's state.
const compactTick = (n, awareness = []) => ({
  type: 'tick', tick: n, skipped: 0, events: [], awareness: [], compact: { masks: [n] },
  [AWARENESS]: awareness, [SNAPSHOT]: () => ({ after: n }),
});

test('compact ticks: a new socket and a slow one get a resync with every awareness change', () => {
  const fast = socket();
  const slow = socket();
  const late = { ...socket(), needsResync: true };
  fanOut([fast, slow], compactTick(1, ['a1']));
  assert.deepEqual(fast.sent[0].compact, { masks: [1] }, 'changes as they came');
  slow.bufferedAmount = 1e9;
  fanOut([fast, slow, late], compactTick(2, ['a2']));
  assert.deepEqual(late.sent[0].resync, { after: 2 }, 'a socket joining starts from the state');
  assert.equal(late.sent[0].compact, null);
  assert.deepEqual(late.sent[0].awareness, ['a2']);
  fanOut([fast, slow, late], compactTick(3, ['a3']));
  assert.deepEqual(late.sent[1].compact, { masks: [3] }, 'then the changes again');
  slow.bufferedAmount = 0;
  fanOut([fast, slow, late], compactTick(4, ['a4']));
  assert.deepEqual(slow.sent[1].resync, { after: 4 }, 'the slow socket missed changes');
  assert.deepEqual(slow.sent[1].awareness, ['a2', 'a3', 'a4']);
  assert.equal(slow.sent[1].skipped, 2);
  assert.deepEqual(fast.sent.map((t) => t.compact.masks[0]), [1, 2, 3, 4]);
});
