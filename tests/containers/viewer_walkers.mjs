// The rig's viewer in headless Chromium, through the bridge container: the page draws the
// driver's two walkers, and they walk (their bodies move between two looks).
//   node viewer_walkers.mjs URL SCREENSHOT.png
// playwright-core comes from the viewer's packages (client_examples/viewer, npm ci).
import { createRequire } from 'node:module';

const require = createRequire(new URL('../../client_examples/viewer/package.json', import.meta.url));
const { chromium } = require('playwright-core');
const [url, screenshot] = process.argv.slice(2);
const walkers = ['looks-around', 'looks-ahead'];

function check(condition, message) {
  if (!condition) {
    console.error(`FAILED: ${message}`);
    process.exit(1);
  }
  console.log(`ok: ${message}`);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  // The bridge shows the world once the driver has created it and added its walkers.
  await page.waitForFunction((names) => window.gazecast?.ticks > 20 &&
    names.every((c) => window.gazecast.frames[c] && window.gazecast.bodies[c]), walkers, { timeout: 60000 });
  check(errors.length === 0, `the viewer runs without page errors (${errors.join('; ')})`);
  const where = () => page.evaluate((names) => names.map((c) => window.gazecast.bodies[c].pose.position_m), walkers);
  const first = await where();
  // Walking at 1.2 m/s, each walker covers a metre in under a second; body states reach the
  // page a few times a second.
  await page.waitForFunction(({ names, start }) => names.every((c, i) => {
    const p = window.gazecast.bodies[c].pose.position_m;
    return Math.hypot(p.x - start[i].x, p.z - start[i].z) > 0.5;
  }), { names: walkers, start: first }, { timeout: 30000 });
  const then = await where();
  console.log(`ok: both walkers walk: ${walkers.map((c, i) =>
    `${c} (${first[i].x.toFixed(1)}, ${first[i].z.toFixed(1)}) -> (${then[i].x.toFixed(1)}, ${then[i].z.toFixed(1)})`).join(', ')}`);
  const png = await page.screenshot({ path: screenshot });
  check(png.length > 20000, `the page draws the scene (${screenshot}, ${png.length} bytes)`);
} finally {
  await browser.close();
}
