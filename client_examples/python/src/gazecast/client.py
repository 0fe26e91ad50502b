"""The channel and token helper: a stub whose calls carry a world's token and routing key,
and readable names for the streamed enums and for failures."""
import grpc

from gazecast.v1 import service_pb2_grpc


class Client:
    """A stub whose calls carry one world's token (`authorization: Bearer TOKEN`) and its
    id as the routing key (`x-gazecast-world`) that a router in front of several replicas
    hashes on (docker/router)."""

    def __init__(self, address, token="", world="", channel=None):
        """`channel`: one of your own (TLS credentials, options); default an insecure
        channel to `address`."""
        self.channel = channel if channel is not None else grpc.insecure_channel(address)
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

    def close(self):
        self.channel.close()


def short_name(enum_type, value, prefix):
    """SOURCE_UNDIRECTED -> undirected."""
    return enum_type.Name(value)[len(prefix):].lower()


def describe_error(error):
    """'NOT_FOUND: world 'x' not found' from a grpc.RpcError."""
    return f"{error.code().name}: {error.details()}"
