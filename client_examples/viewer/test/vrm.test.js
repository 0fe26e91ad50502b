// VRM avatars in the viewer (issue 28, R35 "VRM avatars"), in headless Chromium against a
// running bridge and server (GAZECAST_VIEWER_URL, as viewer.test.js): the sample avatar
// loads without errors or three-vrm warnings; over live frames one character's eye bones,
// neck + head and upper chest are the frame's angles (the eyes after the avatar's range maps)
// and its blink expressions and lid morphs the frame's lid closures; the face close-up shows
// the avatar's face. Also: ?avatar=rig draws the capsule rig, a missing ?avatar=URL falls
// back to it, and the file picker puts a VRM 0.x avatar (which faces -Z) on every character.
// And R35: the avatar is drawn through gazecast-client's FramePlayer (?player=off: the newest
// tick), its render time never stepping back and its eyes never faster than 700 deg/s.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { countPixels, launchChromium } from './browser.js';
import { buildSampleAvatar } from '../avatars/make_sample_avatar.mjs';

const url = process.env.GAZECAST_VIEWER_URL;
const shots = process.env.GAZECAST_SCREENSHOTS ?? tmpdir();
// bo looks around (ann looks ahead, and viewer.test.js changes ann's profile); its blink rate
// is raised here so that lids close within the measurement.
const character = process.env.GAZECAST_VRM_CHARACTER ?? 'bo';
const EYE_TOLERANCE_DEG = 0.5;
const HEAD_TOLERANCE_DEG = 0.5;
const LID_TOLERANCE = 0.02;

let browser;
before(async () => {
  assert.ok(url, 'GAZECAST_VIEWER_URL must name the bridge');
  mkdirSync(shots, { recursive: true });
  browser = await launchChromium();
});
after(() => browser?.close());

// A page of the viewer at `query`, recording page errors and console warnings and errors
// (Chromium's own notes on software WebGL aside).
async function openViewer(query) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    if (!['warning', 'error'].includes(m.type())) return;
    if (/GL Driver Message|WebGL|GPU stall|swiftshader/i.test(m.text())) return;
    problems.push(`console ${m.type()}: ${m.text()}`);
  });
  const target = new URL(url);
  for (const [k, v] of new URLSearchParams(query)) target.searchParams.set(k, v);
  target.searchParams.set('character', character);
  await page.goto(target.href);
  return { page, problems };
}

