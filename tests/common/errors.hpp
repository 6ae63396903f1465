#pragma once
// Shared by the test modules: the message an expected failure gives.
#include <exception>
#include <string>

namespace invjac::testing {

// The message of the E that f() throws, or "" when it returns normally.
template <typename E = std::exception, typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace invjac::testing
