// The frame player (R35) on the shared test vectors (tests/vectors/frame_player.json, also
// read by the C++ and Python players' tests): each property docs/frame_player.md lists, at
// the display rates of headsets and monitors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { FramePlayer } from '../src/frame_player.js';

const vectors = JSON.parse(readFileSync(new URL('../../../tests/vectors/frame_player.json', import.meta.url)));
const { ticks, characters, gap } = vectors;
const tickS = 1 / vectors.tick_hz;
const RATES_HZ = [72, 90, 120];
const MAX_EYE_SPEED_DEG_S = 700;

// The continuous fields and how closely a sample must match a tick in each.
const FIELDS = [
  ['left_eye', 'yaw_deg', 'yaw'], ['right_eye', 'yaw_deg', 'yaw'], ['head', 'yaw_deg', 'yaw'], [null, 'shoulder_yaw_deg', 'yaw'],
  ['left_eye', 'pitch_deg', 'angle'], ['right_eye', 'pitch_deg', 'angle'], ['head', 'pitch_deg', 'angle'],
  [null, 'left_lid_closure', 'closure'], [null, 'right_lid_closure', 'closure'],
  ['gaze_dir', 'x', 'vector'], ['gaze_dir', 'y', 'vector'], ['gaze_dir', 'z', 'vector'],
  ['fixation_m', 'x', 'vector'], ['fixation_m', 'y', 'vector'], ['fixation_m', 'z', 'vector'],
].map(([group, key, kind]) => ({
  name: group ? `${group}.${key}` : key,
  kind,
  get: group ? (f) => f[group][key] : (f) => f[key],
  tolerance: { yaw: 0.05, angle: 0.05, closure: 0.001, vector: 1e-4 }[kind],
}));
const DISCRETE = ['character_id', 'look_seq', 'focus', 'source', 'look', 'phase', 'has_lids'];
const wrap = (d) => d - 360 * Math.floor((d + 180) / 360);
const change = (field, to, from) => (field.kind === 'yaw' ? wrap(to - from) : to - from);

// Replays the vectors into a player, sampling every character at `hz` from the first
// arrival on (every tick that arrived by then pushed first). Before a display frame that
// would render past a tick's time, it inserts a probe: a sample at the local time whose
// render time is that tick's, given the clock's current offset (render time runs at the
// local rate in steady state). Returns the samples in order of local time.
function replay(hz, player = new FramePlayer()) {
  const samples = [];
  let pushed = 0;
  let newestT = -Infinity;
  let newestIndex = -1;
  let nextTick = 0; // the next tick whose time may want a probe
  const sampleAt = (nowS, probeOf = null) => {
    for (; pushed < ticks.length && ticks[pushed].arrival_s <= nowS; pushed++) {
      for (const f of ticks[pushed].frames) assert.equal(player.push(f, ticks[pushed].t_s, ticks[pushed].arrival_s), true);
      if (ticks[pushed].t_s > newestT) [newestT, newestIndex] = [ticks[pushed].t_s, pushed];
    }
    const frames = Object.fromEntries(characters.map((c) => [c, player.sample(c, nowS)]));
    samples.push({ nowS, renderS: player.renderTimeS(), frames, newestIndex, probeOf });
  };
  const start = ticks[0].arrival_s;
  const end = ticks.at(-1).arrival_s + 0.3;
  for (let k = 0; start + k / hz <= end; k++) {
    const nowS = start + k / hz;
    const last = samples.at(-1);
    if (last) {
      const offsetS = last.nowS - last.renderS;
      for (; nextTick < ticks.length && ticks[nextTick].t_s + offsetS < nowS; nextTick++) {
        const probeS = ticks[nextTick].t_s + offsetS;
        if (probeS > samples.at(-1).nowS) sampleAt(probeS, nextTick);
      }
    }
    sampleAt(nowS);
  }
  return { samples, player };
}

