// WorkerServiceImpl: the gRPC face of RemoteJobs (proto/gyrocomp/v1/
// worker.proto), served on the worker port only. Thin, as the client-facing
// service: each handler is one call, its errors translated once.
#pragma once

#include <grpcpp/grpcpp.h>

#include "daemon/remote_jobs.h"
#include "gyrocomp/v1/worker.grpc.pb.h"

namespace gyrocomp::server::daemon {

class WorkerServiceImpl final : public v1::WorkerService::CallbackService {
 public:
  explicit WorkerServiceImpl(RemoteJobs& jobs) : jobs_(jobs) {}

  grpc::ServerUnaryReactor* LeaseJob(grpc::CallbackServerContext* context,
                                     const v1::LeaseJobRequest* request,
                                     v1::LeaseJobResponse* response) override;
  grpc::ServerUnaryReactor* Heartbeat(grpc::CallbackServerContext* context,
                                      const v1::HeartbeatRequest* request,
                                      v1::LeaseStatus* response) override;
  grpc::ServerUnaryReactor* ReportSamples(grpc::CallbackServerContext* context,
                                          const v1::ReportSamplesRequest* request,
                                          v1::LeaseStatus* response) override;
  grpc::ServerUnaryReactor* ReportStage(grpc::CallbackServerContext* context,
                                        const v1::ReportStageRequest* request,
                                        v1::LeaseStatus* response) override;
  grpc::ServerUnaryReactor* ReportCheckpoint(grpc::CallbackServerContext* context,
                                             const v1::ReportCheckpointRequest* request,
                                             v1::LeaseStatus* response) override;
  grpc::ServerUnaryReactor* ReportSnapshot(grpc::CallbackServerContext* context,
                                           const v1::ReportSnapshotRequest* request,
                                           v1::LeaseStatus* response) override;
  grpc::ServerUnaryReactor* FinishJob(grpc::CallbackServerContext* context,
                                      const v1::FinishJobRequest* request,
                                      google::protobuf::Empty* response) override;

 private:
  RemoteJobs& jobs_;
};

}  // namespace gyrocomp::server::daemon
