// FramePlayer (R35): a character's frames, which arrive at the tick rate (30-60 Hz) with
// network jitter, played back at the display's rate (72-120 Hz). It renders a small delay
// behind the newest arrival, interpolating between the two ticks around the render time,
// extrapolating briefly when ticks stop and rejoining smoothly when they resume. The
// algorithm, shared step for step with the C++ and Python players and tested on the same
// vectors, is docs/frame_player.md.
//
//   const player = new FramePlayer();
//   // on each tick:          for (const f of tick.frames) player.push(f, tick.t_s, performance.now() / 1000);
//   // on each display frame: const f = player.sample('ann', performance.now() / 1000);
//
// Frames are the bridge's JSON frame objects (snake_case keys: left_eye.yaw_deg, ...).

const DEFAULT_DELAY_TICKS = 2;
const DELAY_BEFORE_TICKS_S = 0.1; // until two ticks give the interval
const OFFSET_SMOOTHING = 0.05; // the offset estimate's moving average
const OUTLIERS_FOR_NEW_LATENCY = 30;
const DEAD_BAND_OF_DELAY = 0.1; // the offset in use moves past a tenth of the delay
const MAX_CLOCK_SLEW = 0.1; // the render clock runs at 0.9-1.1 of local time
const CLOCK_SNAP_S = 1; // further behind than this, it jumps forward (a page that slept)
const KEEP_S = 1; // frames kept behind the render time
const TICKS_REMEMBERED = 64; // distinct t_s kept to tell a tick seen before
const MAX_EYE_SPEED_DEG_S = 700 * 0.999;
const SAME_TICK_S = 1e-9; // a render time this close to a tick's t_s counts as that tick

// The continuous fields, as slots of a Float64Array (docs/frame_player.md, "Fields").
const LEFT_YAW = 0;
const RIGHT_YAW = 1;
const HEAD_YAW = 2;
const SHOULDER_YAW = 3;
const LEFT_PITCH = 4;
const RIGHT_PITCH = 5;
const HEAD_PITCH = 6;
const HEAD_ROLL = 7; // NaN when the frame has none (only tracked heads have it)
const LEFT_LID = 8;
const RIGHT_LID = 9;
const GAZE_X = 10;
const FIXATION_X = 13;
const FIELDS = 16;
const YAWS = 4; // slots 0-3 are yaws: differences wrap the short way round

// A difference of two values of slot `slot`; yaws into [-180, 180).
function difference(slot, to, from) {
  const d = to - from;
  return slot < YAWS ? d - 360 * Math.floor((d + 180) / 360) : d;
}

function valuesOf(frame) {
  const v = new Float64Array(FIELDS);
  const { left_eye: le, right_eye: re, head, gaze_dir: gaze, fixation_m: fixation } = frame;
  v[LEFT_YAW] = le?.yaw_deg ?? 0;
  v[RIGHT_YAW] = re?.yaw_deg ?? 0;
  v[HEAD_YAW] = head?.yaw_deg ?? 0;
  v[SHOULDER_YAW] = frame.shoulder_yaw_deg ?? 0;
  v[LEFT_PITCH] = le?.pitch_deg ?? 0;
  v[RIGHT_PITCH] = re?.pitch_deg ?? 0;
  v[HEAD_PITCH] = head?.pitch_deg ?? 0;
  v[HEAD_ROLL] = head?.roll_deg ?? NaN;
  v[LEFT_LID] = frame.left_lid_closure ?? 0;
  v[RIGHT_LID] = frame.right_lid_closure ?? 0;
  v[GAZE_X] = gaze?.x ?? 0;
  v[GAZE_X + 1] = gaze?.y ?? 0;
  v[GAZE_X + 2] = gaze?.z ?? 0;
  v[FIXATION_X] = fixation?.x ?? 0;
  v[FIXATION_X + 1] = fixation?.y ?? 0;
  v[FIXATION_X + 2] = fixation?.z ?? 0;
  return v;
}

// out = from + scale * (b - a), slot by slot (yaw differences the short way round). A roll
// missing from either frame (NaN) stays NaN: the output then takes the chosen frame's own.
function advance(out, from, a, b, scale) {
  for (let s = 0; s < YAWS; s++) {
    const d = b[s] - a[s];
    out[s] = from[s] + scale * (d - 360 * Math.floor((d + 180) / 360));
  }
  for (let s = YAWS; s < FIELDS; s++) out[s] = from[s] + scale * (b[s] - a[s]);
}