// Measures, in the page, every rendered frame for at least `seconds` and `minSamples` frames
// (and until a lid has been more than `lidSeen` shut), up to `maxSeconds`: the frame VrmGaze
// last put on the character's avatar against its drawn (raw) bones. (Software WebGL on a
// loaded machine may draw only a few frames a second.) `facing`: +1 for a VRM 1.0 avatar (+Z
// forward), -1 for VRM 0.x (-Z); both have identity rest rotations here.
function measureAvatar(page, { seconds, minSamples = 8, maxSeconds = 30, lidSeen = 0, facing = 1 }) {
  return page.evaluate(async ({ id, seconds, minSamples, maxSeconds, lidSeen, facing }) => {
    const s = window.gazecast;
    const DEG = Math.PI / 180;
    // The VRM 1.0 lookAt table (independent of VrmGaze): outward yaw by the outer map,
    // inward by the inner; up by the up map, down by the down map.
    const map = (m, v) => Math.sign(v) * m.outputScale * Math.min(1, Math.abs(v) / m.inputMaxValue);
    const expectedEye = (applier, side, yaw, pitch) => {
      const outward = side === 'left' ? yaw > 0 : yaw < 0;
      return {
        yaw: map(outward ? applier.rangeMapHorizontalOuter : applier.rangeMapHorizontalInner, yaw),
        pitch: map(pitch > 0 ? applier.rangeMapVerticalUp : applier.rangeMapVerticalDown, pitch),
      };
    };
    // The yaw and pitch of child's forward in parent's frame (no THREE import: the bones'
    // own classes).
    const relative = (parent, child) => {
      const p = parent.getWorldQuaternion(parent.quaternion.clone());
      const c = child.getWorldQuaternion(child.quaternion.clone());
      const d = child.position.clone().set(0, 0, facing).applyQuaternion(p.invert().multiply(c));
      return { yaw: Math.atan2(facing * d.x, facing * d.z) / DEG, pitch: Math.asin(Math.max(-1, Math.min(1, d.y))) / DEG };
    };
    const samples = [];
    const start = performance.now();
    let lastFrame = null;
    let maxClosure = 0;
    while (true) {
      await new Promise((resolve) => requestAnimationFrame(resolve));
      const elapsed = (performance.now() - start) / 1000;
      if (elapsed >= maxSeconds || (elapsed >= seconds && samples.length >= minSamples && maxClosure > lidSeen)) break;
      const vrm = s.avatarOf(id);
      const posed = s.posed[id];
      if (!vrm || !posed) continue;
      const f = posed.frame;
      const raw = (name) => vrm.humanoid.getRawBoneNode(name);
      const applier = vrm.lookAt.applier;
      const sample = { t: elapsed, newFrame: f !== lastFrame, errors: {} };
      lastFrame = f;
      for (const side of ['left', 'right']) {
        const want = expectedEye(applier, side, f[`${side}_eye`].yaw_deg, f[`${side}_eye`].pitch_deg);
        const got = relative(raw('head'), raw(`${side}Eye`));
        sample.errors[`${side}EyeYaw`] = Math.abs(got.yaw - want.yaw);
        sample.errors[`${side}EyePitch`] = Math.abs(got.pitch - want.pitch);
        sample[`${side}EyeYaw`] = got.yaw;
      }
      const head = relative(raw('upperChest'), raw('head')); // neck + head
      sample.headYaw = head.yaw;
      sample.errors.headYaw = Math.abs(head.yaw - f.head.yaw_deg);
      sample.errors.headPitch = Math.abs(head.pitch - f.head.pitch_deg);
      sample.errors.shoulderYaw = Math.abs(relative(raw('chest'), raw('upperChest')).yaw - f.shoulder_yaw_deg);
      const closures = { Left: f.left_lid_closure ?? 0, Right: f.right_lid_closure ?? 0 };
      maxClosure = Math.max(maxClosure, closures.Left, closures.Right);
      for (const side of ['Left', 'Right']) {
        sample.errors[`blink${side}`] = Math.abs(vrm.expressionManager.getValue(`blink${side}`) - closures[side]);
      }
      // The expressions reach the face's lid morph targets (0: left, 1: right).
      const face = vrm.scene.getObjectByName('Face');
      const influences = (face?.isMesh ? face : face?.children[0])?.morphTargetInfluences;
      if (influences) {
        sample.errors.leftLidMorph = Math.abs(influences[0] - closures.Left);
        sample.errors.rightLidMorph = Math.abs(influences[1] - closures.Right);
      }
      sample.maxClosure = Math.max(closures.Left, closures.Right);
      samples.push(sample);
    }
    return { samples, seconds: (performance.now() - start) / 1000, maxClosure };
  }, { id: character, seconds, minSamples, maxSeconds, lidSeen, facing });
}

// Sends the character a gaze at the object furthest to one side of it (35 to 90 deg), so its
// head turns; returns { id, bearing }.
async function gazeToOneSide(page) {
  const target = await page.evaluate((c) => {
    const s = window.gazecast;
    const pose = s.bodies[c].pose;
    let best = null;
    for (const [id, o] of Object.entries(s.objects)) {
      const dx = o.state.position_m.x - pose.position_m.x, dz = o.state.position_m.z - pose.position_m.z;
      const bearing = ((((Math.atan2(dx, dz) * 180) / Math.PI - pose.heading_deg) % 360) + 540) % 360 - 180;
      if (Math.abs(bearing) > 35 && Math.abs(bearing) < 90 && (!best || Math.abs(bearing) > Math.abs(best.bearing))) best = { id, bearing };
    }
    return best;
  }, character);
  assert.ok(target, 'an object 35 to 90 deg to one side of the character');
  const gaze = await page.evaluate(([c, o]) => window.gazecast.request('gaze', c, o), [character, target.id]);
  assert.equal(gaze.ok, true, JSON.stringify(gaze));
  return target;
}