const runs = RATES_HZ.map((hz) => ({ hz, ...replay(hz) }));
const burstS = gap.burst_arrival_s;
const gapEndT = gap.held_from_t_s + gap.length_s;

// What the ticks say at server time t: the two around it, interpolated (an oracle, apart from
// the player: every tick, whenever it arrived).
function truthAt(t) {
  let k = ticks.findIndex((tick) => tick.t_s > t) - 1;
  if (k < 0) k = ticks.length - 2;
  const [a, b] = [ticks[k], ticks[k + 1]];
  const s = (t - a.t_s) / (b.t_s - a.t_s);
  return Object.fromEntries(characters.map((c, i) => {
    const [fa, fb] = [a.frames[i], b.frames[i]];
    assert.equal(fa.character_id, c);
    const values = FIELDS.map((field) => field.get(fa) + s * change(field, field.get(fb), field.get(fa)));
    const gaze = values.slice(9, 12);
    const length = Math.hypot(...gaze);
    for (let j = 9; j < 12; j++) values[j] /= length;
    return [c, values];
  }));
}

function assertMatches(frame, expected, what) {
  FIELDS.forEach((field, i) => {
    const error = Math.abs(change(field, field.get(frame), expected[i]));
    assert.ok(error <= field.tolerance, `${what}: ${field.name} is ${field.get(frame)}, expected ${expected[i]} (off by ${error})`);
  });
}

test('the vectors are what the tests assume', () => {
  assert.deepEqual(characters, ['ann', 'bob']);
  assert.ok(ticks.length > 150);
  assert.ok(ticks.every((t, i) => i === 0 || t.arrival_s >= ticks[i - 1].arrival_s), 'arrivals in order');
  assert.ok(burstS > gapEndT, 'the held ticks arrive after the gap');
});

test('the player takes frames and gives nothing for a character it has none of', () => {
  const player = new FramePlayer();
  assert.equal(player.sample('ann', 1), null);
  assert.ok(Number.isNaN(player.renderTimeS()));
  assert.equal(player.push(ticks[0].frames[0], NaN, 0), false);
  assert.equal(player.push(ticks[0].frames[0], 0, Infinity), false);
  assert.equal(player.delayS(), 0.1, 'before two ticks');
  assert.throws(() => new FramePlayer({ delayS: 0 }), RangeError);
  assert.throws(() => new FramePlayer({ maxExtrapolationS: -1 }), RangeError);
  const { player: replayed } = runs[0];
  assert.ok(Math.abs(replayed.delayS() - 2 * tickS) < 1e-9, 'two tick intervals, measured');
});

