#!/usr/bin/env python3
"""Writes tests/vectors/frame_player.json, the frame player's shared test vectors (R35).

Two characters at 30 Hz for 6 s. Their eyes make main-sequence saccades between fixations
(never more than 690 deg/s from tick to tick, as the server's frames), their heads and
shoulders turn slowly, their lids blink. Each tick arrives 50 ms plus 0-40 ms of uniform
jitter after its time, in order; the ticks of 150 ms from gap.held_from_t_s are held back and
arrive in a burst with the tick after them. Deterministic: run it again for the same file.
See docs/frame_player.md.
"""
import json
import math
import random
from pathlib import Path

TICK_HZ = 30
DURATION_S = 6.0
BASE_LATENCY_S = 0.05
MAX_JITTER_S = 0.04
GAP_FROM_T_S = 3.0
GAP_LENGTH_S = 0.15
MAX_EYE_DEG_PER_TICK = 690.0 / TICK_HZ
EYE_HEIGHT_M = 1.6
IPD_M = 0.064


def saccade_track(rng, duration_s):
    """(start_s, length_s, from_yaw, from_pitch, to_yaw, to_pitch) for each look."""
    looks, t, yaw, pitch = [], 0.0, 0.0, 0.0
    while t < duration_s + 1.0:
        to_yaw = max(-30.0, min(30.0, yaw + rng.uniform(-40.0, 40.0)))
        to_pitch = max(-20.0, min(20.0, pitch + rng.uniform(-15.0, 15.0)))
        amplitude = math.hypot(to_yaw - yaw, to_pitch - pitch)
        length_s = 0.021 + 0.0022 * amplitude  # the main sequence
        looks.append((t, length_s, yaw, pitch, to_yaw, to_pitch))
        t += length_s + rng.uniform(0.25, 0.9)  # the fixation after it
        yaw, pitch = to_yaw, to_pitch
    return looks


def eye_at(looks, t):
    """Eye yaw, pitch at t, the look's index and whether it is shifting."""
    for i, (start, length, y0, p0, y1, p1) in enumerate(looks):
        nxt = looks[i + 1][0] if i + 1 < len(looks) else math.inf
        if start <= t < nxt:
            if t < start + length:
                s = (t - start) / length
                s = s * s * (3.0 - 2.0 * s)  # a smooth velocity profile
                return y0 + (y1 - y0) * s, p0 + (p1 - p0) * s, i, True
            return y1, p1, i, False
    return looks[0][2], looks[0][3], 0, False


def lid_at(blinks, t):
    for start in blinks:
        length = 0.15
        if start <= t < start + length:
            s = (t - start) / length
            return s / 0.3 if s < 0.3 else 1.0 - (s - 0.3) / 0.7
    return 0.0