function checkMeasurement(result, what) {
  const { samples } = result;
  const newFrames = samples.filter((s) => s.newFrame).length;
  assert.ok(samples.length >= 8 && newFrames >= 4 && result.seconds >= 2,
    `${what}: ${samples.length} rendered frames measured, ${newFrames} new gazecast frames in ${result.seconds.toFixed(1)} s`);
  const worst = {};
  for (const s of samples) for (const [k, v] of Object.entries(s.errors)) worst[k] = Math.max(worst[k] ?? 0, v);
  console.log(`${what}: ${samples.length} frames over ${result.seconds.toFixed(1)} s, lids up to ${result.maxClosure.toFixed(2)}, worst errors ${JSON.stringify(Object.fromEntries(Object.entries(worst).map(([k, v]) => [k, Number(v.toPrecision(2))])))}`);
  for (const [k, v] of Object.entries(worst)) {
    const tolerance = /Eye/.test(k) ? EYE_TOLERANCE_DEG : /Yaw|Pitch/.test(k) ? HEAD_TOLERANCE_DEG : LID_TOLERANCE;
    assert.ok(v <= tolerance, `${what}: ${k} off by ${v} (at most ${tolerance})`);
  }
  return worst;
}

// The face close-up's pixels: skin (warm, however lit), iris (dark blue) and background.
async function facePixels(page, name) {
  const png = await page.locator('#face').screenshot({ path: join(shots, name) });
  return countPixels(page, png, (data) => {
    let skin = 0, iris = 0, background = 0;
    for (let i = 0; i < data.length; i += 4) {
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      if (r > 70 && r > b + 20 && r >= g && g > b) skin += 1;
      if (b > 55 && b > r + 25 && b >= g) iris += 1;
      // The scene's background, 0x15181d.
      if (Math.abs(r - 0x15) + Math.abs(g - 0x18) + Math.abs(b - 0x1d) < 12) background += 1;
    }
    return { pixels: data.length / 4, skin, iris, background };
  });
}

test('the sample VRM avatar follows the live frames: eye bones, neck + head, chest, blinks; the close-up shows its face',
  { timeout: 120000 }, async () => {
    const { page, problems } = await openViewer('');
    try {
      await page.waitForFunction((c) => window.gazecast?.avatar?.loaded.includes(c) && window.gazecast.posed[c] && window.gazecast.ticks > 10,
        character, { timeout: 40000 });
      const avatar = await page.evaluate(() => window.gazecast.avatar);
      assert.equal(avatar.kind, 'vrm');
      assert.equal(avatar.url, 'avatars/sample.vrm');
      assert.equal(avatar.status, 'loaded', JSON.stringify(avatar));
      const about = await page.evaluate((c) => {
        const vrm = window.gazecast.avatarOf(c);
        return { meta: vrm.meta.metaVersion, lookAt: vrm.lookAt.applier.constructor.type, how: window.gazecast.posed[c].how };
      }, character);
      assert.deepEqual(about, { meta: '1', lookAt: 'bone', how: { eyes: 'bone', lids: 'blinkLeft/blinkRight' } });
      assert.deepEqual(problems, []);

      // Blinks often enough that the lids shut while measuring (the server's profile; bo's
      // alone, so viewer.test.js's checks on ann are untouched).
      const blinkRate = await page.evaluate((c) => window.gazecast.profiles[c]?.blink_rate_per_min, character);
      const reply = await page.evaluate((c) => window.gazecast.setProfile(c, { blink_rate_per_min: 40 }), character);
      assert.equal(reply.ok, true, JSON.stringify(reply));
      // A gaze at an object well to one side, so the head turns (and the neck with it). On a
      // loaded machine the page may render so few frames that the look has ended before the
      // measurement begins: then the gaze is asked for again, at most three times.
      const rangeOf = (measured, key) => {
        const values = measured.samples.map((sample) => sample[key]);
        return [Math.min(...values), Math.max(...values)];
      };
      let target, result;
      for (let attempt = 0; attempt < 3; attempt += 1) {
        target = await gazeToOneSide(page);
        await page.waitForFunction((c) => Math.abs(window.gazecast.posed[c].frame.head.yaw_deg) > 10, character, { timeout: 10000 });
        result = await measureAvatar(page, { seconds: 2, maxSeconds: 20, lidSeen: 0.3 });
        if (Math.max(...rangeOf(result, 'headYaw').map(Math.abs)) > 5) break;
      }
      checkMeasurement(result, 'sample avatar');
      // The lids moved while measuring (a blink, or lids following the eyes down), so the
      // weights were compared with closures other than 0.
      assert.ok(result.maxClosure > 0.05, `the lids moved while measuring (up to ${result.maxClosure})`);
      const range = (key) => rangeOf(result, key);
      console.log(`gaze at ${target.id} (bearing ${target.bearing.toFixed(0)} deg): head yaw ${range('headYaw').map((v) => v.toFixed(1)).join(' to ')}, left eye yaw ${range('leftEyeYaw').map((v) => v.toFixed(1)).join(' to ')} deg`);
      assert.ok(Math.max(...range('headYaw').map(Math.abs)) > 5, 'the head turned while measuring');

      // The face close-up: the selected character's avatar face (skin and irises), not the
      // background alone.
      await page.selectOption('#character', character);
      await page.waitForFunction(() => window.gazecast.posed[window.gazecast.selected], null, { timeout: 5000 });
      // Lids open for the picture (a blink would hide the irises).
      await page.waitForFunction((c) => (window.gazecast.posed[c].frame.left_lid_closure ?? 0) < 0.1, character, { timeout: 10000 });
      const face = await facePixels(page, 'vrm-face.png');
      console.log(`face close-up: ${JSON.stringify(face)}`);
      assert.ok(face.skin > 2000 && face.skin > 0.05 * face.pixels, `the avatar's skin in the close-up: ${JSON.stringify(face)}`);
      assert.ok(face.iris > 100, `its irises show: ${JSON.stringify(face)}`);
      assert.ok(face.background < 0.8 * face.pixels, `more than the background: ${JSON.stringify(face)}`);
      await page.screenshot({ path: join(shots, 'vrm-viewer.png') });
      assert.deepEqual(problems, []);
      if (blinkRate != null) await page.evaluate(([c, rate]) => window.gazecast.setProfile(c, { blink_rate_per_min: rate }), [character, blinkRate]);
    } finally {
      await page.close();
    }
  });

