#!/usr/bin/python3
"""The router topology: every call for one world lands on one replica, worlds spread over
the replicas, and a client whose replica dies gets a clear UNAVAILABLE, then succeeds once
it creates its world again. Run by router.sh, which starts nginx and the replicas."""
import argparse
import collections
import os
import signal
import subprocess
import time

from routing import RoutedClient, check, describe_error, pb, same_world, where_worlds_live
import grpc

WORLDS = [f"room-{n}" for n in range(12)]
ADMIN = "admin"


def routed_calls(path):
    """world id -> the set of replicas nginx sent its calls to."""
    served = collections.defaultdict(set)
    with open(path) as log:
        for line in log:
            world, upstream, _status, _uri = line.split(" ", 3)
            if world != "-":
                served[world].add(upstream)
    return served


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--router", required=True)
    parser.add_argument("--replicas", required=True)
    parser.add_argument("--pids", required=True)
    parser.add_argument("--access-log", required=True)
    parser.add_argument("--server-bin", required=True)
    parser.add_argument("--checkpoint-dirs", required=True)
    args = parser.parse_args()
    replicas = args.replicas.split(",")
    pids = dict(zip(replicas, map(int, args.pids.split(","))))
    checkpoint_dirs = dict(zip(replicas, args.checkpoint_dirs.split(",")))

    client = RoutedClient(args.router, ADMIN)
    for world in WORLDS:
        client.create(world)
        client.use(world)

    placed = where_worlds_live(replicas, ADMIN)
    check(all(len(placed[w]) == 1 for w in WORLDS), "each world exists on exactly one replica")
    spread = collections.Counter(placed[w][0] for w in WORLDS)
    check(len(spread) >= 2, f"worlds spread across replicas: {dict(spread)}")
    time.sleep(0.2)  # nginx writes its access log line as each call ends
    served = routed_calls(args.access_log)
    for world in WORLDS:
        check(served[world] == {placed[world][0]},
              f"every call for {world} went to {placed[world][0]} ({len(served[world])} replica)")

    # Kill the replica of room-0: its client sees UNAVAILABLE, with what to do.
    victim = placed[WORLDS[0]][0]
    os.kill(pids[victim], signal.SIGKILL)
    time.sleep(0.3)
    try:
        client.call("GetWorld", WORLDS[0], pb.GetWorldRequest(world_id=WORLDS[0]))
        check(False, "a call to a dead replica failed")
    except grpc.RpcError as error:
        check(error.code() == grpc.StatusCode.UNAVAILABLE,
              f"a call to the dead replica is UNAVAILABLE: {describe_error(error)}")
        check("create the world again" in error.details(), "the message says what to do")
    # Worlds on the other replicas are untouched.
    others = [w for w in WORLDS if placed[w][0] != victim]
    for world in others:
        client.call("GetWorld", world, pb.GetWorldRequest(world_id=world))
    check(bool(others), f"{len(others)} worlds on the live replicas still answer")
    # The client creates its world again: it lands on a live replica and works.
    client.create(WORLDS[0])
    got = client.use(WORLDS[0])
    check(got.world.world_id == WORLDS[0], "after re-creating its world the client succeeds")
    live = [r for r in replicas if r != victim]
    now = where_worlds_live(live, ADMIN)
    check(len(now[WORLDS[0]]) == 1, f"{WORLDS[0]} now lives on {now[WORLDS[0]][0]}")
    rolling_restart(client, live, pids, checkpoint_dirs, args.server_bin)
    print("router: all passed")


def rolling_restart(client, live, pids, checkpoint_dirs, server_bin):
    """SIGTERM a live replica holding worlds, start it again on its checkpoint directory and
    address: every world it held answers again through the router, with its state."""
    placed = where_worlds_live(live, ADMIN)
    held = collections.defaultdict(list)
    for world, (address,) in placed.items():
        held[address].append(world)
    replica = max(held, key=lambda a: len(held[a]))
    before = {w: client.call("GetWorld", w, pb.GetWorldRequest(world_id=w, include_state=True))
              for w in held[replica]}
    os.kill(pids[replica], signal.SIGTERM)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:  # the replica exits once its worlds are checkpointed
        try:
            os.kill(pids[replica], 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    restarted = subprocess.Popen(
        [server_bin, "--listen", replica, "--no-world", "--admin-token", "admin",
         "--checkpoint-dir", checkpoint_dirs[replica]],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        for line in restarted.stdout:
            if '"event":"listening"' in line:
                break
        for world, old in before.items():
            now = client.call("GetWorld", world, pb.GetWorldRequest(world_id=world, include_state=True))
            check(same_world(now, old),
                  f"{world} answers after the rolling restart of {replica}, "
                  f"at tick {now.world.next_tick} with its characters and objects")
        check(len(before) >= 1, f"{len(before)} worlds came back on {replica}")
    finally:
        restarted.send_signal(signal.SIGTERM)
        restarted.wait(timeout=30)


if __name__ == "__main__":
    main()
