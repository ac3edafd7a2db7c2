// TLS and the bearer token against the real in-process daemon: a TLS client
// that trusts the (self-signed, made here with openssl) certificate gets
// answers, a plaintext client does not; with a token, every RPC (the
// service, WatchJob, the health service) without it or with a wrong one is
// UNAUTHENTICATED and has no effect, and with it succeeds.
#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <string>

#include "daemon/token_auth.h"
#include "daemon_fixture.h"

namespace gyrocomp::server::daemon::testing {
namespace {

using ::testing::HasSubstr;

constexpr const char* kToken = "correct-horse-battery-staple";

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class SecurityTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    options_.runner.workers = 0;  // jobs stay QUEUED: nothing runs, nothing races
    if (std::system("openssl version > /dev/null 2>&1") != 0) {
      GTEST_SKIP() << "openssl is not installed; cannot make a test certificate";
    }
    const std::string command =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
        "-subj /CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout '" +
        (dir_ / "key.pem").string() + "' -out '" + (dir_ / "cert.pem").string() + "' > '" +
        (dir_ / "openssl.log").string() + "' 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << ReadFile(dir_ / "openssl.log");
    options_.security.tls_cert_path = (dir_ / "cert.pem").string();
    options_.security.tls_key_path = (dir_ / "key.pem").string();
  }

  // A client that trusts the test certificate, for the daemon just started.
  void ConnectTls() {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadFile(dir_ / "cert.pem");
    channel_ = grpc::CreateChannel("localhost:" + std::to_string(daemon_->port()),
                                   grpc::SslCredentials(ssl));
    stub_ = v1::CompactionService::NewStub(channel_);
  }

  static void Authorize(grpc::ClientContext& context, const std::string& token) {
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  }

  grpc::Status GetJobWith(const std::string& token, const std::string& id, v1::Job* job) {
    v1::GetJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    Authorize(context, token);
    return stub_->GetJob(&context, request, job);
  }

  grpc::Status SubmitWith(const std::string& token, v1::Job* job) {
    v1::SubmitJobRequest request;
    *request.mutable_spec() = TinySpec();
    grpc::ClientContext context;
    Authorize(context, token);
    return stub_->SubmitJob(&context, request, job);
  }

  // grpc.health.v1.Health/Check by hand (see service_test.cc).
  grpc::Status HealthWith(const std::string& token) {
    grpc::GenericStub generic(channel_);
    grpc::ClientContext context;
    Authorize(context, token);
    const grpc::Slice empty(std::string{});
    grpc::ByteBuffer request(&empty, 1);
    grpc::ByteBuffer response;
    std::promise<grpc::Status> done;
    generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                      &response, [&](grpc::Status status) { done.set_value(status); });
    return done.get_future().get();
  }

  grpc::Status WatchWith(const std::string& token, const std::string& id) {
    v1::WatchJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    Authorize(context, token);
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    // A QUEUED job's watch stays open: one event is enough to know it was allowed.
    if (reader->Read(&event)) {
      context.TryCancel();
      while (reader->Read(&event)) {
      }
      reader->Finish();
      return grpc::Status::OK;
    }
    return reader->Finish();
  }
};

TEST_F(SecurityTest, ATlsClientTrustingTheCertificateGetsAnswers) {
  StartDaemon();
  ConnectTls();
  v1::Job submitted;
  ASSERT_TRUE(SubmitWith("", &submitted).ok());
  v1::Job job;
  const grpc::Status status = GetJobWith("", submitted.id(), &job);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(job.id(), submitted.id());
  EXPECT_TRUE(HealthWith("").ok());
}

TEST_F(SecurityTest, APlaintextClientCannotTalkToATlsServer) {
  StartDaemon();  // the fixture's channel is plaintext
  v1::Job job;
  const grpc::Status status = GetJobWith("", "any", &job);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
}