// Records, in the page, `draws` display frames (a number of frames, not a time: software
// WebGL on a loaded machine may draw only a few a second), up to `maxSeconds`: for each, the
// local time it was drawn for, the player's render time, the newest tick's t_s, the eye
// angles and head yaw on the character's avatar, and the ticks' head yaw interpolated at the
// render time (from the strip chart's history, which keeps every tick that arrived).
function recordDraws(page, { draws, maxSeconds }) {
  return page.evaluate(async ({ id, draws, maxSeconds }) => {
    const s = window.gazecast;
    // The chart's head trace is shoulder + head yaw relative to the body.
    // { at: the value at t, ticks: the two ticks' values }, or null when t is not between two
    // ticks held.
    const interpolatedHead = (t) => {
      const h = s.history[id] ?? [];
      for (let i = h.length - 1; i > 0; i--) {
        if (h[i - 1].t <= t && t <= h[i].t) {
          const a = h[i].t > h[i - 1].t ? (t - h[i - 1].t) / (h[i].t - h[i - 1].t) : 0;
          const ticks = [h[i - 1].head[0], h[i].head[0]];
          return { at: ticks[0] + a * (ticks[1] - ticks[0]), ticks };
        }
      }
      return null;
    };
    const records = [];
    const start = performance.now();
    let drawn = s.drawnFrames;
    while (records.length < draws && performance.now() - start < maxSeconds * 1000) {
      await new Promise((resolve) => requestAnimationFrame(resolve));
      if (s.drawnFrames === drawn) continue;
      const consecutive = s.drawnFrames === drawn + 1;
      drawn = s.drawnFrames;
      const f = s.posed[id]?.frame;
      if (!f) continue;
      const renderS = s.player ? s.player.renderTimeS() : null;
      records.push({
        consecutive,
        nowS: s.drawnAtS,
        renderS,
        newestS: s.lastTick.t_s,
        delayS: s.player?.delayS() ?? null,
        posedIsDrawn: f === s.drawn[id],
        posedIsNewestTick: f === s.frames[id],
        eyes: [[f.left_eye.yaw_deg, f.left_eye.pitch_deg], [f.right_eye.yaw_deg, f.right_eye.pitch_deg]],
        head: (f.shoulder_yaw_deg ?? 0) + f.head.yaw_deg,
        ticksHead: renderS == null ? null : interpolatedHead(renderS),
      });
    }
    return records;
  }, { id: character, draws, maxSeconds });
}

