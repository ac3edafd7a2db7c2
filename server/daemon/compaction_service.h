// CompactionServiceImpl: the gRPC face of the daemon, kept thin (the
// TensorFlow Serving habit). Each unary handler is a few lines over the
// store, with every error translated once, in service_error.h; WatchJob
// hands the call to a WatchReactor. Handlers run on gRPC's callback threads
// and call the store directly: its calls are short transactions.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <string>

#include "daemon/event_hub.h"
#include "daemon/job_runner.h"
#include "daemon/remote_jobs.h"
#include "daemon/spec_check.h"
#include "gyrocomp/v1/service.grpc.pb.h"
#include "store/job_store.h"

namespace gyrocomp::server::daemon {

struct ServiceLimits {
  SpecLimits spec;
  int max_queue = 1000;  // QUEUED jobs; a submit beyond it is RESOURCE_EXHAUSTED
};

// What GetServerInfo reports beyond the limits; fixed when the server starts.
struct ServerFacts {
  std::string version;
  int workers = 1;
  int max_request_bytes = 0;
  std::chrono::system_clock::time_point start_time;
};

class CompactionServiceImpl final : public v1::CompactionService::CallbackService {
 public:
  CompactionServiceImpl(store::JobStore& store, EventHub& hub, JobRunner& runner,
                        ServiceLimits limits, ServerFacts facts = {}, RemoteJobs* remote = nullptr);

  grpc::ServerUnaryReactor* SubmitJob(grpc::CallbackServerContext* context,
                                      const v1::SubmitJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* context,
                                   const v1::GetJobRequest* request, v1::Job* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* context,
                                     const v1::ListJobsRequest* request,
                                     v1::ListJobsResponse* response) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* context,
                                      const v1::CancelJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* DeleteJob(grpc::CallbackServerContext* context,
                                      const v1::DeleteJobRequest* request,
                                      google::protobuf::Empty* response) override;
  grpc::ServerWriteReactor<v1::JobEvent>* WatchJob(grpc::CallbackServerContext* context,
                                                   const v1::WatchJobRequest* request) override;
  grpc::ServerUnaryReactor* GetResult(grpc::CallbackServerContext* context,
                                      const v1::GetResultRequest* request,
                                      v1::JobResult* response) override;
  grpc::ServerUnaryReactor* ListSnapshots(grpc::CallbackServerContext* context,
                                          const v1::ListSnapshotsRequest* request,
                                          v1::ListSnapshotsResponse* response) override;
  grpc::ServerUnaryReactor* GetSnapshot(grpc::CallbackServerContext* context,
                                        const v1::GetSnapshotRequest* request,
                                        v1::Snapshot* response) override;
  grpc::ServerUnaryReactor* SubmitSweep(grpc::CallbackServerContext* context,
                                        const v1::SubmitSweepRequest* request,
                                        v1::Sweep* response) override;
  grpc::ServerUnaryReactor* GetSweep(grpc::CallbackServerContext* context,
                                     const v1::GetSweepRequest* request,
                                     v1::Sweep* response) override;
  grpc::ServerUnaryReactor* ListSweeps(grpc::CallbackServerContext* context,
                                       const v1::ListSweepsRequest* request,
                                       v1::ListSweepsResponse* response) override;
  grpc::ServerUnaryReactor* CancelSweep(grpc::CallbackServerContext* context,
                                        const v1::CancelSweepRequest* request,
                                        v1::Sweep* response) override;
  grpc::ServerUnaryReactor* GetServerInfo(grpc::CallbackServerContext* context,
                                          const v1::GetServerInfoRequest* request,
                                          v1::ServerInfo* response) override;

 private:
  // JobToProto with the placement (where it runs, what it waits for).
  v1::Job Describe(const store::Job& job, v1::JobView view = v1::JOB_VIEW_FULL);
  // NOT_FOUND unless the job exists.
  store::Job LoadJob(const std::string& job_id);
  // RESOURCE_EXHAUSTED if `adding` more QUEUED jobs would exceed max_queue.
  void CheckQueueRoom(std::size_t adding);

  store::JobStore& store_;
  EventHub& hub_;
  JobRunner& runner_;
  ServiceLimits limits_;
  ServerFacts facts_;
  RemoteJobs* remote_;  // null: no placements to report
};

}  // namespace gyrocomp::server::daemon
