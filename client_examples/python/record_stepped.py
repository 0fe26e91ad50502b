#!/usr/bin/python3
"""record_stepped: run a scene through gazecast-server in a STEPPED world and record every
tick to a JSON-lines file, for offline use (analysis, animation baking, regression tests).

  record_stepped.py --server 127.0.0.1:50051 --scene scenes/monitor.json --out run.jsonl
                    [--duration-s S] [--world ID] [--admin-token T] [--scene-calls PATH]

The scene is a gazecast-sim scene file (scenes/README.md). This script does not interpret
it: `gazecast-scene-calls` (built with the server) turns it into the service calls that
replay it, the same ones the service tests send, with every script step (immediate,
monitor, purge, set_object, remove_object, set_body, set_controllers) before the tick the
simulator applies it in. The script sends them in order, and writes each Step's ticks in
the simulator's line format (frames, events, awareness changes per tick, in that order), so
the same scene gives the same records as `gazecast-sim SCENE`, without its closing CANCELLED
events. The world is deleted at the end.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

import grpc
from google.protobuf import json_format

from gazecast import Client, describe_error, short_name
from gazecast.v1 import service_pb2 as pb, types_pb2 as types

_HERE = os.path.dirname(os.path.abspath(__file__))


def scene_calls_tool(given):
    """The gazecast-scene-calls binary: --scene-calls, else on PATH, else in build/."""
    if given:
        return given
    found = shutil.which("gazecast-scene-calls")
    return found or os.path.join(_HERE, "..", "..", "build", "server", "app", "gazecast-scene-calls")


def scene_calls(tool, scene_path, world, duration_s):
    """The calls that replay the scene, as (rpc name, request message) pairs."""
    command = [tool, scene_path, "--world", world]
    if duration_s:
        command += ["--duration", repr(duration_s)]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise ValueError(done.stderr.strip() or f"{tool} failed ({done.returncode})")
    for line in done.stdout.splitlines():
        call = json.loads(line)
        request = getattr(pb, call["rpc"] + "Request")()
        json_format.ParseDict(call["request"], request)
        yield call["rpc"], request


def angles(a):
    return {"yaw_deg": a.yaw_deg, "pitch_deg": a.pitch_deg}


def xyz(v):
    return [v.x, v.y, v.z]


def tick_records(tick, tick_hz):
    """The simulator's records of one tick: events, awareness changes, contacts, frames."""
    t = tick.tick / tick_hz
    for e in tick.events:
        record = {"type": "event", "tick": e.tick, "t": e.tick / tick_hz,
                  "character": e.character_id, "request": e.request_id,
                  "requester": e.requester, "event": types.EventKind.Name(e.event)[11:]}
        if e.reason:
            record["reason"] = types.Reason.Name(e.reason)[7:]
        if e.event == types.EVENT_KIND_LOCK_BUSY:
            record["holder"] = e.holder_request_id
        if e.duplicate_submission:
            record["duplicate"] = True
        if e.action_id:  # R33: an action's own events, as the simulator writes them
            record["action"] = e.action_id
        if e.period:
            record["period"] = e.period
        yield record
    for a in tick.awareness:
        yield {"type": "aware", "tick": a.tick, "t": a.tick / tick_hz, "character": a.character_id,
               "object": a.object_id, "aware": a.aware}
    for c in tick.contacts:  # R28: eye contact begun or ended
        yield {"type": "contact", "tick": c.tick, "t": c.tick / tick_hz, "a": c.a, "b": c.b,
               "started": c.started}
    for f in tick.frames:
        focus = {"kind": short_name(types.FocusKind, f.focus.kind, "FOCUS_KIND_")}
        if f.focus.kind == types.FOCUS_KIND_OBJECT:
            focus["object"] = f.focus.object_id
        if f.focus.kind == types.FOCUS_KIND_CHARACTER:  # R26
            focus["character"] = f.focus.character_id
            focus["part"] = short_name(types.CharacterPart, f.focus.part, "CHARACTER_PART_")
        if f.focus.kind != types.FOCUS_KIND_NONE:
            focus["point"] = xyz(f.focus.point_m)
        frame = {"type": "frame", "tick": tick.tick, "t": t, "character": f.character_id,
                 "look_seq": f.look_seq, "focus": focus,
                 "source": short_name(types.Source, f.source, "SOURCE_"),
                 "look": short_name(types.LookClass, f.look, "LOOK_CLASS_"),
                 "phase": short_name(types.Phase, f.phase, "PHASE_"),
                 "eyes": {"left": angles(f.left_eye), "right": angles(f.right_eye)}}
        if f.has_lids:  # R20: as the simulator, no key for a character without lids
            frame["lids"] = {"left": f.left_lid_closure, "right": f.right_lid_closure}
        head = angles(f.head)
        if f.head.HasField("roll_deg"):  # R36: a tracked head's roll, as the simulator
            head["roll_deg"] = f.head.roll_deg
        frame["head"] = head
        if f.HasField("eyes_tracked"):  # R38: where an eye-tracked character's eyes come from
            frame["eye_source"] = "tracked" if f.eyes_tracked else "model"
        frame.update({"shoulders": {"yaw_deg": f.shoulder_yaw_deg},
                      "gaze_dir": xyz(f.gaze_dir), "fixation": xyz(f.fixation_m),
                      "collision": [{"object": c.object_id, "ttc_s": c.ttc_s}
                                    for c in f.collisions]})
        # R28: as the simulator, only when there is something to say.
        if f.looking_at:
            frame["looking_at"] = f.looking_at
        if f.eye_contact:
            frame["eye_contact"] = f.eye_contact
        if f.looked_at_by:
            frame["looked_at_by"] = list(f.looked_at_by)
        yield frame