test('R35: the avatar is drawn through the frame player: render time never steps back, eyes within 700 deg/s, the head between ticks; ?player=off draws the newest tick',
  { timeout: 150000 }, async () => {
    const { page, problems } = await openViewer('');
    try {
      await page.waitForFunction((c) => window.gazecast?.avatar?.loaded.includes(c) && window.gazecast.posed[c] && window.gazecast.ticks > 10,
        character, { timeout: 40000 });
      assert.ok(await page.evaluate(() => window.gazecast.player?.constructor.name === 'FramePlayer'), 'window.gazecast.player');
      await gazeToOneSide(page); // the head turns while frames are recorded
      const records = await recordDraws(page, { draws: 40, maxSeconds: 60 });
      assert.ok(records.length >= 20, `${records.length} display frames drawn`);
      let worstEyeSpeed = 0, worstHeadError = 0, headChecked = 0, headBetween = 0, extrapolated = 0;
      // A frame after ticks stopped (render time past the newest) and its rejoin (delayS of
      // local time from the first frame back between ticks) are not the ticks' interpolation.
      // Before the first frame recorded the player may have been rejoining already.
      let rejoinUntilS = records[0].nowS + records[0].delayS;
      for (const [i, r] of records.entries()) {
        assert.ok(r.posedIsDrawn && !r.posedIsNewestTick, `frame ${i}: the avatar wears the player's frame`);
        if (i > 0) {
          const before = records[i - 1];
          const dt = r.nowS - before.nowS;
          assert.ok(r.renderS >= before.renderS, `frame ${i}: render time ${before.renderS} -> ${r.renderS}`);
          for (const side of [0, 1]) {
            const step = Math.hypot(r.eyes[side][0] - before.eyes[side][0], r.eyes[side][1] - before.eyes[side][1]);
            if (dt > 0) worstEyeSpeed = Math.max(worstEyeSpeed, step / dt);
            assert.ok(step <= 700 * dt + 1e-6, `frame ${i}: eye ${side} moved ${step.toFixed(2)} deg in ${(dt * 1000).toFixed(1)} ms`);
          }
        }
        const extrapolating = r.renderS > r.newestS + 1e-9;
        if (extrapolating) {
          extrapolated += 1;
          rejoinUntilS = Infinity;
        } else if (rejoinUntilS === Infinity || !r.consecutive) {
          rejoinUntilS = r.nowS + r.delayS;
        } else if (r.nowS > rejoinUntilS + 1e-6 && r.ticksHead != null) {
          headChecked += 1;
          worstHeadError = Math.max(worstHeadError, Math.abs(r.head - r.ticksHead.at));
          // Drawn between two ticks' values: neither tick's step (when the head moves).
          if (Math.min(...r.ticksHead.ticks.map((v) => Math.abs(r.head - v))) > 0.01) headBetween += 1;
        }
      }
      const last = records[records.length - 1];
      console.log(`frame player: ${records.length} frames over ${(last.nowS - records[0].nowS).toFixed(1)} s, render time ` +
        `${(last.renderS - records[0].renderS).toFixed(2)} s on, ${(last.newestS - last.renderS).toFixed(3)} s behind the newest tick ` +
        `(delay ${last.delayS.toFixed(3)} s), ${extrapolated} extrapolated; eyes up to ${worstEyeSpeed.toFixed(0)} deg/s; ` +
        `head off the ticks' interpolation by up to ${worstHeadError.toExponential(1)} deg over ${headChecked} frames ` +
        `(${headBetween} of them between two ticks' values)`);
      assert.ok(last.renderS > records[0].renderS, 'the render time advanced');
      // The head drawn is the ticks' interpolated at the render time: it moves between ticks
      // rather than in their steps.
      assert.ok(headChecked >= 5, `${headChecked} frames between ticks checked for the head`);
      assert.ok(worstHeadError <= 0.05, `the head is the ticks' interpolation (off by up to ${worstHeadError} deg)`);
      assert.deepEqual(problems, []);
    } finally {
      await page.close();
    }
    // ?player=off: no player; the avatar wears the newest tick itself.
    const off = await openViewer('player=off');
    try {
      await off.page.waitForFunction((c) => window.gazecast?.avatar?.loaded.includes(c) && window.gazecast.posed[c] && window.gazecast.ticks > 10,
        character, { timeout: 40000 });
      assert.equal(await off.page.evaluate(() => window.gazecast.player), null);
      const records = await recordDraws(off.page, { draws: 5, maxSeconds: 30 });
      assert.ok(records.length >= 3 && records.every((r) => r.posedIsDrawn && r.posedIsNewestTick),
        `with ?player=off the avatar wears the newest tick: ${JSON.stringify(records.map((r) => r.posedIsNewestTick))}`);
      assert.deepEqual(off.problems, []);
    } finally {
      await off.page.close();
    }
  });

