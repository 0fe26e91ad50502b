#!/usr/bin/python3
"""record_stepped: run a scene through gazecast-server in a STEPPED world and record every
tick to a JSON-lines file, for offline use (analysis, animation baking, regression tests).

  record_stepped.py --server 127.0.0.1:50051 --scene scenes/monitor.json --out run.jsonl
                    [--duration-s S] [--world ID] [--admin-token T]

The scene is a gazecast-sim scene file (scenes/README.md). Its objects, characters and the
script steps immediate, monitor, purge, set_object and remove_object are sent as the
service's calls at the ticks the simulator applies them; set_body and set_controllers are
refused (the service takes whole poses and controller lists). The output has the
simulator's line format (frames, events, awareness changes per tick, in that order), so the
same scene gives the same records as `gazecast-sim SCENE`, without its closing CANCELLED
events. The world is deleted at the end.
"""
import argparse
import json
import math
import sys

import grpc

from gazecast_client import Client, describe_error, pb, short_name, types

CHUNK_TICKS = 600  # ticks per Step call when no script step falls in between
EPSILON_S = 1e-9   # the simulator's tolerance on at_s


def vec(v):
    return types.Vec3(x=v[0], y=v[1], z=v[2])


def shape(spec):
    if "box" in spec:
        return types.Shape(box=types.Box(half_extents_m=vec(spec["box"]["half_extents"])))
    return types.Shape(sphere=types.Sphere(radius_m=spec["sphere"]["radius"]))


def object_state(o):
    return types.ObjectState(
        id=o["id"], position_m=vec(o["position"]), velocity_m_s=vec(o.get("velocity", [0, 0, 0])),
        shape=shape(o.get("shape", {"sphere": {"radius": 0.1}})), occluder=o.get("occluder", False),
        interest=o.get("interest", 0.0), tags=o.get("tags", {}))


def controllers(specs):
    out = []
    for spec in specs:
        (kind, body), = spec.items()
        body = dict(body)
        c = types.ControllerSpec(kind=types.ControllerKind.Value("CONTROLLER_KIND_" + kind.upper()))
        if kind == "tag":
            c.tag_name = body.pop("name")
        c.overrides.CopyFrom(types.Profile(**body))
        out.append(c)
    return out


def target(t):
    if "object" in t:
        return types.Target(object_id=t["object"])
    if "location" in t:
        return types.Target(location_m=vec(t["location"]))
    return types.Target(local_direction=vec(t["local"]))


def request_fields(world, character, r):
    fields = dict(world_id=world, character_id=character, request_id=r["id"],
                  requester=r.get("requester", "scene"), target=target(r["target"]),
                  glance=types.Glance.Value("GLANCE_" + r.get("glance", "DONT_CARE")),
                  keep_head_still=r.get("keep_head_still", False))
    if "min_distance_m" in r:
        fields["min_distance_m"] = r["min_distance_m"]
    return fields


def apply_step(client, world, step):
    """Sends one script step as the service call that does the same."""
    character = step.get("character")
    if "immediate" in step:
        client.call("Immediate", pb.ImmediateRequest(
            **request_fields(world, character, step["immediate"])))
    elif "monitor" in step:
        m = step["monitor"]
        fields = request_fields(world, character, m)
        fields["interval_s"] = m.get("interval_s", 2.0)
        if "max_times" in m:
            fields["max_times"] = m["max_times"]
        client.call("Monitor", pb.MonitorRequest(**fields))
    elif "purge" in step:
        p = step["purge"]
        by = ({"request_id": p["request"]} if "request" in p else
              {"requester": p["requester"]} if "requester" in p else
              {"target": target(p["target"])})
        client.call("Purge", pb.PurgeRequest(world_id=world, character_id=character,
                                             purger=p.get("by", ""), **by))
    elif "set_object" in step:
        client.call("PushSnapshot", pb.PushSnapshotRequest(
            world_id=world, kind=pb.SNAPSHOT_KIND_DELTA, objects=[object_state(step["set_object"])]))
    elif "remove_object" in step:
        client.call("PushSnapshot", pb.PushSnapshotRequest(
            world_id=world, kind=pb.SNAPSHOT_KIND_DELTA, removed_object_ids=[step["remove_object"]]))
    else:
        raise ValueError(f"script step at {step['at_s']} s: only immediate, monitor, purge, "
                         "set_object and remove_object can be recorded through the service")


def angles(a):
    return {"yaw_deg": a.yaw_deg, "pitch_deg": a.pitch_deg}


def xyz(v):
    return [v.x, v.y, v.z]


