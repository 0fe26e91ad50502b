// The bridge against a running gazecast-server: a WebSocket client gets the world, the
// ticks, and answers to its requests. Needs GAZECAST_BRIDGE_URL (ws://HOST:PORT/ws).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import WebSocket from 'ws';
import { CompactDecoder } from 'gazecast-client/compact.js';

const url = process.env.GAZECAST_BRIDGE_URL;

// A socket whose messages can be awaited by predicate. Its ticks are decoded as the
// viewer decodes them: compact changes, or after a gap the bridge's whole state.
function open() {
  const ws = new WebSocket(url);
  const seen = [];
  const waiters = [];
  const decoder = new CompactDecoder();
  ws.on('message', (data) => {
    const m = JSON.parse(data.toString());
    if (m.type === 'tick' && m.resync) {
      m.frames = decoder.restore(m.resync);
      m.resynced = true;
    } else if (m.type === 'tick' && m.compact) {
      ({ frames: m.frames, awareness: m.awareness } = decoder.apply(m));
    }
    seen.push(m);
    for (const w of [...waiters]) {
      if (w.match(m)) {
        waiters.splice(waiters.indexOf(w), 1);
        w.resolve(m);
      }
    }
  });
  const next = (match, what, ms = 10000) =>
    new Promise((resolve, reject) => {
      const found = seen.find(match);
      if (found) return resolve(found);
      const timer = setTimeout(() => reject(new Error(`no ${what} within ${ms} ms`)), ms);
      waiters.push({ match, resolve: (m) => (clearTimeout(timer), resolve(m)) });
    });
  return { ws, seen, next, ready: new Promise((r) => ws.on('open', r)) };
}

test('a browser gets the world, its ticks and answers to its requests', { timeout: 60000 }, async () => {
  assert.ok(url, 'GAZECAST_BRIDGE_URL must name the bridge');
  const a = open();
  const b = open();
  try {
    await Promise.all([a.ready, b.ready]);
    await exercise(a, b);
  } finally {
    a.ws.close();
    b.ws.close();
  }
});

