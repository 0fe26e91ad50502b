"""What the Python examples share: the generated stubs, a channel, the token metadata.

The stubs are generated at build time into build/client_examples/python/gen (set
GAZECAST_PYTHON_STUBS to use another place). Run with Debian's /usr/bin/python3, which has
python3-grpcio and python3-protobuf.
"""
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
_STUBS = os.environ.get(
    "GAZECAST_PYTHON_STUBS",
    os.path.join(_HERE, "..", "..", "build", "client_examples", "python", "gen"))
if not os.path.isdir(os.path.join(_STUBS, "gazecast", "v1")):
    sys.exit(f"gazecast Python stubs not found in {_STUBS}: build first (cmake --preset release && cmake --build --preset release)"
             " or set GAZECAST_PYTHON_STUBS")
sys.path.insert(0, _STUBS)

import grpc  # noqa: E402
from gazecast.v1 import service_pb2 as pb  # noqa: E402,F401
from gazecast.v1 import service_pb2_grpc  # noqa: E402
from gazecast.v1 import types_pb2 as types  # noqa: E402,F401


class Client:
    """A stub whose calls carry one world's token (`authorization: Bearer TOKEN`) and its
    id as the routing key (`x-gazecast-world`) that a router hashes on."""

    def __init__(self, address, token="", world=""):
        self.channel = grpc.insecure_channel(address)
        self.stub = service_pb2_grpc.GazecastStub(self.channel)
        self.token = token
        self.world = world

    def metadata(self):
        base = (("authorization", "Bearer " + self.token),) if self.token else ()
        if self.world:
            base += (("x-gazecast-world", self.world),)
        return base

    def call(self, name, request, timeout=10.0):
        """Calls the unary RPC `name`; a failure raises grpc.RpcError with its status."""
        return getattr(self.stub, name)(request, metadata=self.metadata(), timeout=timeout)

    def watch(self, request):
        """The server stream of WatchResponse messages; cancel() it to stop."""
        return self.stub.Watch(request, metadata=self.metadata())


def short_name(enum_type, value, prefix):
    """SOURCE_UNDIRECTED -> undirected."""
    return enum_type.Name(value)[len(prefix):].lower()


def describe_error(error):
    """'NOT_FOUND: world 'x' not found' from a grpc.RpcError."""
    return f"{error.code().name}: {error.details()}"
