// User input quoted in an error message, cut to a short length: a message
// travels back in gRPC's trailing metadata, whose size the client limits
// (8 KiB by default), so an echoed 10k-character id would turn a NOT_FOUND
// into a RESOURCE_EXHAUSTED about metadata.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace gyrocomp::server::store {

// Characters of user input an error message quotes.
inline constexpr std::size_t kQuotedInputChars = 64;

// 'text', or for longer input its first kQuotedInputChars characters then
// "...' (N characters)".
std::string Quoted(std::string_view text);

// `text` cut to `max_chars` with a note of how much was left out.
std::string Truncated(std::string_view text, std::size_t max_chars);

}  // namespace gyrocomp::server::store
