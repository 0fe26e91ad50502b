#!/usr/bin/env node
// gazecast bridge: watches one gazecast world over gRPC and re-publishes it to browsers
// over WebSocket, the way a web-based multi-user world would consume gazecast. It also
// serves the viewer (client_examples/viewer), and three.js, three-vrm and gazecast-client
// from the viewer's node_modules.
//
//   node bridge.js --server 127.0.0.1:50051 --world columns --token demo --listen 127.0.0.1:8080
//
// One upstream Watch is shared by every browser; a browser that cannot keep up misses
// ticks (latest wins), never the events. Browser -> bridge messages ask for requests and
// profile changes, which the bridge makes as gRPC calls with the world's token:
//   {"type":"request","id":N,"kind":"glance|gaze|monitor|purge","character":C,"object":O}
//   {"type":"profile","id":N,"character":C,"profile":{"gaze_mean_s":2.5,...}}
//     (R32: "profile":{"traits":{"shyness":0.9}} sets a trait)
//   {"type":"conversation","id":N,"action":"start|speaker|end","conversation":ID,
//    "members":[...],"speaker":S}   (R29: StartConversation, SetSpeaker, EndConversation)
//   {"type":"action","id":N,"op":"start|advance|stop","character":C,"action":A,
//    "target_name":T,"object":O,"bindings":{NAME:ID}}   (R33: StartAction with O bound to
//    the target T and any others named in bindings, AdvanceAction, StopAction)
//   {"type":"join","id":N,"character":C,"tracking":{"head":true,"eyes":false},
//    "position":[x,y,z],"heading_deg":H}   (R36: AddCharacter of a person in a headset; a
//    character that exists already is joined again)
//   {"type":"tracked_pose","character":C,"pose":{"t_s","head_position_m":[x,y,z],
//    "head_orientation":[x,y,z,w],"left_eye_dir","right_eye_dir","left_lid","right_lid"}}
//    (R36: no reply; the latest pose of each character goes upstream once per tick on one
//    StreamSnapshots stream, so a 90 Hz headset costs the server one pose a tick)
// Bridge -> browser: "hello" (world, objects, characters, actions under way, action names),
// "state" (the same, a few times a second), "pose_error" (the server refused a tracked pose), "tick" (events, contacts, and with --encoding
// full, the default, frames and awareness; with --encoding compact, the stream's `compact`
// changes for the browser to decode with gazecast-client's CompactDecoder, or `resync`, the
// decoder state to restart from, and awareness), "reply" (to a request), "status" (upstream,
// and `bridge`, this bridge's --name). Several bridges of one world behind nginx are a relay
// tier (docker/router/relay.conf.template): /readyz tells a balancer which can take browsers.
// gazecast-client's connectBridge (client_examples/js) is the browser side of all this.

