// The viewer in headless Chromium against a running bridge and server: the page draws the
// world, and a character's head turns when an Immediate request is sent from the page's
// menu. Needs GAZECAST_VIEWER_URL (the bridge's address); writes screenshots to
// GAZECAST_SCREENSHOTS (default: the system's temp directory).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { countPixels, launchChromium } from './browser.js';

const url = process.env.GAZECAST_VIEWER_URL;
const shots = process.env.GAZECAST_SCREENSHOTS ?? tmpdir();
const character = process.env.GAZECAST_VIEWER_CHARACTER ?? 'ann';

// Takes a screenshot and measures it: how many distinct colours it has (is anything drawn),
// and how many pixels of the two views (left of the side panel) are the red the viewer
// gives the immediate channel (#ff5a4e: the gaze ray and the focus glow of an Immediate).
async function measure(page, path) {
  const png = await page.screenshot({ path });
  const panelLeft = await page.evaluate(() => document.getElementById('panel').getBoundingClientRect().left);
  return countPixels(page, png, (data, width, panelLeft) => {
    const colours = new Set();
    let immediate = 0;
    for (let i = 0; i < data.length; i += 4) {
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      if (i % 28 === 0) colours.add((r << 16) | (g << 8) | b);
      const x = (i / 4) % width;
      // Red, as the immediate channel is drawn (lit, blended): not the orange of monitors,
      // the gold of objects or the skin of heads, which all have far more green.
      if (x < panelLeft && r > 150 && g < 140 && r > g + 70 && r > b + 70) immediate += 1;
    }
    return { colours: colours.size, immediate };
  }, panelLeft);
}

async function launch() {
  assert.ok(url, 'GAZECAST_VIEWER_URL must name the bridge');
  mkdirSync(shots, { recursive: true });
  return launchChromium();
}

