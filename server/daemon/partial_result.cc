#include "daemon/partial_result.h"

#include <cmath>

#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

namespace {

// Samples are taken at multiples of the interval, so the one "at" gyration k
// may carry n t = k less a rounding error.
constexpr double kGyrationTolerance = 1e-9;

void AddRow(const v1::CompactionSample& sample, int gyration, v1::GyratoryResult* out) {
  v1::GyrationRow* row = out->add_gyrations();
  row->set_gyration(gyration);
  row->set_t(sample.t());
  row->set_height(sample.height());
  row->set_solid_fraction(sample.solid_fraction());
  row->set_air_voids_percent(100.0 * (1.0 - sample.solid_fraction()));
}

}  // namespace

void RecordStage(store::JobStore& store, const std::string& job_id,
                 const core::StageReport& stage) {
  v1::JobResult partial;
  if (std::optional<store::Bytes> stored = store.GetResult(job_id)) {
    if (!partial.ParseFromString(*stored) || !IsPartial(partial)) partial.Clear();
  }
  google::protobuf::RepeatedPtrField<v1::StageReport>* stages =
      partial.mutable_gyratory()->mutable_stages();
  for (int i = 0; i < stages->size(); ++i) {
    if (stages->Get(i).name() == stage.name) {
      stages->DeleteSubrange(i, stages->size() - i);
      break;
    }
  }
  ToProto(stage, stages->Add());
  std::string bytes;
  partial.SerializeToString(&bytes);
  store.PutResult(job_id, bytes);
}

bool IsPartial(const v1::JobResult& result) {
  return result.has_gyratory() &&
         result.gyratory().status() == v1::GyratoryResult::STATUS_UNSPECIFIED;
}

void CompletePartial(store::JobStore& store, const store::Job& job, v1::GyratoryResult* partial) {
  partial->clear_samples();
  partial->clear_gyrations();
  if (job.samples_count == 0) return;
  int next_gyration = 0;
  for (const store::Bytes& bytes : store.ReadSamples(job.id, 0, job.samples_count)) {
    v1::CompactionSample* sample = partial->add_samples();
    sample->ParseFromString(bytes);
    while (sample->gyrations() + kGyrationTolerance >= next_gyration) {
      AddRow(*sample, next_gyration++, partial);
    }
  }
}

}  // namespace gyrocomp::server::daemon
