"""R35's frame player: a character's frames, arriving at the tick rate with network jitter,
shown at a renderer's rate. The algorithm is docs/frame_player.md's, step for step, as in
the C++ and JavaScript players; this file's comments name its sections."""
import bisect
import math

from gazecast.v1 import types_pb2

# The clock.
DELAY_TICKS = 2              # the default delay, in tick intervals
DELAY_BEFORE_TWO_TICKS_S = 0.1
OFFSET_GAIN = 0.05           # the offset estimate's smoothing, per tick
OUTLIERS_FOR_NEW_LATENCY = 30
DEAD_BAND = 0.1              # of the delay: the offset in use follows the estimate beyond it
SLEW = 0.1                   # of the elapsed time: how fast the render time may catch up
RESYNC_S = 1.0               # a render time further behind than this jumps (a page slept)
TICKS_REMEMBERED = 64        # distinct t_s kept to tell a tick seen before
# Sampling.
KEEP_S = 1.0                 # frames older than the render time less this are dropped
SAME_TICK_S = 1e-9           # a render time this close to a tick's t_s counts as that tick
MAX_EYE_SPEED_DEG_S = 700.0
EYE_SPEED_MARGIN = 0.999

# The continuous fields (docs/frame_player.md, "Fields"): (sub-message or None, field, kind).
YAW, ANGLE, CLOSURE, DIRECTION, POSITION = range(5)


def _continuous_fields():
    fields = [("left_eye", "yaw_deg", YAW), ("left_eye", "pitch_deg", ANGLE),
              ("right_eye", "yaw_deg", YAW), ("right_eye", "pitch_deg", ANGLE),
              ("head", "yaw_deg", YAW), ("head", "pitch_deg", ANGLE)]
    if "roll_deg" in types_pb2.HeadAngles.DESCRIPTOR.fields_by_name:
        fields.append(("head", "roll_deg", ANGLE))
    fields += [(None, "shoulder_yaw_deg", YAW),
               (None, "left_lid_closure", CLOSURE), (None, "right_lid_closure", CLOSURE)]
    fields += [("gaze_dir", axis, DIRECTION) for axis in "xyz"]
    fields += [("fixation_m", axis, POSITION) for axis in "xyz"]
    return tuple(fields)


FIELDS = _continuous_fields()
IS_YAW = tuple(kind == YAW for _, _, kind in FIELDS)
CLOSURES = tuple(i for i, (_, _, kind) in enumerate(FIELDS) if kind == CLOSURE)
GAZE_DIR = tuple(i for i, (_, _, kind) in enumerate(FIELDS) if kind == DIRECTION)
EYES = ((0, 1), (2, 3))  # (yaw, pitch) of the left and the right eye in FIELDS


def _wrap_deg(d):
    """A yaw difference into [-180, 180): the short way round."""
    return (d + 180.0) % 360.0 - 180.0


def _values(frame):
    return [getattr(getattr(frame, part) if part else frame, name) for part, name, _ in FIELDS]


def _difference(a, b):
    """b - a, field by field, yaws the short way round."""
    return [_wrap_deg(y - x) if yaw else y - x for x, y, yaw in zip(a, b, IS_YAW)]


def _plus(a, d, scale):
    return [x + dx * scale for x, dx in zip(a, d)]


def _settled(values):
    """Lid closures clamped to [0, 1], gaze_dir renormalised to unit length."""
    for i in CLOSURES:
        values[i] = min(1.0, max(0.0, values[i]))
    norm = math.sqrt(sum(values[i] * values[i] for i in GAZE_DIR))
    if norm > 0.0:
        for i in GAZE_DIR:
            values[i] /= norm
    return values


def _frame(discrete, values):
    """A new frame: the discrete fields of `discrete`, the continuous ones `values`."""
    out = types_pb2.CharacterFrame()
    out.CopyFrom(discrete)
    for (part, name, _), value in zip(FIELDS, values):
        holder = getattr(out, part) if part else out
        if getattr(holder, name) != value:  # else unset: an absent sub-message stays absent
            setattr(holder, name, value)
    return out