// Lids stay closures, the gaze a unit direction.
function settle(v) {
  v[LEFT_LID] = Math.min(1, Math.max(0, v[LEFT_LID]));
  v[RIGHT_LID] = Math.min(1, Math.max(0, v[RIGHT_LID]));
  const [x, y, z] = [v[GAZE_X], v[GAZE_X + 1], v[GAZE_X + 2]];
  const length = Math.sqrt(x * x + y * y + z * z); // not Math.hypot: it is slow in V8
  if (length > 0) {
    v[GAZE_X] = x / length;
    v[GAZE_X + 1] = y / length;
    v[GAZE_X + 2] = z / length;
  }
}

// Step 4: each eye's change from the last output scaled down to what 700 deg/s allows.
function limitEyeSpeed(v, last, dtS) {
  const maxStep = MAX_EYE_SPEED_DEG_S * dtS;
  limitOneEye(v, last, LEFT_YAW, LEFT_PITCH, maxStep);
  limitOneEye(v, last, RIGHT_YAW, RIGHT_PITCH, maxStep);
}

function limitOneEye(v, last, yaw, pitch, maxStep) {
  const dYaw = difference(yaw, v[yaw], last[yaw]);
  const dPitch = v[pitch] - last[pitch];
  const step = Math.sqrt(dYaw * dYaw + dPitch * dPitch);
  if (step > maxStep) {
    const scale = maxStep / step;
    v[yaw] = last[yaw] + dYaw * scale;
    v[pitch] = last[pitch] + dPitch * scale;
  }
}

