// relay_bench: the relay tier on loopback. A gazecast-server with a world of 100 characters
// among 50 objects (REALTIME, 60 Hz), two bridges watching it (compact frames, 30 Hz, and
// the world's state once a second, --state-hz 1: at the default 5 Hz the state messages,
// not the ticks, are most of the bytes), nginx in front of them as
// docker/router/relay.conf.template writes it, and 1,000 WebSocket
// browsers through nginx (500 a bridge). It measures what the browsers got against what
// their bridges' rate offers, the tick-to-browser delay (each tick's arrival against the
// earliest arrival of any tick, for the world clock's offset), the Immediate-to-frame delay
// of a request made through the relay, and what the server pays: its CPU with every browser
// against with one a bridge (two watchers either way), and its watcher count.
//
//   node bench/relay_bench.mjs [--server BUILD/server/app/gazecast-server] [--browsers 1000]
//                              [--seconds 10] [--characters 100]
// Prints one JSON line. Needs nginx (/usr/sbin/nginx) and the Node examples' packages
// (client_examples/node: npm ci).
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const require = createRequire(join(root, 'client_examples/node/package.json'));
const WebSocket = require('ws');

const { values: options } = parseArgs({
  options: {
    server: { type: 'string', default: join(root, 'build-bench/server/app/gazecast-server') },
    browsers: { type: 'string', default: '1000' },
    seconds: { type: 'string', default: '10' },
    characters: { type: 'string', default: '100' },
  },
});
const browsers = Number(options.browsers);
const seconds = Number(options.seconds);
const characters = Number(options.characters);
const bridgeRateHz = 30;
const work = mkdtempSync(join(tmpdir(), 'relay-bench-'));
const children = [];
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => process.exit(1));
const progress = (what) => console.error(`relay_bench: ${what}`);
process.on('exit', () => {
  for (const child of children) child.kill('SIGKILL');
  if (!process.env.RELAY_BENCH_KEEP) rmSync(work, { recursive: true, force: true });
});