def character(rng, cid, x_m):
    looks = saccade_track(rng, DURATION_S)
    blinks, t = [], rng.uniform(0.3, 1.5)
    while t < DURATION_S:
        blinks.append(t)
        t += rng.uniform(1.5, 4.5)
    head_phase, head_amp = rng.uniform(0, 2 * math.pi), rng.uniform(15, 35)
    frames, last_eye = [], None
    for k in range(int(DURATION_S * TICK_HZ) + 1):
        t = k / TICK_HZ
        eye_yaw, eye_pitch, look, shifting = eye_at(looks, t)
        if last_eye is not None:  # the server's speed limit, tick to tick
            dy, dp = eye_yaw - last_eye[0], eye_pitch - last_eye[1]
            step = math.hypot(dy, dp)
            if step > MAX_EYE_DEG_PER_TICK:
                scale = MAX_EYE_DEG_PER_TICK / step
                eye_yaw, eye_pitch = last_eye[0] + dy * scale, last_eye[1] + dp * scale
        last_eye = (eye_yaw, eye_pitch)
        head_yaw = head_amp * math.sin(0.9 * t + head_phase)
        head_pitch = -5.0 + 4.0 * math.sin(0.5 * t)
        shoulder_yaw = 0.3 * head_yaw
        total_yaw = math.radians(shoulder_yaw + head_yaw + eye_yaw)
        total_pitch = math.radians(head_pitch + eye_pitch)
        gaze = [math.sin(total_yaw) * math.cos(total_pitch), math.sin(total_pitch),
                math.cos(total_yaw) * math.cos(total_pitch)]
        distance_m = 3.0 + look % 4
        eye = [x_m, EYE_HEIGHT_M, 0.0]
        lid = lid_at(blinks, t)
        vergence = math.degrees(math.atan2(IPD_M / 2, distance_m))
        frames.append({
            "character_id": cid,
            "look_seq": str(look + 1),
            "focus": {"kind": "FOCUS_KIND_OBJECT", "object_id": f"object-{look % 5}",
                      "point_m": {"x": eye[0] + gaze[0] * distance_m,
                                  "y": eye[1] + gaze[1] * distance_m,
                                  "z": eye[2] + gaze[2] * distance_m}},
            "source": "SOURCE_UNDIRECTED",
            "look": "LOOK_CLASS_GAZE" if look % 3 else "LOOK_CLASS_GLANCE",
            "phase": "PHASE_SHIFTING" if shifting else "PHASE_FIXATING",
            "left_eye": {"yaw_deg": eye_yaw - vergence, "pitch_deg": eye_pitch},
            "right_eye": {"yaw_deg": eye_yaw + vergence, "pitch_deg": eye_pitch},
            "head": {"yaw_deg": head_yaw, "pitch_deg": head_pitch},
            "shoulder_yaw_deg": shoulder_yaw,
            "gaze_dir": {"x": gaze[0], "y": gaze[1], "z": gaze[2]},
            "fixation_m": {"x": eye[0] + gaze[0] * distance_m, "y": eye[1] + gaze[1] * distance_m,
                           "z": eye[2] + gaze[2] * distance_m},
            "left_lid_closure": lid,
            "right_lid_closure": lid,
            "has_lids": True,
        })
    return frames


def main():
    rng = random.Random(35)
    tracks = [character(rng, "ann", -0.5), character(rng, "bob", 0.5)]
    ticks, last_arrival = [], -math.inf
    held = []
    for k, frames in enumerate(zip(*tracks)):
        t = k / TICK_HZ
        arrival = max(last_arrival, t + BASE_LATENCY_S + rng.uniform(0.0, MAX_JITTER_S))
        tick = {"t_s": t, "arrival_s": arrival, "frames": list(frames)}
        if GAP_FROM_T_S - 1e-9 <= t < GAP_FROM_T_S + GAP_LENGTH_S - 1e-9:
            held.append(tick)  # a stall: these arrive with the next tick
            continue
        for h in held:
            h["arrival_s"] = arrival
        ticks.extend(held)
        held = []
        ticks.append(tick)
        last_arrival = arrival
    for tick in ticks:
        tick["t_s"] = round(tick["t_s"], 9)
        tick["arrival_s"] = round(tick["arrival_s"], 6)
        for f in tick["frames"]:
            for key in ("left_eye", "right_eye", "head"):
                f[key] = {k: round(v, 6) for k, v in f[key].items()}
            for key in ("gaze_dir", "fixation_m"):
                f[key] = {k: round(v, 7) for k, v in f[key].items()}
            f["focus"]["point_m"] = {k: round(v, 6) for k, v in f["focus"]["point_m"].items()}
            for key in ("shoulder_yaw_deg", "left_lid_closure", "right_lid_closure"):
                f[key] = round(f[key], 6)
    out = {
        "description": "R35 frame player test vectors; see docs/frame_player.md",
        "tick_hz": TICK_HZ,
        "base_latency_s": BASE_LATENCY_S,
        "max_jitter_s": MAX_JITTER_S,
        "gap": {"held_from_t_s": GAP_FROM_T_S, "length_s": GAP_LENGTH_S,
                "burst_arrival_s": next(t["arrival_s"] for t in ticks
                                        if t["t_s"] >= GAP_FROM_T_S - 1e-9)},
        "characters": ["ann", "bob"],
        "ticks": ticks,
    }
    path = Path(__file__).with_name("frame_player.json")
    path.write_text(json.dumps(out, separators=(",", ":")) + "\n")
    print(f"{path}: {len(ticks)} ticks")


if __name__ == "__main__":
    main()