def tick_records(tick, tick_hz):
    """The simulator's records of one tick: events, awareness changes, then frames."""
    t = tick.tick / tick_hz
    for e in tick.events:
        record = {"type": "event", "tick": e.tick, "t": e.tick / tick_hz,
                  "character": e.character_id, "request": e.request_id,
                  "requester": e.requester, "event": types.EventKind.Name(e.event)[11:]}
        if e.reason:
            record["reason"] = types.Reason.Name(e.reason)[7:]
        if e.event == types.EVENT_KIND_LOCK_BUSY:
            record["holder"] = e.holder_request_id
        yield record
    for a in tick.awareness:
        yield {"type": "aware", "tick": a.tick, "t": a.tick / tick_hz, "character": a.character_id,
               "object": a.object_id, "aware": a.aware}
    for f in tick.frames:
        focus = {"kind": short_name(types.FocusKind, f.focus.kind, "FOCUS_KIND_")}
        if f.focus.kind == types.FOCUS_KIND_OBJECT:
            focus["object"] = f.focus.object_id
        if f.focus.kind != types.FOCUS_KIND_NONE:
            focus["point"] = xyz(f.focus.point_m)
        yield {"type": "frame", "tick": tick.tick, "t": t, "character": f.character_id,
               "look_seq": f.look_seq, "focus": focus,
               "source": short_name(types.Source, f.source, "SOURCE_"),
               "look": short_name(types.LookClass, f.look, "LOOK_CLASS_"),
               "phase": short_name(types.Phase, f.phase, "PHASE_"),
               "eyes": {"left": angles(f.left_eye), "right": angles(f.right_eye)},
               "head": angles(f.head), "shoulders": {"yaw_deg": f.shoulder_yaw_deg},
               "gaze_dir": xyz(f.gaze_dir), "fixation": xyz(f.fixation_m),
               "collision": [{"object": c.object_id, "ttc_s": c.ttc_s} for c in f.collisions]}


def record(client, scene, world, duration_s, out, admin_token):
    tick_hz = scene.get("tick_hz", 60.0)
    client.token = admin_token
    created = client.call("CreateWorld", pb.CreateWorldRequest(
        world_id=world, seed=scene.get("seed", 1), tick_hz=tick_hz, clock=pb.CLOCK_MODE_STEPPED))
    client.token = created.access_token
    try:
        client.call("PushSnapshot", pb.PushSnapshotRequest(
            world_id=world, kind=pb.SNAPSHOT_KIND_FULL,
            objects=[object_state(o) for o in scene.get("objects", [])]))
        for c in scene.get("characters", []):
            add = pb.AddCharacterRequest(
                world_id=world, character_id=c["id"], preset=c.get("preset", "default"),
                profile=types.Profile(**c.get("profile", {})),
                body=types.BodyPose(position_m=vec(c["position"]),
                                    heading_deg=c.get("heading_deg", 0.0),
                                    velocity_m_s=vec(c.get("velocity", [0, 0, 0])),
                                    eye_height_m=c.get("eye_height_m", 1.65),
                                    ipd_m=c.get("ipd_m", 0.064)),
                aware_of=c.get("aware_of", []))
            if "controllers" in c:
                add.controllers.controllers.extend(controllers(c["controllers"]))
            client.call("AddCharacter", add)
        # Script steps in at_s order (ties in file order), each before its first tick.
        script = sorted(scene.get("script", []), key=lambda s: s["at_s"])
        at_tick = [max(0, math.ceil(s["at_s"] * tick_hz - EPSILON_S * tick_hz)) for s in script]
        total = math.floor(duration_s * tick_hz + EPSILON_S) + 1  # ticks 0..duration, as the simulator
        tick, next_step, lines = 0, 0, 0
        while tick < total:
            while next_step < len(script) and at_tick[next_step] <= tick:
                apply_step(client, world, script[next_step])
                next_step += 1
            until = min(total, tick + CHUNK_TICKS,
                        at_tick[next_step] if next_step < len(script) else total)
            stepped = client.call("Step", pb.StepRequest(world_id=world, ticks=until - tick,
                                                         return_frames=True), timeout=120.0)
            for t in stepped.ticks:
                for r in tick_records(t, tick_hz):
                    out.write(json.dumps(r, separators=(",", ":")) + "\n")
                    lines += 1
            tick = until
        return tick, lines
    finally:
        client.call("DeleteWorld", pb.DeleteWorldRequest(world_id=world))


def main():
    parser = argparse.ArgumentParser(description="record a STEPPED run of a scene to JSON lines")
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--scene", required=True, help="a gazecast-sim scene file")
    parser.add_argument("--out", default="-", help="output file ('-': standard output)")
    parser.add_argument("--duration-s", type=float, help="default: the scene's duration_s")
    parser.add_argument("--world", default="recording", help="id of the world to create")
    parser.add_argument("--admin-token", default="", help="the server's admin token, if any")
    args = parser.parse_args()
    with open(args.scene) as f:
        scene = json.load(f)
    duration_s = args.duration_s or scene.get("duration_s", 30.0)
    out = sys.stdout if args.out == "-" else open(args.out, "w")
    try:
        ticks, lines = record(Client(args.server, world=args.world), scene, args.world, duration_s, out,
                              args.admin_token)
    except grpc.RpcError as error:
        sys.exit(f"record_stepped: {describe_error(error)}")
    except (ValueError, KeyError, TypeError) as error:
        sys.exit(f"record_stepped: {args.scene}: {error}")
    finally:
        if out is not sys.stdout:
            out.close()
    print(f"record_stepped: {ticks} ticks, {lines} records", file=sys.stderr)


if __name__ == "__main__":
    main()