test('a character turns its head to an object glanced at from the menu', { timeout: 90000 }, async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 720 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForFunction((c) => window.gazecast?.ticks > 20 && window.gazecast.frames[c], character, { timeout: 30000 });
    await page.selectOption('#character', character);
    assert.deepEqual(errors, []);
    assert.ok(Object.keys(await page.evaluate(() => window.gazecast.objects)).length > 0, 'objects drawn');

    const before = await measure(page, join(shots, 'viewer-before.png'));
    assert.ok(before.colours > 50, `the page draws something (${before.colours} colours)`);
    // Gazes of 8 s on average, so the look is still on when the (slow, software-rendered)
    // screenshot below is taken, however loaded the machine.
    await page.locator('input[name="gaze_mean_s"]').fill('8');
    await page.waitForFunction(() => window.gazecast.lastReply?.kind === 'profile', null, { timeout: 5000 });
    await page.evaluate(() => { window.gazecast.lastReply = null; });

    // An object well to one side of the character, away from where it looks now: the head
    // must turn to look at it.
    const findTarget = (c) => {
      const s = window.gazecast;
      // Head yaw relative to the body's heading: the shoulders' turn plus the neck's.
      const headInBody = (f) => (f.shoulder_yaw_deg ?? 0) + (f.head.yaw_deg ?? 0);
      const pose = s.bodies[c].pose;
      let best = null;
      for (const [id, o] of Object.entries(s.objects)) {
        const dx = o.state.position_m.x - pose.position_m.x;
        const dz = o.state.position_m.z - pose.position_m.z;
        const bearing = (Math.atan2(dx, dz) * 180) / Math.PI - pose.heading_deg;
        const b = ((bearing + 540) % 360) - 180;
        // Ahead by at least 1.5 m, so it stays in front (R9 refuses what is too close).
        const ahead = Math.hypot(dx, dz) * Math.cos((b * Math.PI) / 180);
        // Away from where the head points now, so the turn is the request's doing.
        const away = Math.abs(b - headInBody(s.frames[c])) > 30;
        if (Math.abs(b) > 30 && Math.abs(b) < 75 && ahead > 1.5 && away && (!best || Math.hypot(dx, dz) < best.distance)) {
          // The head's yaw read here, with the bearing: by the click it may have moved on.
          best = { id, bearing: b, distance: Math.hypot(dx, dz), headYaw: headInBody(s.frames[c]) };
        }
      }
      return best;
    };
    // If the character walks, wait (bounded) until an object is well to a side.
    const handle = await page.waitForFunction(findTarget, character, { timeout: 20000 });
    const target = await handle.jsonValue();
    const yawBefore = target.headYaw;

    // Open the menu by clicking the object in the top view, then choose Gaze.
    const at = await page.evaluate((id) => window.gazecast.screenPositionOf(id, 'top'), target.id);
    await page.mouse.click(at.x, at.y);
    await page.waitForSelector('#menu:not([hidden])', { timeout: 5000 });
    assert.match(await page.textContent('#menu-title'), new RegExp(`${character} → ${target.id}`));
    await page.click('#menu button[data-kind="gaze"]');
    await page.waitForFunction(() => window.gazecast.lastReply, null, { timeout: 5000 });
    const reply = await page.evaluate(() => window.gazecast.lastReply);
    assert.equal(reply.ok, true, JSON.stringify(reply));
    const poseNow = await page.evaluate((c) => window.gazecast.bodies[c].pose, character);
    assert.equal(reply.result.outcome.outcome, 'OUTCOME_ACCEPTED', JSON.stringify({ reply, target, poseNow }));
    const requestId = reply.result.outcome.request_id;

    // The stream shows it: STARTED, then the head turned toward the object's side.
    await page.waitForFunction((id) => window.gazecast.events.some((e) => e.event?.request_id === id && e.event.event === 'EVENT_KIND_ARRIVED'), requestId, { timeout: 10000 });
    const after = await page.evaluate((c) => window.gazecast.frames[c], character);
    assert.equal(after.focus.object_id, target.id);
    assert.equal(after.source, 'SOURCE_IMMEDIATE');
    // Toward the object: the head ends nearer its bearing than it was when the object was
    // chosen (R22 may leave part of the shift to the eyes, so not necessarily on it).
    const yawAfter = (after.shoulder_yaw_deg ?? 0) + (after.head.yaw_deg ?? 0);
    assert.ok(Math.sign(yawAfter) === Math.sign(target.bearing) &&
      Math.abs(yawAfter - target.bearing) < Math.abs(yawBefore - target.bearing) - 10,
      `head yaw ${yawBefore.toFixed(1)} -> ${yawAfter.toFixed(1)} toward a bearing of ${target.bearing.toFixed(1)}`);
    assert.equal(await page.textContent('#source'), 'immediate');
    assert.equal(await page.textContent('#focus'), target.id);
    // The screenshot shows it too: the immediate channel's colour appears in the views, once
    // the frame player (R35), a delay behind the newest tick, draws the look (a slow software
    // renderer handles ticks in bursts, which can put the drawn frame well behind).
    await page.waitForFunction((c) => window.gazecast.drawn?.[c]?.source === 'SOURCE_IMMEDIATE', character, { timeout: 10000 });
    console.log(`screenshots: ${before.colours} colours, ${before.immediate} immediate-coloured pixels before`);
    const shown = await measure(page, join(shots, 'viewer-after.png'));
    console.log(`screenshots: ${shown.colours} colours, ${shown.immediate} immediate-coloured pixels after`);
    assert.ok(shown.colours > 50, `the page draws something (${shown.colours} colours)`);
    assert.ok(shown.immediate > 100 && shown.immediate > 3 * before.immediate,
      `immediate-coloured pixels in the views: ${before.immediate} before, ${shown.immediate} after`);

    // A profile slider updates the character live.
    await page.evaluate(() => { window.gazecast.lastReply = null; });
    await page.locator('input[name="gaze_mean_s"]').fill('3.5');
    await page.waitForFunction(() => window.gazecast.lastReply?.kind === 'profile', null, { timeout: 5000 });
    const profile = await page.evaluate(() => window.gazecast.lastReply);
    assert.equal(profile.ok, true, JSON.stringify(profile));
    assert.equal(profile.result.profile.gaze_mean_s, 3.5);
    // R41: the perception rate slider likewise.
    await page.evaluate(() => { window.gazecast.lastReply = null; });
    await page.locator('input[name="perception_hz"]').fill('10');
    await page.waitForFunction(() => window.gazecast.lastReply?.kind === 'profile', null, { timeout: 5000 });
    const rate = await page.evaluate(() => window.gazecast.lastReply);
    assert.equal(rate.ok, true, JSON.stringify(rate));
    assert.equal(rate.result.profile.perception_hz, 10);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});

// Counts the pixels of an element's screenshot within 40 of each given colour, its warm
// (skin-like, however lit) pixels and its distinct colours.
async function colourCounts(page, selector, path, wanted) {
  const png = await page.locator(selector).screenshot({ path });
  return countPixels(page, png, (data, width, wanted) => {
    const counts = Object.fromEntries(Object.keys(wanted).map((k) => [k, 0]));
    const colours = new Set();
    let warm = 0;
    for (let i = 0; i < data.length; i += 4) {
      colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
      if (data[i] > 70 && data[i] > data[i + 2] + 20 && data[i] >= data[i + 1] && data[i + 1] > data[i + 2]) warm += 1;
      for (const [name, [r, g, b]] of Object.entries(wanted)) {
        if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < 40) counts[name] += 1;
      }
    }
    return { ...counts, warm, colours: colours.size };
  }, wanted);
}