def record(client, calls, out, admin_token):
    """Sends the calls in order; returns (ticks, records) written."""
    ticks, lines = 0, 0
    world = None
    client.token = admin_token
    try:
        for rpc, request in calls:
            reply = client.call(rpc, request, timeout=120.0)
            if rpc == "CreateWorld":
                world, tick_hz = request.world_id, reply.world.tick_hz
                client.token = reply.access_token
            elif rpc == "Step":
                for t in reply.ticks:
                    for r in tick_records(t, tick_hz):
                        out.write(json.dumps(r, separators=(",", ":")) + "\n")
                        lines += 1
                ticks += request.ticks
        return ticks, lines
    finally:
        if world is not None:
            client.call("DeleteWorld", pb.DeleteWorldRequest(world_id=world))


def main():
    parser = argparse.ArgumentParser(description="record a STEPPED run of a scene to JSON lines")
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--scene", required=True, help="a gazecast-sim scene file")
    parser.add_argument("--out", default="-", help="output file ('-': standard output)")
    parser.add_argument("--duration-s", type=float, help="default: the scene's duration_s")
    parser.add_argument("--world", default="recording", help="id of the world to create")
    parser.add_argument("--admin-token", default="", help="the server's admin token, if any")
    parser.add_argument("--scene-calls", help="the gazecast-scene-calls binary "
                        "(default: on PATH, else build/server/app/)")
    args = parser.parse_args()
    out = sys.stdout if args.out == "-" else open(args.out, "w")
    try:
        calls = scene_calls(scene_calls_tool(args.scene_calls), args.scene, args.world,
                            args.duration_s)
        ticks, lines = record(Client(args.server, world=args.world), calls, out, args.admin_token)
    except grpc.RpcError as error:
        sys.exit(f"record_stepped: {describe_error(error)}")
    except (ValueError, OSError, json_format.ParseError) as error:
        sys.exit(f"record_stepped: {error}")
    finally:
        if out is not sys.stdout:
            out.close()
    print(f"record_stepped: {ticks} ticks, {lines} records", file=sys.stderr)


if __name__ == "__main__":
    main()
