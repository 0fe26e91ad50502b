// scenes/vr-meeting.json in the viewer (R36-R39): the two people in headsets and the two
// model characters are drawn, the tracked heads' frames carry their roll, bob's eye-tracked
// frames say where his eyes come from, and his looks from fixations are the `tracked`
// channel. Needs GAZECAST_VR_MEETING_URL (a bridge on a server running that scene); skipped
// without it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { launchChromium } from './browser.js';

const url = process.env.GAZECAST_VR_MEETING_URL;

test('vr-meeting: tracked heads with their roll, eye-tracked frames, tracked looks', { skip: !url, timeout: 90000 }, async () => {
  const browser = await launchChromium();
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 700 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    const people = ['alice', 'bob', 'carol', 'dave'];
    await page.waitForFunction((ids) => ids.every((c) => window.gazecast?.frames[c]) && window.gazecast.ticks > 30,
      people, { timeout: 30000 });
    // Seen over a few seconds of the scene (bob's tracked looks come with his fixations).
    const seen = await page.evaluate(async () => {
      const s = window.gazecast;
      const out = { aliceRoll: false, bobEyes: new Set(), bobSources: new Set(), modelRoll: false, drawn: 0 };
      for (let i = 0; i < 100; ++i) {
        await new Promise((r) => setTimeout(r, 30));
        out.aliceRoll ||= typeof s.frames.alice.head.roll_deg === 'number';
        out.modelRoll ||= s.frames.carol.head.roll_deg !== undefined && s.frames.carol.head.roll_deg !== null;
        out.bobEyes.add(String(s.frames.bob.eyes_tracked));
        out.bobSources.add(s.frames.bob.source);
        out.drawn = s.drawnFrames;
      }
      return { ...out, bobEyes: [...out.bobEyes], bobSources: [...out.bobSources] };
    });
    assert.ok(seen.aliceRoll, 'alice\'s tracked head carries its roll');
    assert.ok(!seen.modelRoll, 'a model character\'s head has no roll');
    assert.ok(seen.bobEyes.includes('true'), `bob's eyes tracked (${seen.bobEyes})`);
    assert.ok(seen.bobSources.includes('SOURCE_TRACKED'), `bob's looks (${seen.bobSources})`);
    // The page draws (a handful of frames, however slowly a loaded machine renders them).
    await page.waitForFunction((n) => window.gazecast.drawnFrames > n, seen.drawn, { timeout: 30000 });
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});
