#!/usr/bin/env python3
"""watch_compact: a world's frames over a FRAME_ENCODING_COMPACT Watch stream, decoded.

Prints, once a second, the frames received and their mean bytes per character-frame on the
wire, and the first character's focus. With --verify it also watches the full stream and
compares the decoded frames with it at every tick both delivered (angles within 0.005 deg,
positions within 0.5 mm, ids and enums exact), and exits with 1 on a difference.

  watch_compact.py --server 127.0.0.1:50051 --token demo [--world columns] [--seconds 5] [--verify]
"""
import argparse
import sys
import threading
import time

from gazecast import Client, CompactDecoder, describe_error, short_name
from gazecast.v1 import service_pb2 as pb, types_pb2 as types

import grpc

ANGLE, METRE, DIRECTION = 0.005 + 1e-9, 0.0005 + 1e-9, 1.3e-4


def differences(full, decoded):
    """What differs beyond the quantum between a full frame and a decoded one."""
    out = []
    for name in ("character_id", "look_seq", "source", "look", "phase", "has_lids",
                 "looking_at", "eye_contact"):
        if getattr(full, name) != getattr(decoded, name):
            out.append(name)
    if list(full.looked_at_by) != list(decoded.looked_at_by):
        out.append("looked_at_by")
    for name in ("kind", "object_id", "character_id", "part"):
        if getattr(full.focus, name) != getattr(decoded.focus, name):
            out.append("focus." + name)
    if len(full.collisions) != len(decoded.collisions):
        out.append("collisions")
    pairs = [(full.left_eye.yaw_deg, decoded.left_eye.yaw_deg, ANGLE),
             (full.left_eye.pitch_deg, decoded.left_eye.pitch_deg, ANGLE),
             (full.right_eye.yaw_deg, decoded.right_eye.yaw_deg, ANGLE),
             (full.right_eye.pitch_deg, decoded.right_eye.pitch_deg, ANGLE),
             (full.head.yaw_deg, decoded.head.yaw_deg, ANGLE),
             (full.head.pitch_deg, decoded.head.pitch_deg, ANGLE),
             (full.shoulder_yaw_deg, decoded.shoulder_yaw_deg, ANGLE)]
    for axis in "xyz":
        pairs.append((getattr(full.fixation_m, axis), getattr(decoded.fixation_m, axis), METRE))
        pairs.append((getattr(full.focus.point_m, axis), getattr(decoded.focus.point_m, axis), METRE))
        pairs.append((getattr(full.gaze_dir, axis), getattr(decoded.gaze_dir, axis), DIRECTION))
    if any(abs(a - b) > tolerance for a, b, tolerance in pairs):
        out.append("a number beyond its quantum")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--token", default="")
    parser.add_argument("--world", default="columns")
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--verify", action="store_true")
    args = parser.parse_args()
    client = Client(args.server, args.token, args.world)

    lock = threading.Lock()
    full_ticks, decoded_ticks = {}, {}
    verified, problems = [0], []

    def compare(tick):
        if tick in full_ticks and tick in decoded_ticks:
            full, decoded = full_ticks.pop(tick), decoded_ticks.pop(tick)
            if len(full) != len(decoded):
                problems.append(f"tick {tick}: {len(decoded)} frames decoded, {len(full)} full")
            for a, b in zip(full, decoded):
                for what in differences(a, b):
                    problems.append(f"tick {tick}, {a.character_id}: {what}")
            verified[0] += 1

    full_stream = None
    if args.verify:
        full_stream = client.watch(pb.WatchRequest(world_id=args.world, encoding=pb.FRAME_ENCODING_FULL))

        def read_full():
            try:
                for message in full_stream:
                    with lock:
                        full_ticks[message.tick.tick] = list(message.tick.frames)
                        compare(message.tick.tick)
            except grpc.RpcError:
                pass  # cancelled at the end
        threading.Thread(target=read_full, daemon=True).start()

    stream = client.watch(pb.WatchRequest(world_id=args.world, encoding=pb.FRAME_ENCODING_COMPACT))
    decoder = CompactDecoder()
    start = last_report = time.monotonic()
    frames = wire_bytes = 0
    try:
        for message in stream:
            decoded, _ = decoder.apply(message)
            frames += len(decoded)
            wire_bytes += message.ByteSize()
            with lock:
                if args.verify:
                    decoded_ticks[message.tick.tick] = decoded
                    compare(message.tick.tick)
            now = time.monotonic()
            if now - last_report >= 1.0 and decoded:
                first = decoded[0]
                print(f"t {message.tick.t_s:7.2f} s  {frames} frames, "
                      f"{wire_bytes / max(frames, 1):.1f} B per character-frame; "
                      f"{first.character_id} {short_name(types.Source, first.source, 'SOURCE_')} "
                      f"focus {short_name(types.FocusKind, first.focus.kind, 'FOCUS_KIND_')} "
                      f"{first.focus.object_id or first.focus.character_id}", flush=True)
                last_report = now
            if now - start >= args.seconds:
                break
    except grpc.RpcError as error:
        sys.exit(f"watch_compact: {describe_error(error)}")
    finally:
        stream.cancel()
        if full_stream is not None:
            full_stream.cancel()
    if args.verify:
        print(f"verified {verified[0]} ticks: {len(problems)} differences")
        for p in problems[:10]:
            print("  " + p)
        if problems or verified[0] == 0:
            sys.exit(1)


if __name__ == "__main__":
    main()
