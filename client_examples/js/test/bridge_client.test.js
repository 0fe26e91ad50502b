// connectBridge against a stand-in for the bridge's socket: messages asked for before the
// socket opens go when it opens, replies settle their requests, ticks come decoded (full,
// compact changes and resyncs), a close rejects what waits and a reconnection starts a
// fresh decoder. (client_examples/node/test/bridge_client.test.js runs it against a real
// bridge.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { CompactDecoder, connectBridge } from '../src/index.js';

// A WebSocket as browsers have it, driven by the test: open(), receive(message), drop(code).
class FakeSocket extends EventTarget {
  static made = [];
  constructor(url) {
    super();
    this.url = url;
    this.readyState = 0;
    this.sent = [];
    FakeSocket.made.push(this);
  }
  send(text) {
    assert.equal(this.readyState, 1, 'sent only once open');
    this.sent.push(JSON.parse(text));
  }
  close(code = 1000) {
    this.drop(code);
  }
  open() {
    this.readyState = 1;
    this.dispatchEvent(new Event('open'));
  }
  receive(message) {
    this.dispatchEvent(Object.assign(new Event('message'), { data: JSON.stringify(message) }));
  }
  drop(code = 1006) {
    this.readyState = 3;
    this.dispatchEvent(Object.assign(new Event('close'), { code, reason: '' }));
  }
}

// Compact changes as the server sends them (CompactFrames): character key 0 is 'ann'; field
// 6 is the left eye's yaw in 0.01 deg, field 15 the left lid in 0.001.
const EYE_YAW_FIELD = 6;
const LID_FIELD = 15;
const compactTick = (tick, changes, ids = {}) => ({
  type: 'tick', tick, t_s: tick / 30, events: [], awareness: [],
  compact: { ids, masks: [changes.reduce((mask, [field]) => mask | (1 << field), 0)], records: [1, ...changes.map(([, v]) => v)] },
});

function nextEvent(bridge, event) {
  return new Promise((resolve) => {
    const stop = bridge.on(event, (value) => {
      stop();
      resolve(value);
    });
  });
}

test('requests asked for before the socket opens go when it opens, and get their replies', async () => {
  const bridge = connectBridge('ws://bridge/ws', { WebSocket: FakeSocket });
  const socket = FakeSocket.made.at(-1);
  assert.equal(socket.url, 'ws://bridge/ws');
  assert.equal(bridge.connected, false);
  const glance = bridge.request({ kind: 'glance', character: 'ann', object: 'cup' });
  const profile = bridge.profile({ character: 'ann', profile: { gaze_mean_s: 2 } });
  socket.open();
  assert.equal(bridge.connected, true);
  const talk = bridge.conversation({ action: 'start', conversation: 'c', members: ['ann', 'bo'] });
  const act = bridge.action({ op: 'start', character: 'ann', action: 'pour', object: 'cup' });
  assert.deepEqual(socket.sent.map((m) => [m.type, m.id]), [['request', 1], ['profile', 2], ['conversation', 3], ['action', 4]]);
  assert.deepEqual(socket.sent[0], { type: 'request', id: 1, kind: 'glance', character: 'ann', object: 'cup' });
  // Replies come in any order; each settles its own request, ok or not.
  socket.receive({ type: 'reply', id: 3, ok: false, error: 'no such member' });
  socket.receive({ type: 'reply', id: 1, ok: true, kind: 'glance', result: { outcome: { outcome: 'OUTCOME_ACCEPTED' } } });
  socket.receive({ type: 'reply', id: 2, ok: true, kind: 'profile', result: {} });
  socket.receive({ type: 'reply', id: 4, ok: true, kind: 'action', result: {} });
  assert.equal((await glance).result.outcome.outcome, 'OUTCOME_ACCEPTED');
  assert.equal((await profile).kind, 'profile');
  assert.equal((await talk).error, 'no such member');
  assert.equal((await act).kind, 'action');
  bridge.close();
  await assert.rejects(bridge.request({ kind: 'gaze', character: 'ann', object: 'cup' }), /not connected/);
});