// The index of the first of `sorted` not below t (its length if none); in-order times,
// the usual case, are answered from the end.
function lowerBound(sorted, t) {
  let hi = sorted.length;
  if (hi === 0 || sorted[hi - 1] < t) return hi;
  let lo = 0;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (sorted[mid] < t) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

// One character's frames and what its last sample showed.
class Track {
  constructor() {
    this.times = []; // sorted
    this.values = []; // Float64Array per frame, in the same order
    this.frames = []; // the frames themselves: their discrete fields are what a sample copies
    this.output = new Float64Array(FIELDS); // the last sample's continuous fields
    this.outputNowS = 0; // and its local time
    this.hasOutput = false;
    this.extrapolating = false; // the last sample was past the newest frame
    this.rejoinError = new Float64Array(FIELDS); // step 3: what is blended away after a gap
    this.rejoinStartS = 0;
    this.rejoining = false;
    this.truth = new Float64Array(FIELDS); // scratch for the sample under way
    this.truthExtrapolates = false;
  }

  insert(frame, tS) {
    const { times } = this;
    const at = lowerBound(times, tS);
    if (times[at] === tS) {
      this.values[at] = valuesOf(frame);
      this.frames[at] = frame;
    } else {
      times.splice(at, 0, tS);
      this.values.splice(at, 0, valuesOf(frame));
      this.frames.splice(at, 0, frame);
    }
  }

  // Drops frames older than `cutoffS`, keeping at least the newest two.
  trim(cutoffS) {
    let drop = 0;
    while (this.times.length - drop > 2 && this.times[drop] < cutoffS) drop++;
    if (drop > 0) {
      this.times.splice(0, drop);
      this.values.splice(0, drop);
      this.frames.splice(0, drop);
    }
  }
}

export class FramePlayer {
  // delayS: how far behind the newest arrival to render (> 0; unset: two tick intervals as
  // measured from the frames, 0.1 s until two ticks were seen). maxExtrapolationS: how long
  // to go on at the last velocity when ticks stop, before holding (>= 0).
  constructor({ delayS, maxExtrapolationS = 0.1 } = {}) {
    if (delayS !== undefined && delayS !== null && !(Number.isFinite(delayS) && delayS > 0)) {
      throw new RangeError('FramePlayer: delayS must be positive and finite');
    }
    if (!(Number.isFinite(maxExtrapolationS) && maxExtrapolationS >= 0)) {
      throw new RangeError('FramePlayer: maxExtrapolationS must be >= 0 and finite');
    }
    this.delayOption = delayS ?? null;
    this.maxExtrapolationS = maxExtrapolationS;
    this.tracks = new Map(); // character_id -> Track
    // The clock (one server, one clock): docs/frame_player.md, "The clock".
    this.hasOffset = false;
    this.offsetEstimateS = 0;
    this.offsetUsedS = 0;
    this.outliersInARow = 0;
    this.ticksSeen = []; // the newest distinct t_s, sorted
    this.tickIntervalS = 0; // 0: not yet measured
    this.renderS = NaN;
    this.lastNowS = 0;
  }

  // The delay in use [s].
  delayS() {
    if (this.delayOption !== null) return this.delayOption;
    return this.tickIntervalS > 0 ? DEFAULT_DELAY_TICKS * this.tickIntervalS : DELAY_BEFORE_TICKS_S;
  }

  // The server-clock time the last sample rendered (NaN before the first).
  renderTimeS() {
    return this.renderS;
  }

  // A character's frame at its tick's time tS (server clock: the tick's t_s) that arrived at
  // local time arrivalS (any monotonic clock, in seconds). False, and ignored, when either
  // time is not finite or the frame names no character.
  push(frame, tS, arrivalS) {
    if (!Number.isFinite(tS) || !Number.isFinite(arrivalS) || typeof frame?.character_id !== 'string') return false;
    this.observeArrival(tS, arrivalS);
    let track = this.tracks.get(frame.character_id);
    if (!track) this.tracks.set(frame.character_id, (track = new Track()));
    track.insert(frame, tS);
    if (Number.isFinite(this.renderS)) track.trim(this.renderS - KEEP_S);
    return true;
  }

  // Forgets a character (it left the world).
  forget(characterId) {
    this.tracks.delete(characterId);
  }

  // The frame to show for characterId at local time nowS: a new object (discrete fields
  // shared with the pushed frame, new objects for the continuous ones), or null before the
  // character's first frame.
  sample(characterId, nowS) {
    const track = this.tracks.get(characterId);
    if (!track || track.times.length === 0 || !Number.isFinite(nowS)) return null;
    // Step 1.
    this.advanceClock(nowS);
    track.trim(this.renderS - KEEP_S);
    // Step 2.
    const out = track.truth;
    const source = this.truthAt(track, out);
    const extrapolating = track.truthExtrapolates;
    settle(out);
    // Step 3: ticks resumed after a gap; blend the difference from what was shown away.
    if (track.hasOutput && track.extrapolating && !extrapolating) {
      for (let s = 0; s < FIELDS; s++) {
        const error = difference(s, track.output[s], out[s]);
        track.rejoinError[s] = Number.isNaN(error) ? 0 : error; // a roll only one of them has
      }
      track.rejoinStartS = nowS;
      track.rejoining = true;
    }
    if (track.rejoining) {
      const delay = this.delayS();
      const weight = (track.rejoinStartS + delay - nowS) / delay;
      if (weight > 0) {
        for (let s = 0; s < FIELDS; s++) out[s] += weight * track.rejoinError[s];
        settle(out);
      } else {
        track.rejoining = false;
      }
    }
    // Step 4: no eye faster than 700 deg/s, whatever the clock or the rejoin did.
    if (track.hasOutput) limitEyeSpeed(out, track.output, Math.max(0, nowS - track.outputNowS));
    track.output.set(out);
    track.outputNowS = nowS;
    track.hasOutput = true;
    track.extrapolating = extrapolating;
    // Step 5.
    return frameOf(source, out);
  }

  // The clock learns from each tick once: the other characters' frames of a tick already
  // seen change nothing (or a crowd would count one stall's burst many times over).
  observeArrival(tS, arrivalS) {
    const seen = this.ticksSeen;
    const at = lowerBound(seen, tS);
    if (seen[at] === tS) return;
    if (at === 0 && seen.length === TICKS_REMEMBERED) return; // older than every tick remembered
    for (const neighbour of [seen[at - 1], seen[at]]) {
      if (neighbour === undefined) continue;
      const interval = Math.abs(tS - neighbour);
      if (this.tickIntervalS === 0 || interval < this.tickIntervalS) this.tickIntervalS = interval;
    }
    seen.splice(at, 0, tS);
    if (seen.length > TICKS_REMEMBERED) seen.shift();

    const offset = arrivalS - tS;
    if (!this.hasOffset) {
      this.offsetEstimateS = this.offsetUsedS = offset;
      this.hasOffset = true;
      return;
    }
    if (offset > this.offsetEstimateS + this.delayS()) {
      // A stall's burst, unless it goes on: then the latency really changed.
      if (++this.outliersInARow >= OUTLIERS_FOR_NEW_LATENCY) {
        this.offsetEstimateS = offset;
        this.outliersInARow = 0;
      }
    } else {
      this.outliersInARow = 0;
      this.offsetEstimateS += OFFSET_SMOOTHING * (offset - this.offsetEstimateS);
    }
    // A dead band: in steady state the render clock runs at exactly the local rate.
    if (Math.abs(this.offsetEstimateS - this.offsetUsedS) > DEAD_BAND_OF_DELAY * this.delayS()) {
      this.offsetUsedS = this.offsetEstimateS;
    }
  }

  advanceClock(nowS) {
    const target = nowS - this.offsetUsedS - this.delayS();
    if (!Number.isFinite(this.renderS)) {
      this.renderS = target;
      this.lastNowS = nowS;
      return;
    }
    const elapsed = nowS - this.lastNowS;
    if (elapsed <= 0) return; // the same display frame, or time given out of order
    this.lastNowS = nowS;
    const free = this.renderS + elapsed;
    const error = target - free;
    const slew = MAX_CLOCK_SLEW * elapsed;
    const next = error > CLOCK_SNAP_S ? target : free + Math.min(slew, Math.max(-slew, error));
    this.renderS = Math.max(this.renderS, next); // rendered time never runs backwards
  }

  // Step 2: the truth at the render time into `out`; returns the frame whose discrete fields
  // go with it and sets track.truthExtrapolates (the render time is past the newest frame).
  truthAt(track, out) {
    const { times, values, frames } = track;
    const n = times.length - 1;
    // Rounding must not take the discrete fields from the tick before.
    let r = this.renderS;
    const near = lowerBound(times, r - SAME_TICK_S);
    if (near <= n && times[near] <= r + SAME_TICK_S) r = times[near];
    track.truthExtrapolates = false;
    if (r <= times[0]) {
      out.set(values[0]);
      return frames[0];
    }
    if (r >= times[n]) {
      // Ticks stopped (or the next is late): go on at the last velocity, then hold.
      track.truthExtrapolates = r > times[n];
      if (n === 0) {
        out.set(values[0]);
      } else {
        const lead = Math.min(r - times[n], this.maxExtrapolationS);
        advance(out, values[n], values[n - 1], values[n], lead / (times[n] - times[n - 1]));
        if (Number.isNaN(out[HEAD_ROLL])) out[HEAD_ROLL] = values[n][HEAD_ROLL];
      }
      return frames[n];
    }
    // times[i] <= r < times[i + 1]
    let lo = 0;
    let hi = n;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (times[mid] <= r) lo = mid;
      else hi = mid;
    }
    const a = values[lo];
    advance(out, a, a, values[lo + 1], (r - times[lo]) / (times[lo + 1] - times[lo]));
    if (Number.isNaN(out[HEAD_ROLL])) out[HEAD_ROLL] = a[HEAD_ROLL];
    return frames[lo];
  }
}

// Step 5: the discrete fields of `source`, the continuous ones of `v`, in new objects.
function frameOf(source, v) {
  const frame = { ...source };
  frame.left_eye = { yaw_deg: v[LEFT_YAW], pitch_deg: v[LEFT_PITCH] };
  frame.right_eye = { yaw_deg: v[RIGHT_YAW], pitch_deg: v[RIGHT_PITCH] };
  frame.head = Number.isNaN(v[HEAD_ROLL])
    ? { yaw_deg: v[HEAD_YAW], pitch_deg: v[HEAD_PITCH] }
    : { yaw_deg: v[HEAD_YAW], pitch_deg: v[HEAD_PITCH], roll_deg: v[HEAD_ROLL] };
  frame.shoulder_yaw_deg = v[SHOULDER_YAW];
  frame.gaze_dir = { x: v[GAZE_X], y: v[GAZE_X + 1], z: v[GAZE_X + 2] };
  frame.fixation_m = { x: v[FIXATION_X], y: v[FIXATION_X + 1], z: v[FIXATION_X + 2] };
  frame.left_lid_closure = v[LEFT_LID];
  frame.right_lid_closure = v[RIGHT_LID];
  return frame;
}