test('?avatar=rig draws the capsule rig; a missing ?avatar=URL falls back to it', { timeout: 60000 }, async () => {
  for (const [query, status] of [['avatar=rig', 'rig'], ['avatar=avatars/none.vrm', 'failed']]) {
    const { page, problems } = await openViewer(query);
    try {
      await page.waitForFunction((c) => window.gazecast?.frames[c] && window.gazecast.ticks > 10, character, { timeout: 30000 });
      await page.waitForFunction((s) => window.gazecast.avatar.status === s, status, { timeout: 10000 });
      assert.equal(await page.evaluate((c) => window.gazecast.avatarOf(c), character), null);
      await page.selectOption('#character', character);
      await page.waitForTimeout(300);
      const face = await facePixels(page, `vrm-${status}-face.png`);
      assert.ok(face.skin > 2000, `${query}: the rig's head in the close-up: ${JSON.stringify(face)}`);
      if (status === 'rig') assert.deepEqual(problems, []);
      else assert.ok(problems.some((p) => /avatars\/none\.vrm/.test(p)), `the failure is reported: ${JSON.stringify(problems)}`);
    } finally {
      await page.close();
    }
  }
});

test('the file picker puts a VRM 0.x avatar (facing -Z) on every character, posed the same way', { timeout: 90000 }, async () => {
  const { page, problems } = await openViewer('');
  try {
    await page.waitForFunction((c) => window.gazecast?.avatar?.loaded.includes(c), character, { timeout: 40000 });
    const vrm0 = Buffer.from(await buildSampleAvatar({ vrm0: true }));
    await page.setInputFiles('#avatar-file', { name: 'sample-0x.vrm', mimeType: 'model/gltf-binary', buffer: vrm0 });
    await page.waitForFunction((c) => window.gazecast.avatar.url === 'sample-0x.vrm' && window.gazecast.avatar.loaded.includes(c) &&
      window.gazecast.avatarOf(c)?.meta.metaVersion === '0', character, { timeout: 30000 });
    const ids = await page.evaluate(() => Object.keys(window.gazecast.frames));
    for (const id of ids) {
      assert.equal(await page.evaluate((c) => window.gazecast.avatarOf(c)?.meta.metaVersion, id), '0', `${id} wears the file's avatar`);
    }
    assert.match(await page.textContent('#avatar-status'), /sample-0x\.vrm · loaded/);
    checkMeasurement(await measureAvatar(page, { seconds: 2, facing: -1 }), 'VRM 0.x from the file picker');
    // Drawn facing where the character faces: its eyes ahead of its head along the heading.
    const ahead = await page.evaluate((c) => {
      const s = window.gazecast;
      const vrm = s.avatarOf(c);
      const head = vrm.humanoid.getRawBoneNode('head').getWorldPosition(vrm.scene.position.clone());
      const eye = vrm.humanoid.getRawBoneNode('leftEye').getWorldPosition(vrm.scene.position.clone());
      const f = s.posed[c].frame; // the frame the avatar was drawn with
      const heading = (s.bodies[c].pose.heading_deg + f.shoulder_yaw_deg + f.head.yaw_deg) * Math.PI / 180;
      return (eye.x - head.x) * Math.sin(heading) + (eye.z - head.z) * Math.cos(heading);
    }, character);
    assert.ok(ahead > 0.05, `the VRM 0.x face is on the front (${ahead.toFixed(3)} m ahead of the head bone)`);
    assert.deepEqual(problems, []);
  } finally {
    await page.close();
  }
});
