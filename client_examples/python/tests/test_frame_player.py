"""gazecast.FramePlayer (R35) on the shared test vectors, tests/vectors/frame_player.json: the
properties docs/frame_player.md ends with, sampled at 72, 90 and 120 Hz.

Run with the Python that has the gazecast package installed:
  python -m unittest discover -s client_examples/python/tests
GAZECAST_VECTORS names another vectors file.
"""
import json
import math
import os
import unittest
from pathlib import Path

from google.protobuf import json_format

from gazecast import FramePlayer
from gazecast.v1 import types_pb2

VECTORS = Path(os.environ.get("GAZECAST_VECTORS") or
               Path(__file__).resolve().parents[3] / "tests" / "vectors" / "frame_player.json")
RATES_HZ = (72, 90, 120)
MAX_EYE_SPEED_DEG_S = 700.0
MAX_EXTRAPOLATION_S = 0.1
# The doc's tolerances: angles (deg), lid closures, vectors (gaze_dir, fixation_m).
ANGLE, LID, VECTOR = 0.05, 0.001, 1e-4
# (sub-message or None, field, tolerance, is a yaw) of every continuous field.
CONTINUOUS = [("left_eye", "yaw_deg", ANGLE, True), ("left_eye", "pitch_deg", ANGLE, False),
              ("right_eye", "yaw_deg", ANGLE, True), ("right_eye", "pitch_deg", ANGLE, False),
              ("head", "yaw_deg", ANGLE, True), ("head", "pitch_deg", ANGLE, False),
              (None, "shoulder_yaw_deg", ANGLE, True),
              (None, "left_lid_closure", LID, False), (None, "right_lid_closure", LID, False)]
CONTINUOUS += [("gaze_dir", axis, VECTOR, False) for axis in "xyz"]
CONTINUOUS += [("fixation_m", axis, VECTOR, False) for axis in "xyz"]
ANGLES = [(part, name) for part, name, _, _ in CONTINUOUS[:7]]


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


def get(frame, part, name):
    return getattr(getattr(frame, part) if part else frame, name)


def discrete_only(frame):
    """A copy with every continuous field zeroed: what must equal the tick's."""
    copy = types_pb2.CharacterFrame()
    copy.CopyFrom(frame)
    for part, name, _, _ in CONTINUOUS:
        setattr(getattr(copy, part) if part else copy, name, 0.0)
    return copy


def load_vectors():
    data = json.loads(VECTORS.read_text())
    for tick in data["ticks"]:
        tick["frames"] = {f["character_id"]: json_format.ParseDict(f, types_pb2.CharacterFrame())
                          for f in tick["frames"]}
    return data


class Sample:
    __slots__ = ("now", "render", "frames", "newest", "probe")

    def __init__(self, now, render, frames, newest, probe):
        self.now, self.render, self.frames, self.newest, self.probe = (
            now, render, frames, newest, probe)


def replay(data, rate_hz):
    """Plays the vectors into a fresh player: at each display frame, the ticks arrived by
    then are pushed and both characters sampled; between display frames, a probe samples at
    the local time at which the render clock, running on, reaches the next tick's t_s. The
    samples in order, each with the index of the newest tick pushed by then."""
    player = FramePlayer(max_extrapolation_s=MAX_EXTRAPOLATION_S)
    ticks = data["ticks"]
    by_time = sorted(range(len(ticks)), key=lambda k: ticks[k]["t_s"])
    samples, pushed, newest = [], 0, -1
    next_probe = 0  # into by_time
    last_now = None

    def sample_at(now, probe):
        nonlocal pushed, newest, last_now
        while pushed < len(ticks) and ticks[pushed]["arrival_s"] <= now:
            for frame in ticks[pushed]["frames"].values():
                assert player.push(frame, ticks[pushed]["t_s"], ticks[pushed]["arrival_s"])
            if newest < 0 or ticks[pushed]["t_s"] > ticks[newest]["t_s"]:
                newest = pushed
            pushed += 1
        frames = {c: player.sample(c, now) for c in data["characters"]}
        if all(f is not None for f in frames.values()):
            samples.append(Sample(now, player.render_time_s, frames, newest, probe))
        last_now = now

    end_s = ticks[-1]["arrival_s"] + 0.5
    for n in range(int(end_s * rate_hz) + 1):
        sample_at(n / rate_hz, None)
        next_display = (n + 1) / rate_hz
        while player.render_time_s is not None and next_probe < len(by_time):
            k = by_time[next_probe]
            if ticks[k]["t_s"] <= player.render_time_s:  # rendered past already
                next_probe += 1
                continue
            at = ticks[k]["t_s"] + (last_now - player.render_time_s)
            if at >= next_display:
                break
            next_probe += 1
            if at > last_now:
                sample_at(at, k)
    return player, samples