test('ticks come decoded: full, compact changes, and a resync after a gap', async () => {
  const bridge = connectBridge('ws://bridge/ws', { WebSocket: FakeSocket });
  const socket = FakeSocket.made.at(-1);
  socket.open();
  const seen = [];
  bridge.on('tick', (tick) => seen.push(tick));
  const status = nextEvent(bridge, 'status');
  const hello = nextEvent(bridge, 'hello');
  socket.receive({ type: 'status', upstream: 'watching' });
  socket.receive({ type: 'hello', world: { world_id: 'w' }, objects: [], characters: [] });
  assert.equal((await status).upstream, 'watching');
  assert.equal((await hello).world.world_id, 'w');

  socket.receive({ type: 'tick', tick: 1, t_s: 1 / 30, events: [], frames: [{ character_id: 'ann' }], awareness: [] });
  socket.receive(compactTick(2, [[EYE_YAW_FIELD, 1234], [LID_FIELD, 500]], { 0: 'ann' }));
  socket.receive(compactTick(3, [[EYE_YAW_FIELD, -234]]));
  assert.deepEqual(seen[0].frames, [{ character_id: 'ann' }], 'full frames as they came');
  assert.equal(seen[1].frames[0].character_id, 'ann');
  assert.equal(seen[1].frames[0].left_eye.yaw_deg, 12.34);
  assert.equal(seen[2].frames[0].left_eye.yaw_deg, 10, 'changes add up');
  assert.equal(seen[2].frames[0].left_lid_closure, 0.5, 'what did not change stays');

  // A resync: the bridge's decoder state in place of the changes.
  const relay = new CompactDecoder();
  relay.apply(compactTick(2, [[EYE_YAW_FIELD, 4000]], { 0: 'ann' }));
  socket.receive({ type: 'tick', tick: 9, t_s: 0.3, events: [], compact: null, resync: relay.snapshot(), awareness: [] });
  assert.equal(seen[3].frames[0].left_eye.yaw_deg, 40);
  socket.receive(compactTick(10, [[EYE_YAW_FIELD, 100]]));
  assert.equal(seen[4].frames[0].left_eye.yaw_deg, 41, 'changes apply to the resynced state');

  // A tick that breaks the format is an error, not a tick.
  const error = nextEvent(bridge, 'error');
  socket.receive({ type: 'tick', tick: 11, events: [], compact: { masks: [1], records: [] } });
  assert.match((await error).message, /cut short/);
  assert.equal(seen.length, 5);
  bridge.close();
});

test('a close rejects what waits; with reconnectMs the client connects again, decoding afresh', async () => {
  const bridge = connectBridge('ws://bridge/ws', { WebSocket: FakeSocket, reconnectMs: 5 });
  const first = FakeSocket.made.at(-1);
  first.open();
  first.receive(compactTick(1, [[EYE_YAW_FIELD, 500]], { 0: 'ann' }));
  const waiting = bridge.request({ kind: 'glance', character: 'ann', object: 'cup' });
  const closed = nextEvent(bridge, 'close');
  first.drop(1006);
  await assert.rejects(waiting, /closed \(1006\)/);
  assert.equal((await closed).code, 1006);
  const reopened = nextEvent(bridge, 'open');
  await new Promise((resolve) => setTimeout(resolve, 20));
  const second = FakeSocket.made.at(-1);
  assert.notEqual(second, first, 'a new socket');
  second.open();
  await reopened;
  // The bridge resyncs a new socket; a fresh decoder has no state of the old stream.
  const tick = nextEvent(bridge, 'tick');
  second.receive(compactTick(1, [[EYE_YAW_FIELD, 700]], { 0: 'ann' }));
  assert.equal((await tick).frames[0].left_eye.yaw_deg, 7);
  bridge.close();
  await new Promise((resolve) => setTimeout(resolve, 20));
  assert.equal(FakeSocket.made.at(-1), second, 'closed by the client: no reconnection');
});

test('without a WebSocket it says what to pass', () => {
  assert.throws(() => connectBridge('ws://bridge/ws', { WebSocket: null }), /pass one/);
});
