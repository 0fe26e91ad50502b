#!/usr/bin/env node
// The JavaScript frame player's cost (R35; issue 28 asks for at most 2 us per character):
// 1,000 characters whose frames arrive at 30 Hz with 50 ms + 0-40 ms of jitter, each sampled
// at 120 Hz over some seconds of simulated time, as a renderer would. Pushing is not timed;
// sample() is. Prints one JSON line per repetition and a summary line with the median:
//
//   node bench/frame_player_bench.mjs [--characters 1000] [--seconds 5] [--repetitions 7]
import { parseArgs } from 'node:util';
import { FramePlayer } from '../client_examples/js/src/frame_player.js';

const { values: args } = parseArgs({
  options: {
    characters: { type: 'string', default: '1000' },
    seconds: { type: 'string', default: '5' },
    repetitions: { type: 'string', default: '7' },
  },
});
const characters = Number(args.characters);
const seconds = Number(args.seconds);
const repetitions = Number(args.repetitions);
const TICK_HZ = 30;
const DISPLAY_HZ = 120;

// A frame as the bridge sends it, its angles moving with the tick.
function frameOf(id, k, phase) {
  const s = Math.sin(k / 10 + phase);
  return {
    character_id: id, look_seq: String(1 + (k >> 4)),
    focus: { kind: 'FOCUS_KIND_OBJECT', object_id: 'cup', point_m: { x: 1, y: 1, z: 2 }, character_id: '', part: 'CHARACTER_PART_UNSPECIFIED' },
    source: 'SOURCE_UNDIRECTED', look: 'LOOK_CLASS_GAZE', phase: 'PHASE_FIXATING',
    left_eye: { yaw_deg: 10 * s, pitch_deg: 3 * s }, right_eye: { yaw_deg: 11 * s, pitch_deg: 3 * s },
    head: { yaw_deg: 20 * s, pitch_deg: -5 }, shoulder_yaw_deg: 6 * s,
    gaze_dir: { x: Math.sin(s), y: 0, z: Math.cos(s) }, fixation_m: { x: 1 + s, y: 1.5, z: 2 },
    collisions: [], left_lid_closure: 0, right_lid_closure: 0, has_lids: true,
    looking_at: '', eye_contact: '', looked_at_by: [],
  };
}

function lcg(seed) {
  let x = seed >>> 0;
  return () => ((x = (Math.imul(x, 1664525) + 1013904223) >>> 0) / 2 ** 32);
}

// One repetition: nanoseconds per character-sample.
function run(repetition) {
  const random = lcg(35 + repetition);
  const ids = Array.from({ length: characters }, (_, i) => `c${i}`);
  const phases = ids.map(() => random() * 6.28);
  const player = new FramePlayer();
  const ticks = Math.ceil(seconds * TICK_HZ) + 1;
  // Each tick's frames arrive together (one message), in order.
  const arrivals = [];
  let last = 0;
  for (let k = 0; k < ticks; k++) arrivals.push((last = Math.max(last, k / TICK_HZ + 0.05 + 0.04 * random())));
  let pushed = 0;
  let sampleNs = 0n;
  let samples = 0;
  let checksum = 0;
  for (let nowS = arrivals[0]; nowS < seconds; nowS += 1 / DISPLAY_HZ) {
    for (; pushed < ticks && arrivals[pushed] <= nowS; pushed++) {
      for (let i = 0; i < characters; i++) player.push(frameOf(ids[i], pushed, phases[i]), pushed / TICK_HZ, arrivals[pushed]);
    }
    const start = process.hrtime.bigint();
    for (let i = 0; i < characters; i++) checksum += player.sample(ids[i], nowS).head.yaw_deg;
    sampleNs += process.hrtime.bigint() - start;
    samples += characters;
  }
  return { nsPerCharacterSample: Number(sampleNs) / samples, samples, checksum };
}

const results = [];
for (let r = 0; r < repetitions; r++) {
  const { nsPerCharacterSample, samples, checksum } = run(r);
  results.push(nsPerCharacterSample);
  console.log(JSON.stringify({
    bench: 'frame_player_sample', repetition: r, characters, display_hz: DISPLAY_HZ, tick_hz: TICK_HZ,
    seconds, samples, ns_per_character_sample: Number(nsPerCharacterSample.toFixed(1)), checksum: Number(checksum.toFixed(3)),
  }));
}
const sorted = [...results].sort((a, b) => a - b);
const median = sorted[Math.floor(sorted.length / 2)];
console.log(JSON.stringify({
  bench: 'frame_player_sample', summary: true, characters, display_hz: DISPLAY_HZ, repetitions,
  median_ns_per_character_sample: Number(median.toFixed(1)), goal_ns: 2000, within_goal: median <= 2000,
  node: process.version,
}));
