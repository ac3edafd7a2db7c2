// Page tokens for the List calls (AIP-158). Paging is by keyset, not by
// offset: a token names the last row of the page it ends, by the listing's
// sort key (created_ms, id), and the next page starts strictly after it. Rows
// inserted or deleted between pages therefore never shift the others, so a
// walk through the pages sees no row twice and skips none that existed
// throughout.
//
// The token is opaque to clients: base64url (no padding) of a versioned,
// length-prefixed record "1" | scope | created_ms | id. It is not signed; a
// forged token can only start a listing at another point of the same
// filtered listing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace gyrocomp::server::store {

struct PageCursor {
  std::int64_t created_ms = 0;
  std::string id;
};

// `scope` names the listing and its filter (e.g. "jobs?state=QUEUED"); a
// token is accepted back only with the same scope, so a token cannot be
// replayed against another filter.
std::string EncodePageToken(std::string_view scope, const PageCursor& after);

// Throws StoreError(kInvalidArgument) for a malformed token or one made for
// another scope.
PageCursor DecodePageToken(std::string_view scope, std::string_view token);

}  // namespace gyrocomp::server::store
