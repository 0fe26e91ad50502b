// The relay tier through nginx: browsers' WebSockets spread over the bridges, and each gets
// the world's ticks from the bridge it landed on.
//   node relay_spread.mjs WS_URL SOCKETS
// ws comes from the Node examples' packages (client_examples/node, npm ci).
import { createRequire } from 'node:module';

const require = createRequire(new URL('../../client_examples/node/package.json', import.meta.url));
const WebSocket = require('ws');
const [url, count = '8'] = process.argv.slice(2);
const sockets = Number(count);

function check(condition, message) {
  if (!condition) {
    console.error(`FAILED: ${message}`);
    process.exit(1);
  }
  console.log(`ok: ${message}`);
}

// One browser: which bridge it reached, once it has had three ticks.
function browser() {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url);
    let bridge = null;
    let ticks = 0;
    const timer = setTimeout(() => reject(new Error(`no 3 ticks within 30 s (bridge ${bridge})`)), 30000);
    ws.on('message', (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === 'status' && m.bridge) bridge = m.bridge;
      if (m.type === 'tick' && ++ticks === 3) {
        clearTimeout(timer);
        ws.close();
        resolve(bridge);
      }
    });
    ws.on('error', (e) => {
      clearTimeout(timer);
      reject(e);
    });
  });
}

const opened = [];
for (let i = 0; i < sockets; ++i) opened.push(browser());
const bridges = await Promise.all(opened).catch((e) => check(false, `a browser through the relay: ${e.message}`));
const counts = {};
for (const b of bridges) counts[b] = (counts[b] ?? 0) + 1;
check(bridges.every(Boolean), `${sockets} browsers through the relay each named its bridge and had ticks`);
check(Object.keys(counts).length >= 2, `the relay spread them over the bridges: ${JSON.stringify(counts)}`);
