// The viewer in a headset (R36, R40), in headless Chromium with a Meta Quest 3 emulated by the
// iwer package (?xr=emulate): the page enters an immersive-vr session and renders its frames;
// moving the emulated headset moves the person's tracked character on the server (GetWorld,
// through the bridge's state); a model character told to gaze at the person's eyes fixates
// within 3 cm of the headset's eye midpoint; and facing each other, both hold eye contact.
// Needs GAZECAST_VIEWER_URL (the bridge's address, on tests/clients/viewer_room.json: ann at
// the origin facing +Z).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { launchChromium } from './browser.js';

const url = process.env.GAZECAST_VIEWER_URL;
const model = process.env.GAZECAST_VIEWER_CHARACTER ?? 'ann';
const person = 'visitor';

test('a person in an emulated headset joins, moves, is looked at and holds eye contact', { timeout: 120000 }, async () => {
  assert.ok(url, 'GAZECAST_VIEWER_URL must name the bridge');
  const browser = await launchChromium();
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 700 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    // The person stands 1.2 m in front of ann, facing her (heading 180: toward -Z).
    const at = `${url}${url.includes('?') ? '&' : '?'}xr=emulate&vr_character=${person}&vr_at=0,1.2,180`;
    await page.goto(at);
    await page.waitForFunction((c) => window.gazecast?.ticks > 10 && window.gazecast.frames[c], model, { timeout: 30000 });
    await page.waitForFunction(() => !document.getElementById('enter-vr').disabled, null, { timeout: 10000 });
    await page.click('#enter-vr');
    await page.waitForFunction(() => window.gazecast.vr?.presenting && window.gazecast.vr.xrFrames > 10, null, { timeout: 30000 });
    assert.equal(await page.evaluate(() => window.gazecast.vr.error), null);

    // Moving the headset moves the tracked character on the server.
    await page.evaluate(() => window.gazecast.xrDevice.position.set(0.3, 1.6, 0));
    await page.waitForFunction((c) => {
      const body = window.gazecast.bodies[c]?.pose;
      return body && Math.abs(body.position_m.x - 0.3) < 0.02 && Math.abs(body.position_m.z - 1.2) < 0.02 &&
        Math.abs(body.eye_height_m - 1.6) < 0.02;
    }, person, { timeout: 20000 }).catch(async (e) => {
      const seen = await page.evaluate((c) => ({ vr: { ...window.gazecast.vr, camera: undefined },
        body: window.gazecast.bodies[c], events: window.gazecast.events.slice(-5) }), person);
      throw new Error(`${e.message}: ${JSON.stringify(seen)}`);
    });
    const sent = await page.evaluate(() => ({ poses: window.gazecast.vr.posesSent, ticks: window.gazecast.ticks }));
    assert.ok(sent.poses <= sent.ticks + 1, `at most one pose a tick (${sent.poses} for ${sent.ticks})`);

    // Long looks, so that they last while measured.
    for (const c of [model, person]) {
      const reply = await page.evaluate((c) => window.gazecast.setProfile(c, { gaze_mean_s: 30, gaze_sd_s: 0 }), c);
      assert.ok(reply.ok, reply.error);
    }
    // ann gazes at the person's eyes (R26): her fixation within 3 cm of the headset's eyes.
    const asked = await page.evaluate(([m, p]) => window.gazecast.lookAtCharacter('gaze', m, p), [model, person]);
    assert.ok(asked.ok, asked.error);
    const worst = await page.evaluate(async ([m, p]) => {
      const s = window.gazecast;
      const fixating = () => s.frames[m]?.phase === 'PHASE_FIXATING' && s.frames[m].focus?.character_id === p;
      for (let waited = 0; !fixating(); waited += 50) {
        if (waited > 15000) throw new Error(`ann never fixated the person: ${JSON.stringify(s.frames[m]?.focus)}`);
        await new Promise((r) => setTimeout(r, 50));
      }
      let worst = 0;
      for (let tick = s.ticks, seen = 0; seen < 30; ) {
        await new Promise((r) => setTimeout(r, 20));
        if (s.ticks === tick) continue;
        tick = s.ticks;
        seen += 1;
        const f = s.frames[m].fixation_m;
        const [x, y, z] = s.vr.head;
        worst = Math.max(worst, Math.hypot(f.x - x, f.y - y, f.z - z));
      }
      return worst;
    }, [model, person]);
    assert.ok(worst < 0.03, `ann's fixation within ${worst.toFixed(4)} m of the headset's eyes`);

    // The person looks back at ann (their character's eyes are the model's: a head-only
    // headset, R37), facing her: both hold eye contact (R28).
    // Asked again when a loaded machine lets the look end (or a capture take the lock) first.
    let contact = false;
    for (let attempt = 0; attempt < 3 && !contact; ++attempt) {
      const back = await page.evaluate(([m, p]) => window.gazecast.lookAtCharacter('gaze', p, m), [model, person]);
      assert.ok(back.ok, back.error);
      contact = await page.waitForFunction(([m, p]) => window.gazecast.frames[m]?.eye_contact === p &&
        window.gazecast.frames[p]?.eye_contact === m, [model, person], { timeout: 20000 })
        .then(() => true, () => false);
      if (!contact) {
        // ann's look may have ended too: ask for it again as well.
        await page.evaluate(([m, p]) => window.gazecast.lookAtCharacter('gaze', m, p), [model, person]);
      }
    }
    assert.ok(contact, 'eye contact on both sides');
    // The frames of the tracked head carry its roll (R36).
    assert.equal(typeof (await page.evaluate((p) => window.gazecast.frames[p].head.roll_deg, person)), 'number');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});
