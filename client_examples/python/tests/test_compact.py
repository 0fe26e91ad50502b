"""gazecast.CompactDecoder on hand-made CompactFrames (the format: proto/gazecast/v1/service.proto).
A live server's compact stream against its full one: watch_compact.py --verify, in
tests/clients/python_clients.sh."""
import unittest

from gazecast import CompactDecoder, service_pb2, types_pb2

# Mask bits, as CompactFrames numbers its fields.
LEFT_YAW, LEFT_PITCH, RIGHT_YAW_MINUS_LEFT, LID, LOOK_SEQ, STATE, FOCUS = 6, 9, 12, 15, 17, 18, 19
LOOKED_AT_BY = 22


def message(tick, records, masks, ids=None, gone=(), awareness=()):
    return service_pb2.WatchResponse(
        tick=types_pb2.WorldTick(tick=tick),
        compact=service_pb2.CompactFrames(ids=ids or {}, records=records, masks=masks,
                                          gone=gone, awareness=awareness))


def mask(*bits):
    return sum(1 << b for b in bits)


class CompactDecoderTest(unittest.TestCase):
    def first(self, decoder):
        state = (types_pb2.FOCUS_KIND_OBJECT | types_pb2.SOURCE_MONITOR << 3
                 | types_pb2.PHASE_FIXATING << 8 | 1 << 10)
        # Key 0 (ann) +1 from -1; then its fields in bit order; looked_at_by: one key, 2.
        records = [1, 1234, -250, 100, 500, 3, state, 2, 1, 2]
        return decoder.apply(message(
            10, records, [mask(LEFT_YAW, LEFT_PITCH, RIGHT_YAW_MINUS_LEFT, LID, LOOK_SEQ,
                               STATE, FOCUS, LOOKED_AT_BY)],
            ids={0: "ann", 1: "lamp", 2: "bob"}, awareness=[0, 0, 1 * 2 + 1]))

    def test_a_first_record_is_a_full_frame(self):
        frames, awareness = self.first(CompactDecoder())
        self.assertEqual(len(frames), 1)
        f = frames[0]
        self.assertEqual(f.character_id, "ann")
        self.assertAlmostEqual(f.left_eye.yaw_deg, 12.34)
        self.assertAlmostEqual(f.left_eye.pitch_deg, -2.5)
        self.assertAlmostEqual(f.right_eye.yaw_deg, 13.34)
        self.assertAlmostEqual(f.left_lid_closure, 0.5)
        self.assertEqual(f.look_seq, 3)
        self.assertEqual(f.focus.kind, types_pb2.FOCUS_KIND_OBJECT)
        self.assertEqual(f.focus.object_id, "lamp")
        self.assertEqual(f.source, types_pb2.SOURCE_MONITOR)
        self.assertEqual(f.phase, types_pb2.PHASE_FIXATING)
        self.assertTrue(f.has_lids)
        self.assertEqual(list(f.looked_at_by), ["bob"])
        self.assertEqual(list(awareness), [types_pb2.AwarenessChange(
            tick=10, character_id="ann", object_id="lamp", aware=True)])

    def test_a_later_record_carries_only_changes(self):
        decoder = CompactDecoder()
        self.first(decoder)
        frames, _ = decoder.apply(message(11, [1, 100], [mask(LEFT_YAW)]))
        f = frames[0]
        self.assertAlmostEqual(f.left_eye.yaw_deg, 13.34)
        self.assertAlmostEqual(f.right_eye.yaw_deg, 14.34)  # right = left + its difference
        self.assertEqual(f.focus.object_id, "lamp")
        self.assertEqual(list(f.looked_at_by), ["bob"])

    def test_a_tracked_head_carries_its_roll_and_its_eyes_source(self):
        # R36, R38: the roll is field 22 at mask bit 24 (after the lists); the state's bit 14
        # says there is one, bits 15-16 where tracked eyes come from (2: the samples).
        frames, _ = CompactDecoder().apply(message(
            1, [1, 1 << 14 | 2 << 15, -1250], [mask(STATE, 24)], ids={0: "me"}))
        self.assertTrue(frames[0].head.HasField("roll_deg"))
        self.assertAlmostEqual(frames[0].head.roll_deg, -12.5)
        self.assertTrue(frames[0].HasField("eyes_tracked") and frames[0].eyes_tracked)
        model, _ = CompactDecoder().apply(message(1, [1], [0], ids={0: "m"}))
        self.assertFalse(model[0].head.HasField("roll_deg"))
        self.assertFalse(model[0].HasField("eyes_tracked"))

    def test_gone_forgets_a_character(self):
        decoder = CompactDecoder()
        self.first(decoder)
        frames, _ = decoder.apply(message(12, [1, 100], [mask(LEFT_YAW)], gone=[0]))
        self.assertAlmostEqual(frames[0].left_eye.yaw_deg, 1.0)  # from 0 again

    def test_broken_messages_are_refused(self):
        ann = {0: "ann"}
        for records, masks, ids, why in (
                ([1, 5], [mask(LEFT_YAW, LEFT_PITCH)], ann, "cut short"),
                ([1, 5, 6], [mask(LEFT_YAW)], ann, "values left"),
                ([1], [1 << 25], ann, "bad key or mask"),
                ([1, 5], [mask(LEFT_YAW)], {}, "has no id")):
            with self.subTest(why), self.assertRaisesRegex(ValueError, why):
                CompactDecoder().apply(message(1, records, masks, ids))


if __name__ == "__main__":
    unittest.main()
