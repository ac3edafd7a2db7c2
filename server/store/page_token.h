// Page tokens for the List calls (AIP-158). Paging is by keyset, not by
// offset: a token names the last row of the page it ends, by the listing's
// sort key (sequence, id), and the next page starts strictly after it. Rows
// inserted or deleted between pages therefore never shift the others, so a
// walk through the pages sees no row twice and skips none that existed
// throughout.
//
// The token is opaque to clients: base64url (no padding) of a versioned,
// length-prefixed record "2" | scope | sequence | id. It is not signed; a
// forged token can only start a listing at another point of the same
// filtered listing.
//
// Format "1" (before schema version 3) keyed pages by created_ms. Such a
// token is refused with InvalidArgument saying to start again from the
// first page: it cannot be translated, since rows sharing its created_ms
// may fall on either side of it in sequence order.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace gyrocomp::server::store {

struct PageCursor {
  std::int64_t sequence = 0;  // of the last row of the page (Job::sequence, Sweep::sequence)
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
