#!/usr/bin/env python3
"""Writes scenes/vr-meeting.json: two people in headsets meet two of gazecast's characters.

- alice wears a head-only headset (R37): her head comes from the tracker, the model gives her
  eyes. She turns to whoever speaks.
- bob's headset tracks his eyes (R38, R39 FILTERED): he looks at the speaker's eyes, glances at
  the slides, and his eye samples stop for one second (5 s to 6 s) while his head goes on.
- carol and dave are the model's, in one conversation with both of them (R29).

The poses are what a WebXR client sends at 30 Hz: the viewer pose (the eyes' midpoint) and its
orientation (x y z w), and for bob each eye's world direction. Run it again after changing it:
    python3 scripts/make_vr_meeting.py > scenes/vr-meeting.json
"""

import json
import math

TICK_HZ = 60
DURATION_S = 12.0
POSE_HZ = 30
EYE_HEIGHT_M = 1.62
IPD_M = 0.064
DROPOUT_S = (5.0, 6.0)

PEOPLE = {  # id -> (root position, heading facing the table)
    "alice": ([-0.9, 0.0, -1.3], None),
    "bob": ([0.9, 0.0, -1.3], None),
}
MODELS = {
    "carol": [-0.9, 0.0, 1.3],
    "dave": [0.9, 0.0, 1.3],
}
SLIDES = [0.0, 1.5, 3.0]
# Who speaks from when (R29), and so whom the people look at.
TURNS = [(0.0, "carol"), (4.0, "dave"), (8.0, "carol")]


def heading_to(src, dst):
    return math.degrees(math.atan2(dst[0] - src[0], dst[2] - src[2]))


def eyes_of(root):
    return [root[0], root[1] + EYE_HEIGHT_M, root[2]]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def quat_yaw_pitch(yaw_deg, pitch_deg):
    """The face turned by yaw about +Y, then pitched up about its left axis (+X)."""
    y = math.radians(yaw_deg) / 2
    p = -math.radians(pitch_deg) / 2  # a rotation about +X tips +Z down; up is negative
    return quat_mul([0.0, math.sin(y), 0.0, math.cos(y)], [math.sin(p), 0.0, 0.0, math.cos(p)])


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def speaker_at(t):
    who = TURNS[0][1]
    for start, name in TURNS:
        if t >= start:
            who = name
    return who


def rounded(v):
    return [round(c, 6) for c in v]


def main():
    start = {name: root for name, (root, _) in PEOPLE.items()}
    table_centre = [0.0, 0.0, 0.0]
    characters = []
    for name, root in MODELS.items():
        characters.append({"id": name, "position": root,
                           "heading_deg": round(heading_to(root, table_centre), 3)})
    for name, root in start.items():
        character = {"id": name, "position": root,
                     "heading_deg": round(heading_to(root, table_centre), 3),
                     "tracking": {"head": True, "eyes": name == "bob"}}
        characters.append(character)

    script = [{"at_s": 0.0, "conversation": {"id": "meeting",
                                             "members": ["carol", "dave", "alice", "bob"],
                                             "speaker": "carol"}}]
    for start_s, name in TURNS[1:]:
        script.append({"at_s": start_s,
                       "set_speaker": {"conversation": "meeting", "speaker": name}})

    # The people's heads turn smoothly (about 60 deg/s at most) toward the speaker.
    yaw = {name: None for name in PEOPLE}
    for k in range(int(DURATION_S * POSE_HZ)):
        t = k / POSE_HZ
        for name, root in start.items():
            eye = eyes_of(root)
            speaker_eyes = eyes_of(MODELS[speaker_at(t)])
            # bob glances at the slides for 0.6 s in each turn.
            glancing = name == "bob" and (t % 4.0) >= 2.0 and (t % 4.0) < 2.6
            look_at = SLIDES if glancing else speaker_eyes
            wanted = heading_to(eye, look_at)
            if yaw[name] is None:
                yaw[name] = wanted
            step = 60.0 / POSE_HZ
            yaw[name] += max(-step, min(step, wanted - yaw[name]))
            horizontal = math.hypot(look_at[0] - eye[0], look_at[2] - eye[2])
            pitch = math.degrees(math.atan2(look_at[1] - eye[1], horizontal)) * 0.6
            pose = {"t_s": round(t, 4), "head_position_m": rounded(eye),
                    "head_orientation": rounded(quat_yaw_pitch(yaw[name], pitch))}
            if name == "bob" and not (DROPOUT_S[0] <= t < DROPOUT_S[1]):
                left_axis = [math.cos(math.radians(yaw[name])), 0.0,
                             -math.sin(math.radians(yaw[name]))]
                half = [c * IPD_M / 2 for c in left_axis]
                for side, sign in (("left_eye_dir", 1), ("right_eye_dir", -1)):
                    origin = [eye[i] + sign * half[i] for i in range(3)]
                    pose[side] = rounded(unit([look_at[i] - origin[i] for i in range(3)]))
            script.append({"at_s": round(t, 4), "character": name, "tracked_pose": pose})

    scene = {
        "seed": 36,
        "tick_hz": TICK_HZ,
        "duration_s": DURATION_S,
        "objects": [
            {"id": "table", "position": [0.0, 0.72, 0.0],
             "shape": {"box": {"half_extents": [0.5, 0.03, 0.6]}}, "interest": 0.2},
            {"id": "slides", "position": SLIDES, "shape": {"box": {"half_extents": [1.0, 0.6, 0.02]}},
             "interest": 0.8},
        ],
        "characters": characters,
        "script": script,
    }
    # One object, character and script step a line: readable, and diffs stay small.
    lines = []
    for key, value in scene.items():
        if isinstance(value, list):
            items = ",\n    ".join(json.dumps(v) for v in value)
            lines.append(f'  "{key}": [\n    {items}\n  ]')
        else:
            lines.append(f'  "{key}": {json.dumps(value)}')
    print("{\n" + ",\n".join(lines) + "\n}")


if __name__ == "__main__":
    main()
