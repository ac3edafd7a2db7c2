// Finishes a unary callback call with the status of `handler` (OK or the
// translation of what it threw, service_error.h): the one place a unary
// handler's errors become a Status, for every service the daemon serves.
#pragma once

#include <grpcpp/grpcpp.h>

#include <utility>

#include "daemon/service_error.h"

namespace gyrocomp::server::daemon {

template <typename Handler>
grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* context, Handler&& handler) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(RunAndTranslate(std::forward<Handler>(handler)));
  return reactor;
}

}  // namespace gyrocomp::server::daemon
