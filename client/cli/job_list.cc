#include "job_list.h"

#include <algorithm>

#include "command.h"

namespace gyrocomp::cli {

std::vector<v1::Job> ListJobs(const Connection& connection, v1::Job::State state,
                              const std::string& sweep_id, int limit) {
  constexpr int kPageSize = 200;
  std::vector<v1::Job> jobs;
  v1::ListJobsRequest request;
  request.set_state(state);
  request.set_sweep_id(sweep_id);
  for (;;) {
    const int wanted = limit > 0 ? limit - static_cast<int>(jobs.size()) : kPageSize;
    request.set_page_size(std::min(wanted, kPageSize));
    v1::ListJobsResponse response;
    CallOrThrow(connection, "cannot list jobs", [&](grpc::ClientContext* context) {
      return connection.stub().ListJobs(context, request, &response);
    });
    for (const v1::Job& job : response.jobs()) {
      if (limit > 0 && static_cast<int>(jobs.size()) >= limit) break;
      jobs.push_back(job);
    }
    if (response.next_page_token().empty()) break;
    if (limit > 0 && static_cast<int>(jobs.size()) >= limit) break;
    request.set_page_token(response.next_page_token());
  }
  return jobs;
}

}  // namespace gyrocomp::cli
