#pragma once
// CLI11 validators with plain messages (CLI11's own ranges print the whole
// double range and let NaN through).
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace invjac::cli {

// What every invjac executable has: --version ("NAME VERSION") and a --help
// that shows every option's default. Call it before adding options.
inline void standardOptions(CLI::App& app, const std::string& name) {
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", name + " " + INVJAC_VERSION);
}

// A seed or count that fits an unsigned 64-bit integer: digits only.
inline CLI::Validator nonNegativeInteger() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
          return "'" + s + "' is not a non-negative integer";
        // Equal lengths compare as numbers: beyond 2^64 - 1 is out of range.
        if (s.size() > 20 || (s.size() == 20 && s > "18446744073709551615"))
          return "'" + s + "' is out of range (at most 18446744073709551615)";
        return "";
      },
      "UINT");
}

// A finite number for which `ok` holds; `requirement` completes "'x' must be ...".
template <typename Predicate>
CLI::Validator finiteNumber(Predicate ok, const std::string& requirement, const std::string& tag) {
  return CLI::Validator(
      [ok, requirement](std::string& s) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(s, &used);
          if (used != s.size()) return "'" + s + "' is not a number";
        } catch (const std::exception&) {
          return "'" + s + "' is not a number";
        }
        if (!std::isfinite(v) || !ok(v)) return "'" + s + "' must be " + requirement;
        return "";
      },
      tag);
}

// A finite number > 0.
inline CLI::Validator positiveFinite() {
  return finiteNumber([](double v) { return v > 0; }, "a positive finite number", "POSITIVE");
}

// A finite number >= 0 (CLI11's NonNegativeNumber lets NaN through).
inline CLI::Validator nonNegativeFinite() {
  return finiteNumber([](double v) { return v >= 0; }, "a finite number >= 0", "NON-NEGATIVE");
}

}  // namespace invjac::cli
