"""gazecast.v1: the service's protobuf and gRPC stubs (types_pb2, service_pb2,
service_pb2_grpc), generated from proto/gazecast/v1 when the package is built (setup.py)."""