class _Clock:
    """The clock (docs/frame_player.md, "The clock"): one per player, for all its
    characters."""

    def __init__(self, delay_s):
        self.fixed_delay_s = delay_s
        self.tick_s = None        # the tick interval, once two distinct t_s were seen
        self.estimate = None      # of arrival_s - t_s
        self.offset = None        # the offset in use
        self.outliers = 0         # in a row
        self.ticks_seen = []      # the newest distinct t_s, sorted
        self.render_s = None
        self.last_now_s = None

    @property
    def delay_s(self):
        if self.fixed_delay_s is not None:
            return self.fixed_delay_s
        if self.tick_s is None:
            return DELAY_BEFORE_TWO_TICKS_S
        return DELAY_TICKS * self.tick_s

    def observe(self, t_s, arrival_s):
        """A push's times. Each tick counts once: the other characters' frames of a tick
        already seen change nothing (or a crowd would count one stall's burst many times)."""
        seen = self.ticks_seen
        at = bisect.bisect_left(seen, t_s)
        if at < len(seen) and seen[at] == t_s:
            return
        if len(seen) == TICKS_REMEMBERED and at == 0:
            return  # older than every tick remembered: counted long ago, or too late to matter
        for neighbour in seen[max(0, at - 1):at + 1]:
            gap = abs(t_s - neighbour)
            if self.tick_s is None or gap < self.tick_s:
                self.tick_s = gap
        seen.insert(at, t_s)
        if len(seen) > TICKS_REMEMBERED:
            del seen[0]

        d = arrival_s - t_s
        if self.estimate is None:
            self.estimate = self.offset = d
            return
        if d > self.estimate + self.delay_s:  # a stall's burst
            self.outliers += 1
            if self.outliers == OUTLIERS_FOR_NEW_LATENCY:  # no: the latency changed
                self.estimate, self.outliers = d, 0
        else:
            self.outliers = 0
            self.estimate += OFFSET_GAIN * (d - self.estimate)
        # A dead band: in steady state the render clock runs at exactly the local rate.
        if abs(self.estimate - self.offset) > DEAD_BAND * self.delay_s:
            self.offset = self.estimate

    def advance(self, now_s):
        target = now_s - self.offset - self.delay_s
        if self.render_s is None:
            self.render_s, self.last_now_s = target, now_s
            return
        elapsed = now_s - self.last_now_s
        if elapsed <= 0.0:  # the same now for every character of a display frame
            return
        free = self.render_s + elapsed
        error = target - free
        if error > RESYNC_S:
            render = target
        else:
            render = free + min(SLEW * elapsed, max(-SLEW * elapsed, error))
        self.render_s = max(render, self.render_s)  # never backwards
        self.last_now_s = now_s


class _Track:
    """One character's frames, sorted by t_s, and what its last sample showed."""

    def __init__(self):
        self.times = []
        self.frames = []
        self.values = []
        self.output = None          # the continuous values of the last sample
        self.output_now_s = None
        self.extrapolating = False
        self.rejoin_error = None    # e0 of a rejoin under way
        self.rejoin_from_s = None   # its switch time (local)

    def insert(self, t_s, frame):
        at = bisect.bisect_left(self.times, t_s)
        if at < len(self.times) and self.times[at] == t_s:  # the same tick again: replaces
            self.frames[at], self.values[at] = frame, _values(frame)
            return
        self.times.insert(at, t_s)
        self.frames.insert(at, frame)
        self.values.insert(at, _values(frame))

    def drop_before(self, t_s):
        """Frames older than t_s go, the newest two stay."""
        old = min(bisect.bisect_left(self.times, t_s), len(self.times) - 2)
        if old > 0:
            del self.times[:old], self.frames[:old], self.values[:old]

    def truth(self, r, max_extrapolation_s):
        """Step 2: (the frame whose discrete fields show, continuous values, extrapolating)
        at render time r."""
        times, values = self.times, self.values
        newest = len(times) - 1
        # Rounding must not take the discrete fields from the tick before.
        near = bisect.bisect_left(times, r - SAME_TICK_S)
        if near <= newest and times[near] <= r + SAME_TICK_S:
            r = times[near]
        if r <= times[0]:
            return self.frames[0], list(values[0]), False
        if r >= times[newest]:
            if newest == 0:
                return self.frames[0], list(values[0]), r > times[0]
            lead = min(r - times[newest], max_extrapolation_s)
            step = _difference(values[newest - 1], values[newest])
            velocity_scale = lead / (times[newest] - times[newest - 1])
            return (self.frames[newest], _plus(values[newest], step, velocity_scale),
                    r > times[newest])
        i = bisect.bisect_right(times, r) - 1  # t_i <= r < t_{i+1}
        a = (r - times[i]) / (times[i + 1] - times[i])
        return self.frames[i], _plus(values[i], _difference(values[i], values[i + 1]), a), False