function freePort() {
  return new Promise((resolve) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

// Starts a process and resolves with the first stdout line that `match` accepts.
function start(command, args, match) {
  const child = spawn(command, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  children.push(child);
  return new Promise((resolve, reject) => {
    let buffered = '';
    child.stdout.on('data', (chunk) => {
      buffered += chunk;
      for (let at = buffered.indexOf('\n'); at >= 0; at = buffered.indexOf('\n')) {
        const line = buffered.slice(0, at);
        buffered = buffered.slice(at + 1);
        const got = match(line);
        if (got !== undefined) resolve({ child, got });
      }
    });
    child.on('exit', (code) => reject(new Error(`${command} exited ${code}`)));
  });
}

// CPU seconds (user + system) a process and its children (nginx's workers) have used.
function cpuSeconds(pid) {
  const fields = readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
  let seconds = (Number(fields[11]) + Number(fields[12])) / 100; // utime, stime (100 Hz ticks)
  const children = readFileSync(`/proc/${pid}/task/${pid}/children`, 'utf8').trim();
  for (const child of children ? children.split(' ') : []) seconds += cpuSeconds(Number(child));
  return seconds;
}

// The browsers' side as cheap as it can be, so that the bench measures the relay rather than
// its own one Node thread: no per-byte UTF-8 check, no compression.
const BROWSER_OPTIONS = { skipUTF8Validation: true, perMessageDeflate: false };
const sleep = (s) => new Promise((resolve) => setTimeout(resolve, 1000 * s));
const percentile = (values, p) => {
  if (values.length === 0) return 0;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.round(p * (sorted.length - 1))];
};

// ---- the world: a grid of characters among objects, as a scene ---------------------------
const scene = { seed: 1, tick_hz: 60, characters: [], objects: [] };
for (let i = 0; i < characters; ++i) {
  scene.characters.push({ id: `c${i}`, position: [(i % 10) * 2, 0, Math.floor(i / 10) * 2], heading_deg: 0 });
}
for (let i = 0; i < 50; ++i) {
  scene.objects.push({ id: `o${i}`, position: [(i % 10) * 2 + 1, 1, Math.floor(i / 10) * 4 + 1], interest: 0.5 });
}
writeFileSync(join(work, 'world.json'), JSON.stringify(scene));

const grpcPort = await freePort();
const metricsPort = await freePort();
const server = await start(
  options.server,
  ['--listen', `127.0.0.1:${grpcPort}`, '--metrics-listen', `127.0.0.1:${metricsPort}`, '--world-id', 'relay',
    '--world-scene', join(work, 'world.json'), '--world-token', 'bench', '--log-level', 'warn'],
  (line) => (line.includes('"listening"') ? true : undefined),
);

const bridgePorts = [];
for (const name of ['bridge-1', 'bridge-2']) {
  const { got: port } = await start(
    process.execPath,
    [join(root, 'client_examples/node/bridge.js'), '--server', `127.0.0.1:${grpcPort}`, '--world', 'relay',
      '--token', 'bench', '--listen', '127.0.0.1:0', '--encoding', 'compact', '--rate-hz', String(bridgeRateHz),
      '--name', name, '--state-hz', '1'],
    (line) => (line.includes('"listening"') ? JSON.parse(line).port : undefined),
  );
  bridgePorts.push(port);
}

// ---- nginx, the relay, from the template the router image renders --------------------------
const relayPort = await freePort();
mkdirSync(join(work, 'temp'));
const servers = bridgePorts.map((p) => `server 127.0.0.1:${p} max_fails=1 fail_timeout=5s;`).join(' ');
writeFileSync(
  join(work, 'relay.conf'),
  readFileSync(join(root, 'docker/router/relay.conf.template'), 'utf8')
    .replaceAll('${GAZECAST_BRIDGES}', servers)
    .replaceAll('${GAZECAST_ROUTER_LISTEN}', `127.0.0.1:${relayPort}`)
    .replaceAll('${GAZECAST_ROUTER_ACCESS_LOG}', join(work, 'access.log')),
);
const t = join(work, 'temp');
writeFileSync(
  join(work, 'nginx.conf'),
  `${process.getuid() === 0 ? 'user root;' : ''}
worker_processes 1;
daemon off;
pid ${work}/nginx.pid;
error_log ${work}/error.log warn;
events { worker_connections 4096; }
http {
  client_body_temp_path ${t}/body; proxy_temp_path ${t}/proxy; fastcgi_temp_path ${t}/fastcgi;
  uwsgi_temp_path ${t}/uwsgi; scgi_temp_path ${t}/scgi;
  include ${work}/relay.conf;
}
`,
);
const nginx = spawn('/usr/sbin/nginx', ['-e', join(work, 'error.log'), '-p', work, '-c', join(work, 'nginx.conf')], { stdio: 'inherit' });
nginx.on('exit', (code) => console.error('nginx exited', code, readFileSync(join(work, 'error.log'), 'utf8')));
children.push(nginx);

async function readyThroughRelay() {
  let last = '';
  for (let i = 0; i < 100; ++i) {
    try {
      const r = await fetch(`http://127.0.0.1:${relayPort}/readyz`);
      if (r.ok) return;
      last = `HTTP ${r.status}: ${await r.text()}`;
    } catch (e) {
      last = e.cause?.message ?? e.message; // nginx still starting
    }
    await sleep(0.1);
  }
  throw new Error(`the relay never answered /readyz: ${last}`);
}
await readyThroughRelay();
progress('the relay answers; bridges watching');
await sleep(2); // both bridges watching, the world past its first sweeps

async function watchers() {
  const text = await (await fetch(`http://127.0.0.1:${metricsPort}/metrics`)).text();
  return Number(/^gazecast_watchers (\d+)/m.exec(text)?.[1] ?? -1);
}

// ---- the server's cost with one browser a bridge -----------------------------------------
// (A bridge with browsers also reads the world's state a few times a second, --state-hz.)
const pair = [new WebSocket(`ws://127.0.0.1:${relayPort}/ws`, BROWSER_OPTIONS), new WebSocket(`ws://127.0.0.1:${relayPort}/ws`, BROWSER_OPTIONS)];
await Promise.all(pair.map((ws) => new Promise((resolve) => ws.on('open', resolve))));
await sleep(1);
const quietStart = cpuSeconds(server.child.pid);
await sleep(seconds / 2);
const quietCores = (cpuSeconds(server.child.pid) - quietStart) / (seconds / 2);
for (const ws of pair) ws.terminate();
progress('measured the server with one browser a bridge');

// ---- the browsers ----------------------------------------------------------------------------
const tSRe = /"t_s":([0-9.e+-]+)/;
let offset = Infinity; // min over messages of (arrival - world time): the clock offset
const arrivals = []; // (arrival s, t_s) of a sample of the browsers' ticks
const perBridge = {};
let counting = false;
const received = new Array(browsers).fill(0);
const sockets = [];
await new Promise((resolve, reject) => {
  let open = 0;
  for (let i = 0; i < browsers; ++i) {
    const ws = new WebSocket(`ws://127.0.0.1:${relayPort}/ws`, BROWSER_OPTIONS);
    sockets.push(ws);
    ws.on('message', (data) => {
      const text = data.toString();
      if (text.startsWith('{"type":"status"')) {
        const bridge = JSON.parse(text).bridge;
        if (bridge && ws.bridge === undefined) {
          ws.bridge = bridge;
          perBridge[bridge] = (perBridge[bridge] ?? 0) + 1;
        }
        return;
      }
      if (!text.startsWith('{"type":"tick"')) return;
      if (!counting) return;
      received[i] += 1;
      if (i % 10 === 0) {
        const now = performance.now() / 1000;
        const tS = Number(tSRe.exec(text)?.[1]);
        offset = Math.min(offset, now - tS);
        arrivals.push(now - tS);
      }
      if (i === 0) onProbeTick(text);
    });
    ws.on('open', () => {
      if (++open === browsers) resolve();
    });
    ws.on('error', reject);
  }
});
progress(`${browsers} browsers connected`);
await sleep(1); // every browser past its resync
const serverWatchers = await watchers();

// The probe: browser 0 asks for a glance through the relay every 250 ms (one at a time),
// timed until a tick of its own brings the look's STARTED (the only requests are its own).
let asked = null; // { character, at } of the request awaiting its STARTED
const immediateMs = [];
let probeId = 0;
function onProbeTick(text) {
  if (asked === null || !text.includes('EVENT_KIND_STARTED')) return;
  for (const e of JSON.parse(text).events ?? []) {
    if (e.event === 'EVENT_KIND_STARTED' && e.character_id === asked.character) {
      immediateMs.push(performance.now() - asked.at);
      asked = null;
      return;
    }
  }
}
const probe = setInterval(() => {
  if (asked !== null && performance.now() - asked.at < 2000) return; // still waiting
  probeId += 1;
  asked = { character: `c${probeId % characters}`, at: performance.now() };
  sockets[0].send(JSON.stringify({
    type: 'request', id: probeId, kind: 'glance', character: asked.character, object: `o${probeId % 50}`,
  }));
}, 250);

counting = true;
const busyStart = cpuSeconds(server.child.pid);
const bridgeStart = children.slice(1, 3).map((c) => cpuSeconds(c.pid));
const nginxStart = cpuSeconds(nginx.pid);
const clientStart = process.cpuUsage();
const windowStart = performance.now();
await sleep(seconds);
const elapsed = (performance.now() - windowStart) / 1000;
counting = false;
clearInterval(probe);
const busyCores = (cpuSeconds(server.child.pid) - busyStart) / elapsed;
const bridgeCores = children.slice(1, 3).map((c, k) => (cpuSeconds(c.pid) - bridgeStart[k]) / elapsed);
const nginxCores = (cpuSeconds(nginx.pid) - nginxStart) / elapsed;
const clientUsage = process.cpuUsage(clientStart);
const clientCores = (clientUsage.user + clientUsage.system) / 1e6 / elapsed; // this process: the browsers

const total = received.reduce((a, b) => a + b, 0);
const delays = arrivals.map((a) => 1000 * (a - offset));
console.log(JSON.stringify({
  characters,
  browsers,
  bridges: 2,
  browsers_per_bridge: perBridge,
  seconds: Number(elapsed.toFixed(2)),
  offered_messages_per_s: browsers * bridgeRateHz,
  delivered_messages_per_s: Math.round(total / elapsed),
  delivered_over_offered: Number((total / elapsed / (browsers * bridgeRateHz)).toFixed(3)),
  slowest_browser_over_offered: Number((Math.min(...received) / elapsed / bridgeRateHz).toFixed(3)),
  tick_to_browser_ms_p50: Number(percentile(delays, 0.5).toFixed(2)),
  tick_to_browser_ms_p99: Number(percentile(delays, 0.99).toFixed(2)),
  immediate_to_frame_ms_p50: Number(percentile(immediateMs, 0.5).toFixed(2)),
  immediate_to_frame_ms_p99: Number(percentile(immediateMs, 0.99).toFixed(2)),
  probes: immediateMs.length,
  server_watchers: serverWatchers,
  server_cores_one_browser_a_bridge: Number(quietCores.toFixed(3)),
  server_cores_all_browsers: Number(busyCores.toFixed(3)),
  server_all_over_one_a_bridge: Number((busyCores / Math.max(quietCores, 1e-3)).toFixed(3)),
  bridge_cores: bridgeCores.map((c) => Number(c.toFixed(3))),
  nginx_cores: Number(nginxCores.toFixed(3)),
  browsers_process_cores: Number(clientCores.toFixed(3)),
}));
for (const ws of sockets) ws.terminate();
process.exit(0);