def truth(data, character, r):
    """The ticks' values interpolated at render time r, as docs/frame_player.md says."""
    ticks = data["ticks"]
    i = max(k for k in range(len(ticks)) if ticks[k]["t_s"] <= r)
    a_frame, b_frame = ticks[i]["frames"][character], ticks[i + 1]["frames"][character]
    a = (r - ticks[i]["t_s"]) / (ticks[i + 1]["t_s"] - ticks[i]["t_s"])
    values = {}
    for part, name, _, is_yaw in CONTINUOUS:
        x, y = get(a_frame, part, name), get(b_frame, part, name)
        values[(part, name)] = x + (wrap(y - x) if is_yaw else y - x) * a
    norm = math.sqrt(sum(values[("gaze_dir", axis)] ** 2 for axis in "xyz"))
    for axis in "xyz":
        values[("gaze_dir", axis)] /= norm
    return values


class FramePlayerVectorsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.data = load_vectors()
        cls.tick_s = 1.0 / cls.data["tick_hz"]
        cls.runs = {rate: replay(cls.data, rate) for rate in RATES_HZ}

    def assert_close(self, frame, expected, what):
        """Every continuous field of `frame` within its tolerance of `expected` (a frame, or
        values by (part, name))."""
        for part, name, tolerance, is_yaw in CONTINUOUS:
            want = (expected[(part, name)] if isinstance(expected, dict)
                    else get(expected, part, name))
            got = get(frame, part, name)
            off = abs(wrap(got - want)) if is_yaw else abs(got - want)
            self.assertLessEqual(off, tolerance, f"{what}: {part or ''}.{name} {got} vs {want}")

    def test_rendered_time_never_steps_back(self):
        for rate, (_, samples) in self.runs.items():
            for before, after in zip(samples, samples[1:]):
                self.assertGreaterEqual(after.render, before.render,
                                        f"{rate} Hz: render time stepped back at {after.now}")

    def test_no_eye_faster_than_700_deg_s(self):
        for rate, (_, samples) in self.runs.items():
            for before, after in zip(samples, samples[1:]):
                dt = after.now - before.now
                for c in self.data["characters"]:
                    for eye in ("left_eye", "right_eye"):
                        a, b = getattr(before.frames[c], eye), getattr(after.frames[c], eye)
                        step = math.hypot(wrap(b.yaw_deg - a.yaw_deg), b.pitch_deg - a.pitch_deg)
                        self.assertLessEqual(step, MAX_EYE_SPEED_DEG_S * dt + 1e-9,
                                             f"{rate} Hz, {c} {eye} at {after.now:.4f} s: "
                                             f"{step / dt:.0f} deg/s")

    def rejoin_end(self, player, rate):
        """The local time by which the rejoin after the gap is done (a display frame after
        the burst's arrival plus the delay: the switch is at the first sample after it)."""
        return self.data["gap"]["burst_arrival_s"] + player.delay_s + 1.0 / rate

    def test_each_tick_at_its_own_time(self):
        gap = self.data["gap"]
        ticks = self.data["ticks"]
        for rate, (player, samples) in self.runs.items():
            rejoin_end = self.rejoin_end(player, rate)
            # Render times within the gap and its rejoin: from the last tick before it to
            # what was rendered when the rejoin ended.
            skip_from = gap["held_from_t_s"] - self.tick_s + 1e-9
            skip_to = max(s.render for s in samples if s.now <= rejoin_end)
            last_render = samples[-1].render
            eligible = {k for k, t in enumerate(ticks)
                        if 1.0 <= t["t_s"] <= last_render
                        and not skip_from <= t["t_s"] <= skip_to}
            probed = set()
            for s in samples:
                if s.probe not in eligible or abs(s.render - ticks[s.probe]["t_s"]) > 1e-9:
                    continue  # the clock was slewing: it did not reach the tick exactly
                probed.add(s.probe)
                for c in self.data["characters"]:
                    tick = ticks[s.probe]["frames"][c]
                    self.assert_close(s.frames[c], tick,
                                      f"{rate} Hz, {c} at t_s {ticks[s.probe]['t_s']}")
                    self.assertEqual(discrete_only(s.frames[c]),
                                     discrete_only(tick),
                                     f"{rate} Hz, {c}: discrete fields at {s.render}")
            self.assertGreaterEqual(len(probed), 0.9 * len(eligible),
                                    f"{rate} Hz: {len(probed)} of {len(eligible)} ticks probed")

    def test_extrapolation_stops_after_max_extrapolation(self):
        ticks = self.data["ticks"]
        for rate, (_, samples) in self.runs.items():
            held = [s for s in samples
                    if s.render - ticks[s.newest]["t_s"] > MAX_EXTRAPOLATION_S + 1e-9]
            self.assertTrue(held, f"{rate} Hz: the gap never held a character")
            for s in held:
                newest, before = ticks[s.newest], ticks[s.newest - 1]
                scale = MAX_EXTRAPOLATION_S / (newest["t_s"] - before["t_s"])
                for c in self.data["characters"]:
                    f, g = newest["frames"][c], before["frames"][c]
                    expected = {}
                    for part, name, _, is_yaw in CONTINUOUS:
                        x, y = get(g, part, name), get(f, part, name)
                        expected[(part, name)] = y + (wrap(y - x) if is_yaw else y - x) * scale
                    for name in ("left_lid_closure", "right_lid_closure"):
                        expected[(None, name)] = min(1.0, max(0.0, expected[(None, name)]))
                    norm = math.sqrt(sum(expected[("gaze_dir", a)] ** 2 for a in "xyz"))
                    for axis in "xyz":
                        expected[("gaze_dir", axis)] /= norm
                    self.assert_close(s.frames[c], expected, f"{rate} Hz, {c} held at {s.now:.4f} s")

    def test_rejoin_has_no_jump_and_ends_within_the_delay(self):
        burst = self.data["gap"]["burst_arrival_s"]
        for rate, (player, samples) in self.runs.items():
            rejoin_end = self.rejoin_end(player, rate)
            around = [s for s in samples if burst - 2.0 / rate <= s.now <= rejoin_end + 2.0 / rate]
            self.assertGreater(len(around), 3)
            for before, after in zip(around, around[1:]):
                dt = after.now - before.now
                for c in self.data["characters"]:
                    for part, name in ANGLES:
                        step = abs(wrap(get(after.frames[c], part, name)
                                        - get(before.frames[c], part, name)))
                        self.assertLessEqual(step, MAX_EYE_SPEED_DEG_S * dt + 1e-9,
                                             f"{rate} Hz, {c} {part}.{name} jumps at {after.now:.4f} s")
            after_rejoin = [s for s in samples if rejoin_end <= s.now <= rejoin_end + 0.5]
            self.assertTrue(after_rejoin)
            for s in after_rejoin:
                for c in self.data["characters"]:
                    self.assert_close(s.frames[c], truth(self.data, c, s.render),
                                      f"{rate} Hz, {c} after the rejoin at {s.now:.4f} s")


