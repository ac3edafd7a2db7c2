#include "daemon/worker_service.h"

#include <string>
#include <utility>
#include <vector>

#include "daemon/service_error.h"
#include "daemon/unary_call.h"

namespace gyrocomp::server::daemon {

grpc::ServerUnaryReactor* WorkerServiceImpl::LeaseJob(grpc::CallbackServerContext* context,
                                                      const v1::LeaseJobRequest* request,
                                                      v1::LeaseJobResponse* response) {
  return Unary(context, [&] {
    if (request->worker().worker_id().empty()) {
      throw InvalidArgumentError({{"worker.worker_id", "\"\"", "a non-empty id"}});
    }
    *response = jobs_.Lease(request->worker(), request->granted_lease_id());
  });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::Heartbeat(grpc::CallbackServerContext* context,
                                                       const v1::HeartbeatRequest* request,
                                                       v1::LeaseStatus* response) {
  return Unary(context, [&] { *response = jobs_.Heartbeat(request->lease()); });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::ReportSamples(grpc::CallbackServerContext* context,
                                                           const v1::ReportSamplesRequest* request,
                                                           v1::LeaseStatus* response) {
  return Unary(context, [&] {
    const std::vector<std::string> samples(request->samples().begin(), request->samples().end());
    *response = jobs_.Samples(request->lease(), request->first_index(), samples);
  });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::ReportStage(grpc::CallbackServerContext* context,
                                                         const v1::ReportStageRequest* request,
                                                         v1::LeaseStatus* response) {
  return Unary(context, [&] { *response = jobs_.Stage(request->lease(), request->stage()); });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::ReportCheckpoint(
    grpc::CallbackServerContext* context, const v1::ReportCheckpointRequest* request,
    v1::LeaseStatus* response) {
  return Unary(context, [&] {
    *response = jobs_.Checkpoint(request->lease(), request->state(), request->samples_count());
  });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::ReportSnapshot(
    grpc::CallbackServerContext* context, const v1::ReportSnapshotRequest* request,
    v1::LeaseStatus* response) {
  return Unary(context, [&] { *response = jobs_.Snapshot(request->lease(), request->snapshot()); });
}

grpc::ServerUnaryReactor* WorkerServiceImpl::FinishJob(grpc::CallbackServerContext* context,
                                                       const v1::FinishJobRequest* request,
                                                       google::protobuf::Empty* /*response*/) {
  return Unary(context, [&] { jobs_.Finish(*request); });
}

}  // namespace gyrocomp::server::daemon