TEST_F(SecurityTest, WithATokenEveryCallNeedsItAndARefusedCallHasNoEffect) {
  options_.security.token = kToken;
  StartDaemon();
  ConnectTls();
  v1::Job job;
  for (const std::string& token : {std::string(), std::string("wrong-token"),
                                   std::string(kToken) + "x", std::string(kToken).substr(1)}) {
    SCOPED_TRACE("token \"" + token + "\"");
    grpc::Status status = SubmitWith(token, &job);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_THAT(status.error_message(), HasSubstr("token"));
    EXPECT_EQ(GetJobWith(token, "any", &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(HealthWith(token).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(WatchWith(token, "any").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    // Not a bearer token at all.
    v1::GetJobRequest request;
    grpc::ClientContext context;
    context.AddMetadata("authorization", std::string("Basic ") + kToken);
    const grpc::Status status = stub_->GetJob(&context, request, &job);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_THAT(status.error_message(), HasSubstr("Bearer"));
  }

  // The right token: everything works, and none of the refused submits made a job.
  v1::Job submitted;
  ASSERT_TRUE(SubmitWith(kToken, &submitted).ok());
  ASSERT_TRUE(GetJobWith(kToken, submitted.id(), &job).ok());
  EXPECT_TRUE(HealthWith(kToken).ok());
  EXPECT_TRUE(WatchWith(kToken, submitted.id()).ok());
  v1::ListJobsRequest request;
  v1::ListJobsResponse listed;
  grpc::ClientContext context;
  Authorize(context, kToken);
  ASSERT_TRUE(stub_->ListJobs(&context, request, &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 1);
}

TEST_F(SecurityTest, AStandardAccessTokenClientIsAccepted) {
  options_.security.token = kToken;
  StartDaemon();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = ReadFile(dir_ / "cert.pem");
  channel_ =
      grpc::CreateChannel("localhost:" + std::to_string(daemon_->port()),
                          grpc::CompositeChannelCredentials(grpc::SslCredentials(ssl),
                                                            grpc::AccessTokenCredentials(kToken)));
  stub_ = v1::CompactionService::NewStub(channel_);
  v1::Job job;
  EXPECT_EQ(GetJobWith("", "no-such-job", &job).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(SecurityTest, ATokenWithoutTlsOrACertificateWithoutAKeyIsRefusedAtStart) {
  DaemonOptions token_only = options_;
  token_only.security.tls_cert_path.clear();
  token_only.security.tls_key_path.clear();
  token_only.security.token = kToken;
  Daemon plaintext(token_only);
  EXPECT_THROW(plaintext.Start(), std::runtime_error);

  DaemonOptions cert_only = options_;
  cert_only.security.tls_key_path.clear();
  Daemon half(cert_only);
  EXPECT_THROW(half.Start(), std::runtime_error);
}

TEST(ConstantTimeEqualsTest, ComparesContentsAndLengths) {
  EXPECT_TRUE(ConstantTimeEquals("token", "token"));
  EXPECT_FALSE(ConstantTimeEquals("token", "tokem"));
  EXPECT_FALSE(ConstantTimeEquals("token", "token2"));
  EXPECT_FALSE(ConstantTimeEquals("tokentoken", "token"));  // b cycled must not match
  EXPECT_FALSE(ConstantTimeEquals("", "token"));
  EXPECT_FALSE(ConstantTimeEquals("", ""));  // an empty token never authorizes
}

TEST_F(SecurityTest, TheBearerSchemeMatchesInAnyCase) {
  // RFC 6750 via RFC 7235: auth-scheme names are case-insensitive.
  options_.security.token = kToken;
  StartDaemon();
  ConnectTls();
  for (const char* scheme : {"bearer ", "BEARER ", "BeArEr "}) {
    SCOPED_TRACE(scheme);
    v1::GetJobRequest request;
    request.set_job_id("no-such-job");
    v1::Job job;
    grpc::ClientContext context;
    context.AddMetadata("authorization", std::string(scheme) + kToken);
    EXPECT_EQ(stub_->GetJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
}

TEST_F(SecurityTest, ARefusedCallIsLoggedAndSlowedButNotForever) {
  options_.security.token = kToken;
  StartDaemon();
  ConnectTls();
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  spdlog::default_logger()->sinks().push_back(sink);
  v1::Job job;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(GetJobWith("wrong-token", "any", &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::default_logger()->sinks().pop_back();
  const double delay =
      std::chrono::duration<double>(BearerTokenProcessor::kDefaultFailureDelay).count();
  EXPECT_GE(seconds, delay);
  EXPECT_LT(seconds, delay + 5.0);
  std::string logged;
  for (const std::string& line : sink->last_formatted()) logged += line;
  EXPECT_THAT(logged, HasSubstr("refused an unauthenticated call to "
                                "/gyrocomp.v1.CompactionService/GetJob: a wrong token"));
  EXPECT_THAT(logged, ::testing::Not(HasSubstr("wrong-token")));  // never the token
}

}  // namespace
}  // namespace gyrocomp::server::daemon::testing
