#!/usr/bin/env node
// play_scene.js: a scene played into a gazecast server in real time, so that a bridge and its
// viewers watch it as it happens (scenes/vr-meeting.json's people in headsets, say). It reads
// the calls gazecast-scene-calls prints (a STEPPED world, its objects and characters, the
// script's steps and poses, and the Steps between them) and makes them, each Step when its
// ticks are due at the scene's tick rate:
//
//   gazecast-scene-calls scenes/vr-meeting.json --world meeting | node play_scene.js --server 127.0.0.1:50051
//
// Prints {"event":"world_created","world_id":...,"access_token":...} once the world exists
// (the bridge needs its token), and {"event":"played","calls":N} at the end.
import { createInterface } from 'node:readline';
import { parseArgs } from 'node:util';
import { connect } from './gazecast.js';

const { values: options } = parseArgs({ options: { server: { type: 'string', default: '127.0.0.1:50051' } } });
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

let api = connect(options.server, '', null);
let tickHz = 60;
let due = performance.now();
let calls = 0;
for await (const line of createInterface({ input: process.stdin })) {
  if (!line.trim()) continue;
  const { rpc, request } = JSON.parse(line);
  if (rpc === 'CreateWorld') {
    const created = await api.call('CreateWorld', request);
    tickHz = request.tick_hz || 60;
    api.close();
    api = connect(options.server, created.access_token, request.world_id);
    console.log(JSON.stringify({ event: 'world_created', world_id: request.world_id, access_token: created.access_token }));
    due = performance.now();
  } else {
    if (rpc === 'Step') {
      due += (1000 * (request.ticks || 1)) / tickHz;
      const wait = due - performance.now();
      if (wait > 0) await sleep(wait);
    }
    await api.call(rpc, request);
  }
  calls += 1;
}
console.log(JSON.stringify({ event: 'played', calls }));
api.close();