for (const { hz, samples } of runs) {
  test(`${hz} Hz: rendered time never steps back`, () => {
    for (let i = 1; i < samples.length; i++) {
      assert.ok(samples[i].renderS >= samples[i - 1].renderS, `at ${samples[i].nowS}: ${samples[i].renderS} < ${samples[i - 1].renderS}`);
    }
  });

  test(`${hz} Hz: no eye faster than 700 deg/s`, () => {
    for (let i = 1; i < samples.length; i++) {
      const dt = samples[i].nowS - samples[i - 1].nowS;
      for (const c of characters) {
        const [now, before] = [samples[i].frames[c], samples[i - 1].frames[c]];
        for (const eye of ['left_eye', 'right_eye']) {
          const step = Math.hypot(wrap(now[eye].yaw_deg - before[eye].yaw_deg), now[eye].pitch_deg - before[eye].pitch_deg);
          assert.ok(step <= MAX_EYE_SPEED_DEG_S * dt + 1e-9, `${c} ${eye} at ${samples[i].nowS}: ${(step / dt).toFixed(1)} deg/s`);
        }
      }
    }
  });

  test(`${hz} Hz: at each tick's own time, the output is that tick`, () => {
    const rejoinEnd = samples.find((s) => s.nowS >= burstS + 2 * tickS);
    const eligible = ticks.map((tick, k) => k).filter((k) => {
      const t = ticks[k].t_s;
      return t >= 1 && !(t >= gap.held_from_t_s - 1e-9 && t <= rejoinEnd.renderS) && t < samples.at(-1).renderS;
    });
    const probed = new Set();
    for (const s of samples) {
      if (s.probeOf === null || !eligible.includes(s.probeOf) || Math.abs(s.renderS - ticks[s.probeOf].t_s) > 1e-9) continue;
      probed.add(s.probeOf);
      const tick = ticks[s.probeOf];
      tick.frames.forEach((f, i) => {
        const frame = s.frames[f.character_id];
        assertMatches(frame, FIELDS.map((field) => field.get(f)), `${f.character_id} at t ${tick.t_s}`);
        for (const key of DISCRETE) assert.deepEqual(frame[key], f[key], `${f.character_id} at t ${tick.t_s}: ${key}`);
        assert.equal(i, characters.indexOf(f.character_id));
      });
    }
    assert.ok(probed.size >= 0.9 * eligible.length, `${probed.size} of ${eligible.length} ticks probed at their time`);
  });

  test(`${hz} Hz: extrapolation stops after 0.1 s`, () => {
    const maxLeadS = 0.1;
    let held = 0;
    let extrapolated = 0;
    for (const s of samples) {
      const n = s.newestIndex;
      const lead = s.renderS - ticks[n].t_s;
      if (!(s.nowS < burstS && ticks[n].t_s < gap.held_from_t_s && lead > 1e-9)) continue;
      // The newest tick advanced min(lead, 0.1) s at the last segment's velocity.
      const scale = Math.min(lead, maxLeadS) / (ticks[n].t_s - ticks[n - 1].t_s);
      ticks[n].frames.forEach((f, i) => {
        const before = ticks[n - 1].frames[i];
        const expected = FIELDS.map((field) => field.get(f) + scale * change(field, field.get(f), field.get(before)));
        const gaze = Math.hypot(...expected.slice(9, 12));
        for (let j = 9; j < 12; j++) expected[j] /= gaze;
        for (const j of [7, 8]) expected[j] = Math.min(1, Math.max(0, expected[j]));
        assertMatches(s.frames[f.character_id], expected, `${f.character_id} ${lead.toFixed(3)} s past the newest tick`);
      });
      if (lead > maxLeadS + 1e-6) held += 1;
      else extrapolated += 1;
    }
    assert.ok(extrapolated >= 2, `${extrapolated} samples extrapolating`);
    assert.ok(held >= 1, `${held} samples held after 0.1 s of extrapolation`);
  });

  test(`${hz} Hz: the rejoin after the gap has no jump and is done within the delay`, () => {
    const delayS = 2 * tickS;
    const around = samples.filter((s) => s.nowS >= burstS - 0.2 && s.nowS <= burstS + 0.5);
    for (let i = 1; i < around.length; i++) {
      const dt = around[i].nowS - around[i - 1].nowS;
      for (const c of characters) {
        FIELDS.forEach((field) => {
          if (field.kind !== 'yaw' && field.kind !== 'angle') return;
          const speed = Math.abs(change(field, field.get(around[i].frames[c]), field.get(around[i - 1].frames[c]))) / dt;
          assert.ok(speed <= MAX_EYE_SPEED_DEG_S + 1e-6, `${c} ${field.name} at ${around[i].nowS}: ${speed.toFixed(1)} deg/s`);
        });
      }
    }
    // At the switch from extrapolating to interpolating, nothing moves: the blend starts
    // from what was shown.
    const extrapolates = (s) => s.renderS > ticks[s.newestIndex].t_s;
    const at = samples.findIndex((s, i) => i > 0 && s.nowS > gap.held_from_t_s && extrapolates(samples[i - 1]) && !extrapolates(s));
    assert.ok(at > 0 && Math.abs(samples[at].nowS - burstS) < 0.02, 'the rejoin starts when the burst arrives');
    for (const c of characters) {
      const shown = samples[at - 1].frames[c];
      assertMatches(samples[at].frames[c], FIELDS.map((field) => field.get(shown)), `${c} at the rejoin`);
    }
    const after = around.filter((s) => s.nowS >= burstS + delayS);
    assert.ok(after.length > 10);
    for (const s of after) {
      const truth = truthAt(s.renderS);
      for (const c of characters) assertMatches(s.frames[c], truth[c], `${c} at ${s.nowS.toFixed(3)}, after the rejoin`);
    }
  });
}