class FramePlayer:
    """R35: buffers each character's frames and answers what it should look like at local
    time `now_s`, `delay_s` behind the newest arrival (docs/frame_player.md).

    push(frame, t_s, arrival_s): a CharacterFrame (kept, not copied: do not change it
    afterwards), its tick's server time and the local time it arrived (any monotonic clock,
    in seconds). sample(character_id, now_s): a new CharacterFrame, or None before the
    character's first frame. Call sample with the same now_s for every character of one
    display frame.
    """

    def __init__(self, delay_s=None, max_extrapolation_s=0.1):
        """delay_s: how far behind the newest arrival to render (None: two tick intervals,
        measured from the frames, 0.1 s until two ticks were seen)."""
        if delay_s is not None and not (math.isfinite(delay_s) and delay_s > 0.0):
            raise ValueError(f"delay_s must be positive and finite, not {delay_s!r}")
        if not (math.isfinite(max_extrapolation_s) and max_extrapolation_s >= 0.0):
            raise ValueError(f"max_extrapolation_s must be >= 0 and finite, "
                             f"not {max_extrapolation_s!r}")
        self.max_extrapolation_s = float(max_extrapolation_s)
        self._clock = _Clock(None if delay_s is None else float(delay_s))
        self._tracks = {}

    @property
    def render_time_s(self):
        """The server-clock time the last sample rendered; None before the first."""
        return self._clock.render_s

    @property
    def delay_s(self):
        """The delay in use."""
        return self._clock.delay_s

    def push(self, frame, t_s, arrival_s):
        """Takes a frame; False (and ignored) when a time is not finite."""
        t_s, arrival_s = float(t_s), float(arrival_s)
        if not (math.isfinite(t_s) and math.isfinite(arrival_s)):
            return False
        self._clock.observe(t_s, arrival_s)
        track = self._tracks.get(frame.character_id)
        if track is None:
            track = self._tracks[frame.character_id] = _Track()
        track.insert(t_s, frame)
        if self._clock.render_s is not None:
            track.drop_before(self._clock.render_s - KEEP_S)
        return True

    def sample(self, character_id, now_s):
        """The frame to show at local time now_s: a new CharacterFrame, or None before the
        character's first frame (or for a now_s that is not finite)."""
        track = self._tracks.get(character_id)
        now_s = float(now_s)
        if track is None or not math.isfinite(now_s):
            return None
        # 1. The clock advances to now; r is the render time.
        self._clock.advance(now_s)
        r = self._clock.render_s
        track.drop_before(r - KEEP_S)
        # 2. The truth at r.
        shown, truth, extrapolating = track.truth(r, self.max_extrapolation_s)
        output = _settled(truth)
        previous = track.output
        # 3. Rejoin: the error of the extrapolation blended away over the delay.
        if previous is not None and track.extrapolating and not extrapolating:
            track.rejoin_error = _difference(output, previous)
            track.rejoin_from_s = now_s
        if track.rejoin_error is not None:
            delay_s = self._clock.delay_s
            weight = (track.rejoin_from_s + delay_s - now_s) / delay_s
            if weight > 0.0:
                output = _settled(_plus(output, track.rejoin_error, weight))
            else:
                track.rejoin_error = None
        # 4. The eye speed guard, against the previous output.
        if previous is not None:
            limit = (MAX_EYE_SPEED_DEG_S * max(0.0, now_s - track.output_now_s)
                     * EYE_SPEED_MARGIN)
            for yaw, pitch in EYES:
                d_yaw = _wrap_deg(output[yaw] - previous[yaw])
                d_pitch = output[pitch] - previous[pitch]
                step = math.hypot(d_yaw, d_pitch)
                if step > limit:
                    scale = limit / step
                    output[yaw] = previous[yaw] + d_yaw * scale
                    output[pitch] = previous[pitch] + d_pitch * scale
        track.output, track.output_now_s, track.extrapolating = output, now_s, extrapolating
        # 5. A new frame: the discrete fields of the frame of step 2, the continuous of 3-4.
        return _frame(shown, output)