async function exercise(a, b) {
  const hello = await a.next((m) => m.type === 'hello', 'hello');
  assert.equal(hello.world.world_id, 'columns');
  assert.ok(hello.objects.some((o) => o.id === 'gold-sphere'));
  assert.ok(hello.characters.some((c) => c.character_id === 'walker'));
  // Both browsers get ticks with every character's frame, the first one a resync (the
  // bridge relays compact frames), then changes.
  const first = await a.next((m) => m.type === 'tick', 'first tick');
  assert.ok(first.resynced, 'a browser joining starts from the bridge\'s decoder state');
  await a.next((m) => m.type === 'tick' && m.compact && m.frames.length > 0, 'compact tick');
  const tick = await a.next((m) => m.type === 'tick' && m.frames.length > 0, 'tick');
  assert.equal(tick.frames[0].character_id, 'walker');
  assert.ok(Number.isFinite(tick.frames[0].head.yaw_deg));
  await b.next((m) => m.type === 'tick', 'tick on the second socket');
  await a.next((m) => m.type === 'state', 'state');

  // A glance from browser a: its reply comes to a; the events reach every browser.
  a.ws.send(JSON.stringify({ type: 'request', id: 7, kind: 'glance', character: 'walker', object: 'gold-sphere' }));
  const reply = await a.next((m) => m.type === 'reply' && m.id === 7, 'reply');
  assert.equal(reply.ok, true, JSON.stringify(reply));
  assert.equal(reply.result.outcome.outcome, 'OUTCOME_ACCEPTED');
  const id = reply.result.outcome.request_id;
  const started = (m) => m.type === 'tick' && m.events.some((e) => e.request_id === id && e.event === 'EVENT_KIND_STARTED');
  await a.next(started, 'STARTED on a');
  await b.next(started, 'STARTED on b');
  assert.ok(!b.seen.some((m) => m.type === 'reply' && m.id === 7), 'replies go only to the asker');
  // R3: the next immediate waits for this one to end (else LOCK_BUSY comes first).
  await a.next((m) => m.type === 'tick' && m.events.some((e) => e.request_id === id && e.event === 'EVENT_KIND_ENDED'), 'ENDED');

  // What the service refuses comes back as it said it.
  a.ws.send(JSON.stringify({ type: 'request', id: 8, kind: 'gaze', character: 'walker', object: 'no-such-thing' }));
  const rejected = await a.next((m) => m.type === 'reply' && m.id === 8, 'reply 8');
  assert.equal(rejected.result.outcome.outcome, 'OUTCOME_REJECTED');
  assert.equal(rejected.result.outcome.reason, 'REASON_UNKNOWN_OBJECT');
  a.ws.send(JSON.stringify({ type: 'request', id: 9, kind: 'glance', character: 'nobody', object: 'gold-sphere' }));
  const missing = await a.next((m) => m.type === 'reply' && m.id === 9, 'reply 9');
  assert.equal(missing.ok, false);
  assert.match(missing.error, /nobody/);
  a.ws.send(JSON.stringify({ type: 'profile', id: 10, character: 'walker', profile: { p_look_around: 7 } }));
  const bad = await a.next((m) => m.type === 'reply' && m.id === 10, 'reply 10');
  assert.equal(bad.ok, false);
  assert.match(bad.error, /p_look_around/);
  a.ws.send('not json');
  const garbled = await a.next((m) => m.type === 'reply' && m.error === 'not JSON', 'not-JSON reply');
  assert.equal(garbled.ok, false);
  a.ws.send(JSON.stringify({ type: 'teleport', id: 11 }));
  const unknown = await a.next((m) => m.type === 'reply' && m.id === 11, 'reply 11');
  assert.match(unknown.error, /unknown message type 'teleport'/);

  // Monitor, then purge by target.
  a.ws.send(JSON.stringify({ type: 'request', id: 12, kind: 'monitor', character: 'walker', object: 'gold-column' }));
  assert.equal((await a.next((m) => m.id === 12, 'reply 12')).result.outcome.outcome, 'OUTCOME_ACCEPTED');
  a.ws.send(JSON.stringify({ type: 'request', id: 13, kind: 'purge', character: 'walker', object: 'gold-column' }));
  assert.equal((await a.next((m) => m.id === 13, 'reply 13')).result.removed, 1);
}

test('the bridge answers /healthz and /readyz with whether it watches its world', { timeout: 15000 }, async () => {
  assert.ok(url, 'GAZECAST_BRIDGE_URL must name the bridge');
  for (const path of ['/healthz', '/readyz']) {
    const response = await fetch(new URL(path, url.replace(/^ws/, 'http')));
    assert.equal(response.status, 200, path); // watching: alive and ready
    const { browsers, bridge, ...rest } = await response.json();
    assert.deepEqual(rest, { serving: true, ready: true, upstream: 'watching', world: 'columns' }, path);
    assert.equal(typeof bridge, 'string', path); // its --name (the host name by default)
    assert.ok(Number.isInteger(browsers), path);
  }
});

test('the bridge serves the viewer\'s packages, and nothing beside them', { timeout: 15000 }, async () => {
  assert.ok(url, 'GAZECAST_BRIDGE_URL must name the bridge');
  const get = (path) => fetch(new URL(path, url.replace(/^ws/, 'http')));
  for (const path of ['/vendor/gazecast-client/index.js', '/vendor/gazecast-client/frame_player.js', '/vendor/three-vrm.module.js']) {
    const response = await get(path);
    assert.equal(response.status, 200, path);
    assert.equal(response.headers.get('content-type'), 'text/javascript', path);
  }
  assert.match(await (await get('/vendor/gazecast-client/index.js')).text(), /export \{ FramePlayer \}/);
  // The package's folder is the limit: its package.json, the tree above it, the viewer's
  // node_modules are not served, however the path is spelled.
  for (const path of ['/vendor/gazecast-client/../package.json', '/vendor/gazecast-client/%2e%2e/package.json',
    '/vendor/gazecast-client/..%2fpackage.json', '/vendor/gazecast-client/', '/node_modules/gazecast-client/package.json',
    '/vendor/gazecast-client/../../node/bridge.js']) {
    assert.equal((await get(path)).status, 404, path);
  }
});
