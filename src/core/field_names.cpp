#include "invjac/core/field_names.hpp"

#include <algorithm>
#include <cctype>

namespace invjac {
namespace {

// Whether the text at `end` goes on with a longer field name
// (`TrackOptions::loss` in `TrackOptions::loss.min_inliers`).
bool continuesName(const std::string& text, std::size_t end) {
  if (end >= text.size()) return false;
  const auto c = static_cast<unsigned char>(text[end]);
  if (std::isalnum(c) || c == '_') return true;
  return c == '.' && end + 1 < text.size() && std::isalpha(static_cast<unsigned char>(text[end + 1]));
}

}  // namespace

std::string renameFields(std::string message, const FieldNames& names) {
  FieldNames order = names;
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  for (const auto& [field, name] : order) {
    if (field.empty()) continue;
    std::size_t at = 0;
    while ((at = message.find(field, at)) != std::string::npos) {
      if (continuesName(message, at + field.size())) {
        at += field.size();
        continue;
      }
      message.replace(at, field.size(), name);
      at += name.size();
    }
  }
  return message;
}

}  // namespace invjac
