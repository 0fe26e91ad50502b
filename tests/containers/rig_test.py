#!/usr/bin/python3
"""The rig of docker/compose.yaml, in containers: calls through the router reach the world's
replica, and a killed replica's worlds are UNAVAILABLE (the others still answer) until its
container is started again, when they come back from its checkpoint volume. Run by rig.sh,
which builds the images and brings the rig up."""
import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "clients"))
from routing import RoutedClient, check, describe_error, pb, same_world, where_worlds_live  # noqa: E402
import grpc  # noqa: E402

WORLDS = [f"rig-room-{n}" for n in range(8)]
CHECKPOINTS = "/var/lib/gazecast/checkpoints"  # the replicas' --checkpoint-dir, on their volume


def until(what, attempt, seconds):
    """Calls attempt() until it returns a true value or `seconds` pass, retrying it while
    it fails UNAVAILABLE (a replica or the router still starting); fails the test then."""
    deadline = time.monotonic() + seconds
    last = None
    while time.monotonic() < deadline:
        try:
            result = attempt()
            if result:
                return result
        except grpc.RpcError as error:
            if error.code() != grpc.StatusCode.UNAVAILABLE:
                raise
            last = describe_error(error)
        time.sleep(0.2)
    check(False, f"{what} within {seconds} s (last error: {last})")


def engine(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout.strip()


def checkpointed_since(engine_name, container, worlds, since):
    """Whether each world's checkpoint file in the container is newer than `since` (asked
    inside the container, so it works wherever the engine keeps its volumes)."""
    paths = [f"{CHECKPOINTS}/{w}.gzcw" for w in worlds]
    found = subprocess.run([engine_name, "exec", container, "stat", "-c", "%.9Y", *paths],
                           capture_output=True, text=True)
    times = found.stdout.split()
    return found.returncode == 0 and len(times) == len(worlds) and all(float(t) > since for t in times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--router", required=True)
    parser.add_argument("--admin-token", required=True)
    parser.add_argument("--engine", required=True, help="podman or docker")
    parser.add_argument("--replica", action="append", required=True,
                        help="ADDRESS=CONTAINER of a replica: its published address, its container")
    args = parser.parse_args()
    replicas = dict(spec.split("=") for spec in args.replica)

    client = RoutedClient(args.router, args.admin_token)
    # The replicas may still be starting: the first CreateWorld waits for them.
    until("the router reaches a replica", lambda: client.create(WORLDS[0]) or True, 60)
    for world in WORLDS[1:]:
        client.create(world)
    for world in WORLDS:
        client.use(world)

    placed = where_worlds_live(list(replicas), args.admin_token)
    check(all(len(placed[w]) == 1 for w in WORLDS), "each world exists on exactly one replica")
    victim = placed[WORLDS[0]][0]
    lost = [w for w in WORLDS if placed[w][0] == victim]
    kept = [w for w in WORLDS if placed[w][0] != victim]
    check(bool(kept), f"worlds spread across the replicas ({len(lost)} on {victim}, {len(kept)} elsewhere)")

    before = {w: client.call("GetWorld", w, pb.GetWorldRequest(world_id=w, include_state=True))
              for w in lost}
    # Each world's checkpoint on the victim's volume is written after its last change
    # (every second), so killing the container after this loses nothing.
    container = replicas[victim]
    changed = time.time()
    until(f"{container} checkpoints its worlds to its volume",
          lambda: checkpointed_since(args.engine, container, lost, changed), 30)

    engine(args.engine, "kill", container)
    for world in lost:
        try:
            client.call("GetWorld", world, pb.GetWorldRequest(world_id=world))
            check(False, f"{world}: a call to the killed replica failed")
        except grpc.RpcError as error:
            check(error.code() == grpc.StatusCode.UNAVAILABLE,
                  f"{world} on the killed {container} is UNAVAILABLE: {describe_error(error)}")
            check("comes back from its checkpoint" in error.details(), "the message says what to do")
    for world in kept:
        got = client.call("GetWorld", world, pb.GetWorldRequest(world_id=world))
        check(got.world.world_id == world, f"{world} on the live replica still answers")
    stepped = client.call("Step", kept[0], pb.StepRequest(world_id=kept[0], ticks=3))
    check(stepped.next_tick == 13, f"{kept[0]} on the live replica still steps (to tick {stepped.next_tick})")

    engine(args.engine, "start", container)
    for world in lost:
        now = until(f"{world} answers through the router once {container} is back",
                    lambda w=world: client.call("GetWorld", w, pb.GetWorldRequest(
                        world_id=w, include_state=True), timeout=5), 90)
        check(same_world(now, before[world]),
              f"{world} is back from the checkpoint volume at tick {now.world.next_tick} "
              f"with its characters and objects")
    print("rig: all passed")


if __name__ == "__main__":
    main()
