#include "store/page_token.h"

#include <array>
#include <charconv>
#include <optional>

#include "store/store_error.h"

namespace gyrocomp::server::store {
namespace {

constexpr std::string_view kAlphabet =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
constexpr char kFormatVersion = '2';
// Keyed by created_ms; issued before schema version 3 (page_token.h).
constexpr char kRetiredFormatVersion = '1';

std::string Base64UrlEncode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::uint32_t buffer = 0;
  int bits = 0;
  for (const char c : bytes) {
    buffer = (buffer << 8) | static_cast<unsigned char>(c);
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kAlphabet[(buffer >> bits) & 0x3f];
    }
  }
  if (bits > 0) out += kAlphabet[(buffer << (6 - bits)) & 0x3f];
  return out;
}

std::optional<std::string> Base64UrlDecode(std::string_view text) {
  std::array<int, 256> value{};
  value.fill(-1);
  for (std::size_t i = 0; i < kAlphabet.size(); ++i) {
    value[static_cast<unsigned char>(kAlphabet[i])] = static_cast<int>(i);
  }
  std::string out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (const char c : text) {
    const int v = value[static_cast<unsigned char>(c)];
    if (v < 0) return std::nullopt;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xff);
    }
  }
  // Leftover bits must be zero padding, or the text was not made by us.
  if (bits >= 6 || (buffer & ((1u << bits) - 1)) != 0) return std::nullopt;
  return out;
}

void AppendField(std::string& out, std::string_view field) {
  out += std::to_string(field.size());
  out += ':';
  out += field;
}

// Reads one "length:bytes" field from the front of `in`.
std::optional<std::string_view> TakeField(std::string_view& in) {
  const std::size_t colon = in.find(':');
  if (colon == std::string_view::npos) return std::nullopt;
  std::size_t length = 0;
  const auto [end, error] = std::from_chars(in.data(), in.data() + colon, length);
  if (error != std::errc() || end != in.data() + colon || length > in.size() - colon - 1) {
    return std::nullopt;
  }
  const std::string_view field = in.substr(colon + 1, length);
  in.remove_prefix(colon + 1 + length);
  return field;
}

[[noreturn]] void InvalidToken(std::string_view why) {
  throw StoreError(StoreErrorCode::kInvalidArgument, "invalid page_token: " + std::string(why));
}

}  // namespace

std::string EncodePageToken(std::string_view scope, const PageCursor& after) {
  std::string record(1, kFormatVersion);
  AppendField(record, scope);
  AppendField(record, std::to_string(after.sequence));
  AppendField(record, after.id);
  return Base64UrlEncode(record);
}

PageCursor DecodePageToken(std::string_view scope, std::string_view token) {
  const std::optional<std::string> record = Base64UrlDecode(token);
  if (record && !record->empty() && (*record)[0] == kRetiredFormatVersion) {
    InvalidToken(
        "it was issued by an older gyrocompd, before listings were ordered by submission "
        "sequence; list again from the first page (an empty page_token)");
  }
  if (!record || record->empty() || (*record)[0] != kFormatVersion) InvalidToken("not one of ours");
  std::string_view in(*record);
  in.remove_prefix(1);
  const auto token_scope = TakeField(in);
  const auto sequence = TakeField(in);
  const auto id = TakeField(in);
  if (!token_scope || !sequence || !id || !in.empty()) InvalidToken("malformed");
  if (*token_scope != scope) InvalidToken("it was issued for a different listing or filter");
  PageCursor cursor;
  const auto [end, error] =
      std::from_chars(sequence->data(), sequence->data() + sequence->size(), cursor.sequence);
  if (error != std::errc() || end != sequence->data() + sequence->size()) InvalidToken("malformed");
  cursor.id = std::string(*id);
  return cursor;
}

}  // namespace gyrocomp::server::store
