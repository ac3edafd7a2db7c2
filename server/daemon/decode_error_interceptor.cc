#include "daemon/decode_error_interceptor.h"

#include <google/protobuf/descriptor.h>

#include <string>

#include "gyrocomp/v1/service.pb.h"

namespace gyrocomp::server::daemon {

namespace {

// "/gyrocomp.v1.CompactionService/GetJob" -> its request type, for the
// methods the service has; nullptr for anything else (an unknown method's
// UNIMPLEMENTED is the truth).
const google::protobuf::Descriptor* RequestTypeOf(const char* path) {
  if (path == nullptr) return nullptr;
  const google::protobuf::ServiceDescriptor* service =
      v1::GetJobRequest::descriptor()->file()->FindServiceByName("CompactionService");
  const std::string prefix = "/" + service->full_name() + "/";
  const std::string method(path);
  if (method.rfind(prefix, 0) != 0) return nullptr;
  const google::protobuf::MethodDescriptor* found =
      service->FindMethodByName(method.substr(prefix.size()));
  return found ? found->input_type() : nullptr;
}

class DecodeErrorInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit DecodeErrorInterceptor(const google::protobuf::Descriptor* request_type)
      : request_type_(request_type) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (request_type_ != nullptr &&
        methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      if (status.error_code() == grpc::StatusCode::UNIMPLEMENTED &&
          status.error_message().empty()) {
        methods->ModifySendStatus(
            grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                         "the request could not be decoded as a " + request_type_->full_name() +
                             " message (bytes that are not that protobuf message)"));
      }
    }
    methods->Proceed();
  }

 private:
  const google::protobuf::Descriptor* request_type_;
};

}  // namespace

grpc::experimental::Interceptor* DecodeErrorInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  const google::protobuf::Descriptor* request_type = RequestTypeOf(info->method());
  // No interceptor at all for other services' calls.
  return request_type ? new DecodeErrorInterceptor(request_type) : nullptr;
}

}  // namespace gyrocomp::server::daemon