// Frames made up for what the vectors do not reach: an eye faster than 700 deg/s in the
// frames themselves, and the clock under a stall and a lasting change of latency.
function madeUpFrame(yawDeg) {
  return {
    character_id: 'cy', look_seq: '1', source: 'SOURCE_UNDIRECTED', phase: 'PHASE_FIXATING',
    left_eye: { yaw_deg: yawDeg, pitch_deg: 0 }, right_eye: { yaw_deg: yawDeg, pitch_deg: 0 },
    head: { yaw_deg: 0, pitch_deg: 0 }, shoulder_yaw_deg: 0,
    gaze_dir: { x: 0, y: 0, z: 1 }, fixation_m: { x: 0, y: 1.6, z: 2 },
    left_lid_closure: 0, right_lid_closure: 0, has_lids: true,
  };
}

test('no eye faster than 700 deg/s, even when the frames jump', () => {
  const player = new FramePlayer();
  let last = null;
  for (let k = 0; k < 90; k++) {
    const t = k / 30;
    player.push(madeUpFrame(k < 45 ? -30 : 30), t, t + 0.05); // 60 deg in one tick: 1800 deg/s
    for (let j = 0; j < 4; j++) {
      const now = t + 0.05 + j / 120;
      const frame = player.sample('cy', now);
      if (last) assert.ok(Math.abs(frame.left_eye.yaw_deg - last.yaw) <= 700 * (now - last.now) + 1e-9, `at ${now}`);
      last = { yaw: frame.left_eye.yaw_deg, now };
    }
  }
  assert.equal(last.yaw, 30, 'and the eye gets there');
});

test('the clock: a stall leaves it alone, a lasting change of latency slews it at most 10 %', () => {
  // 30 Hz ticks, 50 ms late; ticks 2.0-2.13 s are held back and arrive with the next (a
  // burst); from 5 s on, 250 ms late for good.
  const arrivals = Array.from({ length: 300 }, (_, k) => {
    const t = k / 30;
    return { t, arrivalS: k >= 60 && k < 65 ? 65 / 30 + 0.05 : t + (k >= 150 ? 0.3 : 0.05) };
  });
  const player = new FramePlayer();
  const rates = [];
  let pushed = 0;
  let previous = null;
  for (let nowS = 0.05; nowS < 10.3; nowS += 1 / 90) {
    for (; pushed < arrivals.length && arrivals[pushed].arrivalS <= nowS; pushed++) {
      player.push(madeUpFrame(0), arrivals[pushed].t, arrivals[pushed].arrivalS);
    }
    player.sample('cy', nowS);
    if (previous) rates.push({ nowS, rate: (player.renderTimeS() - previous.renderS) / (nowS - previous.nowS) });
    previous = { nowS, renderS: player.renderTimeS() };
  }
  for (const { nowS, rate } of rates) assert.ok(rate >= 0.9 - 1e-9 && rate <= 1.1 + 1e-9, `at ${nowS}: render time at ${rate} of local time`);
  const steady = (from, to) => rates.filter(({ nowS }) => nowS >= from && nowS < to).every(({ rate }) => Math.abs(rate - 1) < 1e-6);
  assert.ok(steady(1, 5.05), 'the burst of held ticks does not move the render clock');
  assert.ok(!steady(5.05, 10.3), 'a lasting change of latency does');
  assert.ok(steady(9.5, 10.3), 'and the clock settles at the new latency');
});
