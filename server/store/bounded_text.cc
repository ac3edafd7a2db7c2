#include "store/bounded_text.h"

namespace gyrocomp::server::store {

std::string Quoted(std::string_view text) {
  if (text.size() <= kQuotedInputChars) return "'" + std::string(text) + "'";
  return "'" + std::string(text.substr(0, kQuotedInputChars)) + "...' (" +
         std::to_string(text.size()) + " characters)";
}

std::string Truncated(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  return std::string(text.substr(0, max_chars)) + "... (" +
         std::to_string(text.size() - max_chars) + " more characters)";
}

}  // namespace gyrocomp::server::store