import { createServer } from 'node:http';
import { hostname } from 'node:os';
import { readFile, stat } from 'node:fs/promises';
import { dirname, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { WebSocketServer } from 'ws';

import { AWARENESS, SNAPSHOT, fanOut } from './fanout.js';
import { CompactDecoder, connect } from './gazecast.js';

const here = dirname(fileURLToPath(import.meta.url));

const { values: options } = parseArgs({
  options: {
    server: { type: 'string', default: '127.0.0.1:50051' },
    world: { type: 'string', default: 'columns' },
    token: { type: 'string', default: '' },
    listen: { type: 'string', default: '127.0.0.1:8080' },
    // Which bridge this is, in its "status" messages (one of several behind a relay).
    name: { type: 'string', default: hostname() },
    viewer: { type: 'string', default: join(here, '..', 'viewer') },
    'rate-hz': { type: 'string', default: '30' },
    'state-hz': { type: 'string', default: '5' },
    encoding: { type: 'string', default: 'full' },
    requesters: {
      type: 'string',
      default: 'viewer,menu,scene,navigation,interest,moving,path,conversation:viewer-chat,viewer-act',
    },
  },
});

const rateHz = Number(options['rate-hz']);
if (!['compact', 'full'].includes(options.encoding)) {
  console.error('bridge: --encoding must be compact or full');
  process.exit(2);
}
const stateHz = Number(options['state-hz']);
if (!(rateHz > 0 && rateHz <= 1000) || !(stateHz > 0 && stateHz <= 60)) {
  console.error('bridge: --rate-hz must be in (0, 1000] and --state-hz in (0, 60]');
  process.exit(2);
}
const [listenHost, listenPort] = splitHostPort(options.listen);
const world = options.world;
const gazecast = connect(options.server, options.token, world);

function splitHostPort(address) {
  const at = address.lastIndexOf(':');
  if (at < 0) {
    console.error(`bridge: --listen must be HOST:PORT, got '${address}'`);
    process.exit(2);
  }
  return [address.slice(0, at), Number(address.slice(at + 1))];
}

// ---- upstream: the world's state and its Watch stream -------------------------------------

let hello = null; // the last "hello" message, sent first to every browser
let upstream = 'connecting';

async function readState() {
  const got = await gazecast.call('GetWorld', { world_id: world, include_state: true });
  return {
    world: got.world, objects: got.objects, characters: got.characters,
    actions: got.actions, action_names: got.action_names, // R33
  };
}

function watch() {
  // Whose events to show (tag controllers are 'tag:NAME': add them with --requesters).
  const requesters = options.requesters.split(',').filter(Boolean);
  readState()
    .then((state) => {
      // R33: the looks of the actions defined by now (their requester is action:NAME).
      for (const name of state.action_names ?? []) {
        if (!requesters.includes(`action:${name}`)) requesters.push(`action:${name}`);
      }
      hello = { type: 'hello', server: options.server, ...state };
      broadcast(hello);
      const compact = options.encoding === 'compact';
      const stream = gazecast.watch({
        world_id: world,
        requesters,
        rate_hz: rateHz,
        encoding: compact ? 'FRAME_ENCODING_COMPACT' : 'FRAME_ENCODING_FULL',
      });
      // A new stream names its keys afresh: every browser starts again from a resync.
      const decoder = new CompactDecoder();
      for (const ws of browsers) ws.needsResync = true;
      setStatus('watching');
      stream.on('data', (message) => {
        const tick = { type: 'tick', skipped: message.skipped_ticks, ...message.tick };
        if (compact) {
          // The browsers decode the changes; the bridge decodes them too, to hand its state
          // to a browser that joins or falls behind.
          tick.compact = message.compact;
          tick[AWARENESS] = decoder.apply(message).awareness;
          // Made once a tick, however many browsers behind need it (a crowd joining or
          // lagging would otherwise make one each, each tick).
          let snapshot = null;
          tick[SNAPSHOT] = () => (snapshot ??= decoder.snapshot());
        }
        fanOut(browsers, tick);
        flushPoses();
      });
      stream.on('error', (error) => {
        setStatus(`watch ended: ${error.details || error.message}`);
        setTimeout(watch, 1000);
      });
      stream.on('end', () => {
        setStatus('watch ended');
        setTimeout(watch, 1000);
      });
    })
    .catch((error) => {
      setStatus(`cannot read world '${world}': ${error.details || error.message}`);
      setTimeout(watch, 1000);
    });
}

function setStatus(text) {
  upstream = text;
  console.log(JSON.stringify({ event: 'upstream', status: text }));
  broadcast({ type: 'status', upstream, bridge: options.name });
}

async function pollState() {
  if (upstream === 'watching' && browsers.size > 0) {
    try {
      const state = await readState();
      hello = { ...hello, ...state };
      broadcast({ type: 'state', ...state });
    } catch {
      // The Watch stream reports the failure and reconnects.
    }
  }
  setTimeout(pollState, 1000 / stateHz);
}

// ---- upstream: tracked poses (R36) ----------------------------------------------------------

const pendingPoses = new Map(); // character -> the latest pose, not yet sent
const poseSenders = new Map(); // character -> the browser sending its poses (told of refusals)
let poseStream = null;

const vec3 = (a) => (Array.isArray(a) ? { x: a[0], y: a[1], z: a[2] } : undefined);
function trackedPose(character, p) {
  const q = p.head_orientation ?? [];
  const pose = {
    character_id: character,
    t_s: p.t_s ?? 0,
    head_position_m: vec3(p.head_position_m),
    head_orientation: { x: q[0], y: q[1], z: q[2], w: q[3] },
  };
  for (const key of ['left_eye_dir', 'right_eye_dir']) if (p[key]) pose[key] = vec3(p[key]);
  for (const key of ['left_lid', 'right_lid']) if (p[key] !== undefined) pose[key] = p[key];
  return pose;
}

// One snapshot of every pose that came since the last tick: at most one a character a tick.
function flushPoses() {
  if (pendingPoses.size === 0) return;
  if (!poseStream) {
    poseStream = gazecast.streamSnapshots((error) => {
      poseStream = null;
      if (!error) return;
      // The server refused a pose (and ended the stream): its browsers hear why.
      const text = JSON.stringify({ type: 'pose_error', error: error.details || error.message });
      for (const ws of new Set(poseSenders.values())) ws.send(text);
    });
  }
  const tracked_poses = [...pendingPoses.entries()].map(([c, p]) => trackedPose(c, p));
  pendingPoses.clear();
  poseStream.write({ snapshot: { world_id: world, kind: 'SNAPSHOT_KIND_DELTA', tracked_poses } });
}

// ---- downstream: browsers ------------------------------------------------------------------

const browsers = new Set();

function broadcast(message) {
  const text = JSON.stringify(message);
  for (const ws of browsers) ws.send(text);
}

const requestCalls = {
  // `priority` (R31, optional): a higher one takes the lock from the holder.
  glance: (m) => ['Immediate', { ...lookFields(m, 'glance'), glance: 'GLANCE_GLANCE', priority: m.priority ?? 0 }],
  gaze: (m) => ['Immediate', { ...lookFields(m, 'gaze'), glance: 'GLANCE_GAZE', priority: m.priority ?? 0 }],
  monitor: (m) => ['Monitor', { ...lookFields(m, 'monitor'), interval_s: m.interval_s ?? 2 }],
  purge: (m) => [
    'Purge',
    { world_id: world, character_id: m.character, target: { object_id: m.object }, purger: 'viewer' },
  ],
};

let requestCount = 0;
function lookFields(m, verb) {
  requestCount += 1;
  return {
    world_id: world,
    character_id: m.character,
    request_id: `viewer-${verb}-${requestCount}`,
    requester: 'viewer',
    // R26: `target_character` aims at another character's eyes instead of an object.
    target: m.target_character ? { character: { character_id: m.target_character } } : { object_id: m.object },
  };
}

// R29: the viewer's conversation controls.
const conversationCalls = {
  start: (m) => ['StartConversation', { world_id: world, conversation_id: m.conversation, members: m.members, speaker: m.speaker ?? '' }],
  speaker: (m) => ['SetSpeaker', { world_id: world, conversation_id: m.conversation, speaker: m.speaker ?? '' }],
  end: (m) => ['EndConversation', { world_id: world, conversation_id: m.conversation }],
};

// R33: the viewer's action controls. The action's own events go to 'viewer-act', which the
// bridge watches; an id that is a character of the world binds that character (R26).
const ACTION_REQUESTER = 'viewer-act';
function actionTarget(id) {
  const character = hello?.characters?.some((c) => c.character_id === id);
  return character ? { character: { character_id: id } } : { object_id: id };
}
const actionCalls = {
  start: (m) => {
    const bindings = Object.fromEntries(Object.entries(m.bindings ?? {}).map(([name, id]) => [name, actionTarget(id)]));
    if (m.target_name) bindings[m.target_name] = actionTarget(m.object);
    return ['StartAction', { world_id: world, character_id: m.character, action_id: m.action, requester: ACTION_REQUESTER, bindings }];
  },
  advance: (m) => ['AdvanceAction', { world_id: world, character_id: m.character, action_id: m.action }],
  stop: (m) => ['StopAction', { world_id: world, character_id: m.character, action_id: m.action }],
};

async function onBrowserMessage(ws, text) {
  let m;
  try {
    m = JSON.parse(text);
  } catch {
    ws.send(JSON.stringify({ type: 'reply', ok: false, error: 'not JSON' }));
    return;
  }
  const reply = (fields) => ws.send(JSON.stringify({ type: 'reply', id: m.id, ...fields }));
  try {
    if (m.type === 'request' && requestCalls[m.kind]) {
      const [method, request] = requestCalls[m.kind](m);
      reply({ ok: true, kind: m.kind, result: await gazecast.call(method, request) });
    } else if (m.type === 'profile') {
      const result = await gazecast.call('UpdateProfile', {
        world_id: world,
        character_id: m.character,
        profile: m.profile,
      });
      reply({ ok: true, kind: 'profile', result });
    } else if (m.type === 'conversation' && conversationCalls[m.action]) {
      const [method, request] = conversationCalls[m.action](m);
      reply({ ok: true, kind: 'conversation', result: await gazecast.call(method, request) });
    } else if (m.type === 'tracked_pose') {
      pendingPoses.set(m.character, m.pose ?? {}); // coalesced: sent with the next tick
      poseSenders.set(m.character, ws);
    } else if (m.type === 'join') {
      const request = {
        world_id: world,
        character_id: m.character,
        body: { position_m: vec3(m.position ?? [0, 0, 0]), heading_deg: m.heading_deg ?? 0 },
        tracking: { head: true, eyes: false, ...(m.tracking ?? {}) },
      };
      try {
        reply({ ok: true, kind: 'join', result: await gazecast.call('AddCharacter', request) });
      } catch (error) {
        if (error.code !== 6) throw error; // ALREADY_EXISTS: the person joins again
        reply({ ok: true, kind: 'join', rejoined: true });
      }
    } else if (m.type === 'action' && actionCalls[m.op]) {
      const [method, request] = actionCalls[m.op](m);
      reply({ ok: true, kind: 'action', op: m.op, result: await gazecast.call(method, request) });
    } else {
      reply({ ok: false, error: `unknown message type '${m.type}' or kind '${m.kind}'` });
    }
  } catch (error) {
    reply({ ok: false, error: error.details || error.message, code: error.code });
  }
}

// ---- HTTP: the viewer's files, its packages, /healthz and /readyz ---------------------------

const viewerRoot = resolve(options.viewer);
const routes = {
  '/vendor/three.module.js': join(viewerRoot, 'node_modules/three/build/three.module.js'),
  '/vendor/three.core.js': join(viewerRoot, 'node_modules/three/build/three.core.js'),
  '/vendor/three-vrm.module.js': join(viewerRoot, 'node_modules/@pixiv/three-vrm/lib/three-vrm.module.js'),
  // A WebXR runtime that emulates a headset (?xr=emulate): the viewer's VR without one.
  '/vendor/iwer.module.js': join(viewerRoot, 'node_modules/iwer/build/iwer.module.js'),
};
// Whole folders under a prefix: gazecast-client's modules import one another by relative path.
const folderRoutes = {
  '/vendor/gazecast-client/': join(viewerRoot, 'node_modules/gazecast-client/src'),
  // three's addons (the viewer's GLTFLoader, which loads VRM avatars, and what it imports).
  '/vendor/three/addons/': join(viewerRoot, 'node_modules/three/examples/jsm'),
};
const types = {
  '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.png': 'image/png',
  '.vrm': 'model/gltf-binary', '.glb': 'model/gltf-binary', // avatars (VRM files are GLB)
};

// The file a path names, or null for one outside what the bridge serves: the viewer's own
// files (not its node_modules) and the routes above.
function fileFor(path) {
  if (routes[path]) return routes[path];
  for (const [prefix, root] of Object.entries(folderRoutes)) {
    if (!path.startsWith(prefix)) continue;
    const file = normalize(join(root, path.slice(prefix.length)));
    return file.startsWith(root + '/') ? file : null;
  }
  const file = normalize(join(viewerRoot, path === '/' ? 'index.html' : path));
  return file.startsWith(viewerRoot + '/') && !file.includes('/node_modules/') ? file : null;
}

async function serveFile(request, response) {
  const path = new URL(request.url, 'http://localhost').pathname;
  if (path === '/healthz' || path === '/readyz') {
    // /healthz (liveness): the bridge serves; `upstream` says whether it is watching.
    // /readyz (readiness, for a relay's or Kubernetes' balancing): 503 until it watches the
    // world and has its state, so no browser is sent to a bridge with nothing to show.
    const ready = upstream === 'watching' && hello !== null;
    response.writeHead(path === '/readyz' && !ready ? 503 : 200, { 'content-type': 'application/json' });
    response.end(
      JSON.stringify({ serving: true, ready, upstream, world, bridge: options.name, browsers: browsers.size }) + '\n',
    );
    return;
  }
  if (path === '/favicon.ico') {
    response.writeHead(204);
    response.end();
    return;
  }
  const file = fileFor(path);
  try {
    if (!file) throw new Error('outside the viewer');
    if (!(await stat(file)).isFile()) throw new Error('not a file');
    response.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream' });
    response.end(await readFile(file));
  } catch {
    response.writeHead(404, { 'content-type': 'text/plain' });
    response.end(`not found: ${path}\n`);
  }
}

const http = createServer((request, response) => {
  serveFile(request, response);
});
const sockets = new WebSocketServer({ server: http, path: '/ws' });
sockets.on('connection', (ws) => {
  ws.needsResync = true; // its first compact tick is the whole state
  browsers.add(ws);
  ws.send(JSON.stringify({ type: 'status', upstream, bridge: options.name }));
  if (hello) ws.send(JSON.stringify(hello));
  ws.on('message', (data) => onBrowserMessage(ws, data.toString()));
  ws.on('close', () => browsers.delete(ws));
});

http.listen(listenPort, listenHost, () => {
  const { port } = http.address();
  console.log(JSON.stringify({ event: 'listening', url: `http://${listenHost}:${port}/`, port }));
  watch();
  pollState();
});

for (const signal of ['SIGINT', 'SIGTERM']) {
  process.on(signal, () => {
    for (const ws of browsers) ws.close(1001, 'bridge shutting down');
    http.close();
    process.exit(0);
  });
}