def scenario(tick_hz, seconds, latency_s, frames_at, characters=("ann",), held=range(0)):
    """Ticks in the vectors' form: frames_at(character, t) gives each frame; each tick
    arrives latency_s(t) after its time, those numbered in `held` together with the first
    tick after them."""
    ticks, waiting = [], []
    for k in range(int(seconds * tick_hz) + 1):
        t = k / tick_hz
        tick = {"t_s": t, "arrival_s": t + latency_s(t),
                "frames": {c: frames_at(c, t) for c in characters}}
        if k in held:
            waiting.append(tick)
            continue
        for w in waiting:
            w["arrival_s"] = tick["arrival_s"]
        ticks += waiting + [tick]
        waiting = []
    return {"tick_hz": tick_hz, "characters": list(characters), "ticks": ticks}


def moving_frame(character, t):
    """Head and eyes swinging 40 deg either way once a second (up to 250 deg/s)."""
    f = types_pb2.CharacterFrame(character_id=character, look_seq=1)
    f.head.yaw_deg = 40.0 * math.sin(2 * math.pi * t)
    f.left_eye.yaw_deg = f.right_eye.yaw_deg = 40.0 * math.sin(2 * math.pi * t + 1.0)
    f.gaze_dir.z = 1.0
    return f


class FramePlayerScenarioTest(unittest.TestCase):
    """What the vectors leave quiet (their eyes fixate through the gap): a gap in mid-motion,
    a jump no eye can make, a latency step, a crowd."""

    def test_gap_in_motion_extrapolates_then_rejoins_smoothly(self):
        # 150 ms held back where extrapolating ends 19 deg off the truth (the rejoin's e0):
        # unblended, the switch would jump 1,350 deg/s at 72 Hz.
        data = scenario(30, 4.0, lambda t: 0.06, moving_frame, held=range(70, 75))
        ticks = data["ticks"]
        burst = next(t["arrival_s"] for t in ticks if t["t_s"] >= 70 / 30)
        for rate in RATES_HZ:
            player, samples = replay(data, rate)
            held = [s for s in samples if s.render - ticks[s.newest]["t_s"] > MAX_EXTRAPOLATION_S
                    and s.now < burst]
            self.assertTrue(held)
            for s in held:
                f, g = ticks[s.newest]["frames"]["ann"], ticks[s.newest - 1]["frames"]["ann"]
                ahead = f.head.yaw_deg + (f.head.yaw_deg - g.head.yaw_deg) * MAX_EXTRAPOLATION_S * 30
                self.assertAlmostEqual(s.frames["ann"].head.yaw_deg, ahead, delta=ANGLE)
            window = [s for s in samples if burst - 0.05 <= s.now <= burst + 0.2]
            for before, after in zip(window, window[1:]):
                limit = MAX_EYE_SPEED_DEG_S * (after.now - before.now) + 1e-9
                for part, name in ANGLES:
                    step = abs(get(after.frames["ann"], part, name) - get(before.frames["ann"], part, name))
                    self.assertLessEqual(step, limit, f"{rate} Hz: {part}.{name} at {after.now:.4f}")
            end = burst + player.delay_s + 1.0 / rate
            for s in samples:
                if end <= s.now <= end + 0.5:
                    self.assert_close_to_truth(data, s)

    def assert_close_to_truth(self, data, s):
        expected = truth(data, "ann", s.render)
        for part, name in ANGLES:
            self.assertAlmostEqual(get(s.frames["ann"], part, name), expected[(part, name)],
                                   delta=ANGLE, msg=f"{part}.{name} at {s.now:.4f}")

    def test_eye_speed_guard_holds_a_jump(self):
        def jumping(character, t):
            f = types_pb2.CharacterFrame(character_id=character)
            f.left_eye.yaw_deg = f.right_eye.pitch_deg = 0.0 if t < 1.0 else 60.0
            return f
        data = scenario(30, 2.0, lambda t: 0.05, jumping)
        for rate in RATES_HZ:
            _, samples = replay(data, rate)
            for before, after in zip(samples, samples[1:]):
                for eye in ("left_eye", "right_eye"):
                    a, b = getattr(before.frames["ann"], eye), getattr(after.frames["ann"], eye)
                    step = math.hypot(b.yaw_deg - a.yaw_deg, b.pitch_deg - a.pitch_deg)
                    self.assertLessEqual(step, MAX_EYE_SPEED_DEG_S * (after.now - before.now) + 1e-9)
            self.assertEqual(samples[-1].frames["ann"].left_eye.yaw_deg, 60.0)

    def test_latency_step_slews_the_render_clock_without_stepping_back(self):
        def still(character, t):
            return types_pb2.CharacterFrame(character_id=character)
        data = scenario(30, 7.0, lambda t: 0.05 if t < 2.0 else 0.3, still)
        player, samples = replay(data, 60)
        for before, after in zip(samples, samples[1:]):
            moved, elapsed = after.render - before.render, after.now - before.now
            self.assertGreaterEqual(moved, 0.0)
            if before.now > 0.5:  # from then on it only ever slews
                self.assertLessEqual(moved, 1.1 * elapsed + 1e-9)
                self.assertGreaterEqual(moved, 0.9 * elapsed - 1e-9)
        last = samples[-1]
        self.assertAlmostEqual(last.render, last.now - 0.3 - player.delay_s, delta=1e-9)

    def test_each_tick_counts_once_for_the_clock(self):
        """A crowd's player renders the same times as one character's."""
        def latency(t):
            return 0.05 + 0.04 * ((t * 7919.0) % 1.0)
        crowd = [f"c{i}" for i in range(40)]
        one = replay(scenario(30, 4.0, latency, moving_frame, held=range(60, 65)), 90)[1]
        many = replay(scenario(30, 4.0, latency, moving_frame, crowd, held=range(60, 65)), 90)[1]
        self.assertEqual([s.render for s in one], [s.render for s in many])