test('the face close-up blinks and the strip chart traces eyes, head and shoulders', { timeout: 90000 }, async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    // R20: never 10 s without a blink at the default rate; the chart keeps 10 s.
    // Six seconds of traces: enough looks that the eyes leave the head's centre line, where
    // the head's trace would hide theirs.
    await page.waitForFunction((c) => (window.gazecast.blinksSeen[c] ?? 0) >= 1 && window.gazecast.chart?.seconds > 6,
      character, { timeout: 20000 });
    const frame = await page.evaluate((c) => window.gazecast.frames[c], character);
    assert.equal(frame.has_lids, true);
    assert.match(await page.textContent('#lids'), /^\d\.\d\d \/ \d\.\d\d$/);

    const face = await colourCounts(page, '#face', join(shots, 'viewer-face.png'), { iris: [0x1b, 0x3a, 0x5c] });
    assert.ok(face.colours > 30 && face.warm > 2000, `the face close-up draws the head: ${JSON.stringify(face)}`);
    const chart = await colourCounts(page, '#chart', join(shots, 'viewer-chart.png'), {
      eyes: [0x57, 0xd0, 0x7a], head: [0xff, 0x9d, 0x45], blink: [0xff, 0x4d, 0x4d],
    });
    assert.ok(chart.eyes > 30 && chart.head > 30 && chart.blink > 5, `the chart draws its traces: ${JSON.stringify(chart)}`);

    // R26, R28: ann and bo gaze at each other's eyes: eye contact, in the panel and drawn
    // as a gold line between the faces.
    for (const [from, to] of [['ann', 'bo'], ['bo', 'ann']]) {
      const reply = await page.evaluate(([a, b]) => window.gazecast.lookAtCharacter('gaze', a, b), [from, to]);
      assert.equal(reply.ok, true, JSON.stringify(reply));
    }
    await page.waitForFunction(() => window.gazecast.frames.ann?.eye_contact === 'bo' && window.gazecast.frames.bo?.eye_contact === 'ann',
      null, { timeout: 5000 });
    // The panel and the drawing follow the frames at the page's pace, a few frames a second
    // under software rendering beside a sanitizer build: waits of 10 s, not 2.
    await page.waitForFunction(() => document.getElementById('social').textContent === 'bo · eye contact', null, { timeout: 10000 });
    assert.equal(await page.textContent('#lookedby'), 'bo');
    // One line for the pair, drawn by the rig of the lower id (its pixels depend on the
    // camera; the screenshot is kept for a look).
    await page.waitForFunction(() => window.gazecast.contactsDrawn.ann === 'bo' && !window.gazecast.contactsDrawn.bo,
      null, { timeout: 10000 });
    await page.screenshot({ path: join(shots, 'viewer-contact.png') });

    // R32: a trait slider sets the trait, which the profile keeps.
    await page.evaluate(() => { window.gazecast.lastReply = null; });
    await page.locator('#traits input[name="shyness"]').fill('0.9');
    await page.waitForFunction(() => window.gazecast.lastReply?.kind === 'profile', null, { timeout: 5000 });
    const shy = await page.evaluate(() => window.gazecast.lastReply);
    assert.equal(shy.ok, true, JSON.stringify(shy));
    assert.equal(shy.result.profile.traits.shyness, 0.9);
    // R29: a conversation with the selected character speaking: the others look at it by
    // the conversation's requests, whose events the panel lists.
    const speaker = await page.evaluate(() => window.gazecast.selected);
    const talk = await page.evaluate(() => window.gazecast.talk('start'));
    assert.equal(talk.ok, true, JSON.stringify(talk));
    assert.equal(await page.textContent('#speaker'), `${speaker} speaks`);
    await page.waitForFunction((s) => window.gazecast.events.some(({ event: e }) => e?.requester === 'conversation:viewer-chat' &&
      e.event === 'EVENT_KIND_ARRIVED' && e.character_id !== s), speaker, { timeout: 10000 });
    const ended = await page.evaluate(() => window.gazecast.talk('end'));
    assert.equal(ended.ok, true, JSON.stringify(ended));

    // With the paper's eyes (blink rate 0) the lids stay open.
    await page.evaluate((c) => window.gazecast.setProfile(c, { blink_rate_per_min: 0, p_gaze_evoked_blink: 0, lid_pitch_follow: 0 }), character);
    await page.waitForFunction((c) => window.gazecast.frames[c]?.has_lids === false, character, { timeout: 5000 });
    assert.equal(await page.textContent('#lids'), 'none (paper eyes)');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});
