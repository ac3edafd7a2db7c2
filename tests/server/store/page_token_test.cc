// Page tokens round-trip, are opaque text safe in a URL or a proto string,
// and are refused when malformed or replayed against another listing.
#include "store/page_token.h"

#include <gtest/gtest.h>

#include <cctype>
#include <limits>
#include <string>

#include "store/store_error.h"

namespace gyrocomp::server::store {
namespace {

void ExpectInvalid(std::string_view scope, std::string_view token) {
  try {
    DecodePageToken(scope, token);
    ADD_FAILURE() << "accepted " << token;
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::kInvalidArgument);
  }
}

TEST(PageTokenTest, RoundTrips) {
  for (const PageCursor& cursor :
       {PageCursor{0, ""}, PageCursor{1'700'000'000'123, "job-0042"},
        PageCursor{std::numeric_limits<std::int64_t>::min(), "odd:id\n with 7:colons"},
        PageCursor{-5, std::string("\0\xff", 2)}}) {
    const std::string token = EncodePageToken("jobs?state=QUEUED", cursor);
    const PageCursor decoded = DecodePageToken("jobs?state=QUEUED", token);
    EXPECT_EQ(decoded.sequence, cursor.sequence);
    EXPECT_EQ(decoded.id, cursor.id);
  }
}

TEST(PageTokenTest, IsUrlSafeText) {
  const std::string token = EncodePageToken("jobs", PageCursor{123, "a/b+c?d"});
  for (const char c : token) {
    EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') << token;
  }
}

TEST(PageTokenTest, RefusesAnotherScope) {
  const std::string token = EncodePageToken("jobs?state=QUEUED", PageCursor{1, "x"});
  ExpectInvalid("jobs?state=RUNNING", token);
  ExpectInvalid("sweeps", token);
}

TEST(PageTokenTest, RefusesMalformedTokens) {
  ExpectInvalid("jobs", "not a token!");
  ExpectInvalid("jobs", "AAAA");
  ExpectInvalid("jobs", "A");
  const std::string token = EncodePageToken("jobs", PageCursor{1, "x"});
  ExpectInvalid("jobs", token.substr(0, token.size() - 2));
  ExpectInvalid("jobs", token + "AA");
}

TEST(PageTokenTest, RefusesATokenFromBeforeSchemaVersionThreeSayingWhatToDo) {
  // Format "1" keyed pages by created_ms: base64url of "1" "4:jobs" "4:1000" "1:x".
  const std::string old_token = "MTQ6am9iczQ6MTAwMDE6eA";
  try {
    DecodePageToken("jobs", old_token);
    ADD_FAILURE() << "accepted a format-1 token";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(error.what()).find("first page"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace gyrocomp::server::store