class FramePlayerSurfaceTest(unittest.TestCase):
    def frame(self, character="ann", yaw=0.0):
        f = types_pb2.CharacterFrame(character_id=character, look_seq=1)
        f.left_eye.yaw_deg = f.right_eye.yaw_deg = yaw
        f.gaze_dir.z = 1.0
        return f

    def test_nothing_before_the_first_frame(self):
        player = FramePlayer()
        self.assertIsNone(player.sample("ann", 1.0))
        self.assertIsNone(player.render_time_s)
        self.assertAlmostEqual(player.delay_s, 0.1)

    def test_non_finite_times_are_ignored(self):
        player = FramePlayer()
        self.assertFalse(player.push(self.frame(), math.nan, 1.0))
        self.assertFalse(player.push(self.frame(), 0.0, math.inf))
        self.assertIsNone(player.sample("ann", 1.0))
        self.assertTrue(player.push(self.frame(), 0.0, 0.05))

    def test_delay_is_two_ticks_once_two_were_seen(self):
        player = FramePlayer()
        player.push(self.frame(), 0.0, 0.05)
        player.push(self.frame("bob"), 0.0, 0.05)
        self.assertAlmostEqual(player.delay_s, 0.1)
        player.push(self.frame(), 1 / 60, 1 / 60 + 0.05)
        self.assertAlmostEqual(player.delay_s, 2 / 60)
        self.assertAlmostEqual(FramePlayer(delay_s=0.25).delay_s, 0.25)

    def test_sample_is_a_new_frame(self):
        player = FramePlayer()
        pushed = self.frame(yaw=10.0)
        player.push(pushed, 0.0, 0.05)
        shown = player.sample("ann", 0.3)
        self.assertIsNot(shown, pushed)
        self.assertEqual(shown, pushed)
        shown.left_eye.yaw_deg = 99.0
        self.assertEqual(player.sample("ann", 0.4).left_eye.yaw_deg, 10.0)

    def test_yaw_interpolates_the_short_way_round(self):
        player = FramePlayer(delay_s=0.1)
        a, b = self.frame(), self.frame()
        a.head.yaw_deg, b.head.yaw_deg = 170.0, -170.0
        player.push(a, 0.0, 0.0)
        player.push(b, 0.1, 0.1)  # both at offset 0: the render clock is now - 0.1
        halfway = player.sample("ann", 0.15).head.yaw_deg
        self.assertAlmostEqual(wrap(halfway), -180.0)

    def test_a_render_time_a_rounding_below_a_tick_is_that_tick(self):
        player = FramePlayer(delay_s=0.1)
        a, b = self.frame(), self.frame()
        b.look_seq = 2
        for t, f in ((0.0, a), (0.1, b)):
            player.push(f, t, t)
        self.assertEqual(player.sample("ann", 0.2 - 1e-12).look_seq, 2)

    def test_lids_stay_shut_and_gaze_stays_unit_length(self):
        player = FramePlayer(delay_s=0.1)
        a, b = self.frame(), self.frame()
        a.left_lid_closure, b.left_lid_closure = 0.5, 1.0
        a.gaze_dir.x, a.gaze_dir.z = 1.0, 0.0  # a quarter turn: halfway is 0.71 long
        for t, f in ((0.0, a), (0.1, b)):
            player.push(f, t, t)
        halfway = player.sample("ann", 0.15)
        self.assertAlmostEqual(math.hypot(halfway.gaze_dir.x, halfway.gaze_dir.z), 1.0)
        extrapolated = player.sample("ann", 0.25)  # 0.05 s past the newest: 1.25, shut
        self.assertEqual(extrapolated.left_lid_closure, 1.0)

    def test_bad_options_are_refused(self):
        for bad in (0.0, -1.0, math.nan):
            with self.assertRaises(ValueError):
                FramePlayer(delay_s=bad)
        with self.assertRaises(ValueError):
            FramePlayer(max_extrapolation_s=-0.1)


if __name__ == "__main__":
    unittest.main()
