// gRPC answers a request it cannot decode into the method's message with
// UNIMPLEMENTED and an empty message, before any handler runs
// (server_callback_handlers.h: a failed Deserialize makes an
// "UnimplementedUnaryReactor"). That misleads a client into thinking the
// method is missing. This server interceptor rewrites that one answer, for
// the methods CompactionService has, into INVALID_ARGUMENT saying what
// could not be decoded. Our handlers never answer UNIMPLEMENTED themselves.
#pragma once

#include <grpcpp/support/server_interceptor.h>

namespace gyrocomp::server::daemon {

class DecodeErrorInterceptorFactory final
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;
};

}  // namespace gyrocomp::server::daemon
