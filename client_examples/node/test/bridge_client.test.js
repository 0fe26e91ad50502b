// gazecast-client's connectBridge, in Node with the ws package, against a running bridge:
// the world, decoded ticks that a FramePlayer plays back, and a request's reply. Needs
// GAZECAST_BRIDGE_URL (ws://HOST:PORT/ws) of a bridge watching the world "columns".
import { test } from 'node:test';
import assert from 'node:assert/strict';
import WebSocket from 'ws';
import { FramePlayer, connectBridge } from 'gazecast-client';

const url = process.env.GAZECAST_BRIDGE_URL;
const nowS = () => performance.now() / 1000;

test('connectBridge: the world, ticks played back by a FramePlayer, and replies', { timeout: 30000 }, async () => {
  assert.ok(url, 'GAZECAST_BRIDGE_URL must name the bridge');
  const bridge = connectBridge(url, { WebSocket });
  const player = new FramePlayer();
  try {
    const hello = new Promise((resolve) => bridge.on('hello', resolve));
    let ticks = 0;
    const enough = new Promise((resolve) => {
      bridge.on('tick', (tick) => {
        for (const f of tick.frames) player.push(f, tick.t_s, nowS());
        if (tick.frames.length > 0 && ++ticks === 20) resolve();
      });
    });
    assert.equal((await hello).world.world_id, 'columns');
    await enough;
    const frame = player.sample('walker', nowS());
    assert.ok(frame, 'the walker, played back');
    assert.ok(Number.isFinite(frame.head.yaw_deg) && Number.isFinite(frame.left_eye.pitch_deg));
    assert.ok(Number.isFinite(player.renderTimeS()));

    const reply = await bridge.request({ kind: 'glance', character: 'walker', object: 'gold-sphere' });
    assert.equal(reply.ok, true, JSON.stringify(reply));
    assert.ok(['OUTCOME_ACCEPTED', 'OUTCOME_LOCK_BUSY'].includes(reply.result.outcome.outcome), reply.result.outcome.outcome);
    const refused = await bridge.profile({ character: 'walker', profile: { p_look_around: 7 } });
    assert.equal(refused.ok, false);
    assert.match(refused.error, /p_look_around/);
  } finally {
    bridge.close();
  }
});
