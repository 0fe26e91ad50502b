"""The compact-frame decoder: a FRAME_ENCODING_COMPACT Watch stream's frames as full
CharacterFrames (the format: CompactFrames in proto/gazecast/v1/service.proto)."""
import math

from gazecast.v1 import types_pb2 as types


class CompactDecoder:
    """The frames of a FRAME_ENCODING_COMPACT Watch stream as full CharacterFrames. One per
    stream: each message carries only the changes against what the stream sent before (the
    format: CompactFrames in proto/gazecast/v1/service.proto)."""

    SCALAR_FIELDS, LOOKED_AT_BY_BIT, COLLISIONS_BIT = 22, 22, 23
    HEAD_ROLL_BIT = 24  # R36: field 22, after the lists: head.roll_deg x100

    def __init__(self):
        self.ids = {}    # key -> id
        self.state = {}  # character key -> [values, looked_at_by keys, collision values]

    def apply(self, message):
        """One WatchResponse of the stream: (frames, awareness changes) it carried. Raises
        ValueError on a message that breaks the format."""
        m = message.compact
        self.ids.update(m.ids)
        for key in m.gone:
            self.state.pop(key, None)
        records = m.records
        at = 0

        def take():
            nonlocal at
            if at >= len(records):
                raise ValueError("compact frames: a record is cut short")
            at += 1
            return records[at - 1]

        def take_list(per_entry):
            count = take()
            if not 0 <= count <= 100000:
                raise ValueError("compact frames: bad list count")
            return [take() for _ in range(count * per_entry)]

        frames = []
        key = -1
        for mask in m.masks:
            key += take()
            if key < 0 or mask >> 25:
                raise ValueError(f"compact frames: bad key or mask at value {at}")
            s = self.state.setdefault(key, [[0] * self.SCALAR_FIELDS, [], [], 0])
            for f in range(self.SCALAR_FIELDS):
                if mask >> f & 1:
                    s[0][f] += take()
            if mask >> self.LOOKED_AT_BY_BIT & 1:
                s[1] = take_list(1)
            if mask >> self.COLLISIONS_BIT & 1:
                s[2] = take_list(2)
            if mask >> self.HEAD_ROLL_BIT & 1:
                s[3] += take()
            frames.append(self._frame(key, s))
        if at != len(records):
            raise ValueError("compact frames: values left after the records")
        if len(m.awareness) % 3:
            raise ValueError("compact frames: awareness not in threes")
        awareness = []
        a = m.awareness
        for i in range(0, len(a), 3):
            awareness.append(types.AwarenessChange(
                tick=message.tick.tick - a[i], character_id=self._id(a[i + 1]),
                object_id=self._id(a[i + 2] >> 1), aware=bool(a[i + 2] & 1)))
        return frames, awareness

    def _id(self, key):
        if key not in self.ids:
            raise ValueError(f"compact frames: key {key} has no id")
        return self.ids[key]

    def _frame(self, key, s):
        """Field numbers as in CompactFrames."""
        v, looked_at_by, collisions, head_roll = s
        f = types.CharacterFrame(character_id=self._id(key), look_seq=v[17])
        state = v[18]
        f.focus.kind = state & 7
        f.focus.part = state >> 11 & 7
        if f.focus.kind == types.FOCUS_KIND_OBJECT:
            f.focus.object_id = self._id(v[19] - 1)
        if f.focus.kind == types.FOCUS_KIND_CHARACTER:
            f.focus.character_id = self._id(v[19] - 1)
        if f.focus.kind != types.FOCUS_KIND_NONE:
            f.focus.point_m.x, f.focus.point_m.y, f.focus.point_m.z = v[3] / 1000, v[5] / 1000, v[4] / 1000
        f.source, f.look, f.phase = state >> 3 & 7, state >> 6 & 3, state >> 8 & 3
        f.has_lids = bool(state >> 10 & 1)
        f.left_eye.yaw_deg, f.left_eye.pitch_deg = v[6] / 100, v[9] / 100
        f.right_eye.yaw_deg, f.right_eye.pitch_deg = (v[6] + v[12]) / 100, (v[9] + v[13]) / 100
        f.head.yaw_deg, f.head.pitch_deg = v[7] / 100, v[10] / 100
        if state >> 14 & 1:  # R36: a tracked head's roll
            f.head.roll_deg = head_roll / 100
        eyes = state >> 15 & 3  # R38: 0 not tracked, 1 the model's, 2 the samples'
        if eyes:
            f.eyes_tracked = eyes == 2
        f.shoulder_yaw_deg = v[14] / 100
        yaw, pitch = math.radians(v[8] / 100), math.radians(v[11] / 100)
        f.gaze_dir.x = math.cos(pitch) * math.sin(yaw)
        f.gaze_dir.y = math.sin(pitch)
        f.gaze_dir.z = math.cos(pitch) * math.cos(yaw)
        f.fixation_m.x, f.fixation_m.y, f.fixation_m.z = v[0] / 1000, v[2] / 1000, v[1] / 1000
        f.left_lid_closure, f.right_lid_closure = v[15] / 1000, (v[15] + v[16]) / 1000
        if v[20] > 0:
            f.looking_at = self._id(v[20] - 1)
        if v[21] > 0:
            f.eye_contact = self._id(v[21] - 1)
        f.looked_at_by.extend(self._id(k) for k in looked_at_by)
        for i in range(0, len(collisions) - 1, 2):
            f.collisions.add(object_id=self._id(collisions[i]), ttc_s=collisions[i + 1] / 1000)
        return f
