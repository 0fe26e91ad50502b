"""gazecast for Python, the spec's Python client library ("Client libraries"): the service's
stubs (gazecast.v1), a channel that carries a world's token and routing key (Client), the
compact-frame decoder (CompactDecoder) and R35's frame player (FramePlayer).

Install it with `pip install --no-build-isolation ./client_examples/python` (README.md
there); its stubs are generated when it is built.
"""
import importlib.util

if importlib.util.find_spec("gazecast.v1.service_pb2") is None:  # the source tree, not built
    raise ImportError("gazecast's stubs (gazecast.v1) are generated when the package is "
                      "built: pip install --no-build-isolation ./client_examples/python "
                      "(client_examples/python/README.md)")

from gazecast.v1 import service_pb2, service_pb2_grpc, types_pb2  # noqa: E402

from gazecast.client import Client, describe_error, short_name  # noqa: E402
from gazecast.compact import CompactDecoder  # noqa: E402
from gazecast.frame_player import FramePlayer  # noqa: E402

__version__ = "0.1.0"
__all__ = ["Client", "CompactDecoder", "FramePlayer", "describe_error", "short_name",
           "service_pb2", "service_pb2_grpc", "types_pb2"]
