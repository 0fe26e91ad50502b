"""What the router tests share: calls through a router with the world id as routing
metadata, and where each world lives, asked of each replica directly. Used by
tests/clients/router_test.py (loopback) and tests/containers/rig_test.py (containers), with
the gazecast package installed (tests/clients/python_env.sh)."""
import collections
import sys

import grpc
from gazecast import describe_error, service_pb2_grpc  # noqa: F401
from gazecast.v1 import service_pb2 as pb, types_pb2 as types  # noqa: F401


def check(condition, message):
    if not condition:
        sys.exit(f"FAILED: {message}")
    print(f"ok: {message}", flush=True)


class RoutedClient:
    """Calls through the router, each with the world id as routing metadata."""

    def __init__(self, router, admin_token):
        self.stub = service_pb2_grpc.GazecastStub(grpc.insecure_channel(router))
        self.admin_token = admin_token
        self.tokens = {}

    def call(self, name, world, request, token=None, timeout=10):
        metadata = [("x-gazecast-world", world)]
        token = token if token is not None else self.tokens.get(world)
        if token:
            metadata.append(("authorization", "Bearer " + token))
        return getattr(self.stub, name)(request, metadata=metadata, timeout=timeout)

    def create(self, world):
        reply = self.call("CreateWorld", world, pb.CreateWorldRequest(
            world_id=world, seed=3, clock=pb.CLOCK_MODE_STEPPED), token=self.admin_token)
        self.tokens[world] = reply.access_token

    def use(self, world):
        """A few calls of every kind a client makes on its world."""
        self.call("PushSnapshot", world, pb.PushSnapshotRequest(world_id=world, objects=[
            types.ObjectState(id="lamp", position_m=types.Vec3(x=1, y=1.6, z=4),
                              shape=types.Shape(sphere=types.Sphere(radius_m=0.2)), interest=0.8)]))
        self.call("AddCharacter", world, pb.AddCharacterRequest(world_id=world, character_id="ann"))
        self.call("Step", world, pb.StepRequest(world_id=world, ticks=5))
        outcome = self.call("Immediate", world, pb.ImmediateRequest(
            world_id=world, character_id="ann", request_id="look", requester="test",
            target=types.Target(object_id="lamp"))).outcome
        check(outcome.outcome == pb.OUTCOME_ACCEPTED, f"{world}: Immediate accepted through the router")
        self.call("Step", world, pb.StepRequest(world_id=world, ticks=5, return_frames=True))
        return self.call("GetWorld", world, pb.GetWorldRequest(world_id=world))


def where_worlds_live(replicas, admin_token):
    """world id -> the replicas that have it, asked of each replica directly."""
    found = collections.defaultdict(list)
    for address in replicas:
        stub = service_pb2_grpc.GazecastStub(grpc.insecure_channel(address))
        listed = stub.ListWorlds(pb.ListWorldsRequest(),
                                 metadata=[("authorization", "Bearer " + admin_token)], timeout=10)
        for w in listed.worlds:
            found[w.world_id].append(address)
    return found


def same_world(now, old):
    """Whether two GetWorld replies show the same world: tick, characters and objects."""
    return (now.world.next_tick == old.world.next_tick
            and [c.character_id for c in now.characters] == [c.character_id for c in old.characters]
            and [o.id for o in now.objects] == [o.id for o in old.objects])
