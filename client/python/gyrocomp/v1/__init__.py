"""The generated API messages and stubs of package gyrocomp.v1.

The build writes spec_pb2, result_pb2, service_pb2 and service_pb2_grpc next
to this file (protoc with the gRPC Python plugin, from proto/gyrocomp/v1).
"""
