#pragma once
// Helpers for strict JSON objects (nlohmann::json): parse with a context, reject
// unknown fields, typed access with errors that name the field. Every
// failure is a std::runtime_error whose message starts with the context.
#include <cmath>
#include <initializer_list>
#include <set>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace invjac::io {

// Any nlohmann exception (syntax errors, but also out_of_range for numbers
// such as 1e999) becomes a runtime_error naming the file.
// A key given twice in one object is an error too (nlohmann keeps the last
// one silently): "<context>: duplicate field 'camera.fx'".
inline nlohmann::json parseJson(const std::string& text, const std::string& context) {
  struct Level {
    std::set<std::string> keys;
    std::string last;
  };
  std::vector<Level> open;  // the objects being read, innermost last
  std::string duplicate;
  using Event = nlohmann::json::parse_event_t;
  const nlohmann::json::parser_callback_t check = [&](int, Event event, nlohmann::json& parsed) {
    if (event == Event::object_start) {
      open.emplace_back();
    } else if (event == Event::object_end) {
      if (!open.empty()) open.pop_back();
    } else if (event == Event::key && !open.empty()) {
      open.back().last = parsed.get<std::string>();
      if (!open.back().keys.insert(open.back().last).second && duplicate.empty())
        for (const Level& l : open) duplicate += (duplicate.empty() ? "" : ".") + l.last;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(context + ": malformed JSON: " + e.what());
  }
  if (!duplicate.empty()) throw std::runtime_error(context + ": duplicate field '" + duplicate + "'");
  return j;
}

inline nlohmann::json parseJsonObject(const std::string& text, const std::string& context) {
  nlohmann::json j = parseJson(text, context);
  if (!j.is_object()) throw std::runtime_error(context + ": expected a JSON object");
  return j;
}

// `where` is the dotted path of the object inside the file ("" at the top).
inline void rejectUnknownFields(const nlohmann::json& j, std::initializer_list<const char*> known,
                                const std::string& context, const std::string& where = "") {
  if (!j.is_object())
    throw std::runtime_error(context + ": '" + (where.empty() ? "top level" : where) + "' must be an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw std::runtime_error(context + ": unknown field '" + (where.empty() ? "" : where + ".") + it.key() + "'");
  }
}

inline const nlohmann::json& requireField(const nlohmann::json& j, const char* name, const std::string& context) {
  const auto it = j.find(name);
  if (it == j.end()) throw std::runtime_error(context + ": missing field '" + name + "'");
  return *it;
}

// A finite number; `what` names the field in the message.
inline double asNumber(const nlohmann::json& v, const std::string& what, const std::string& context) {
  if (!v.is_number()) throw std::runtime_error(context + ": field '" + what + "' must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw std::runtime_error(context + ": field '" + what + "' is not finite");
  return x;
}

inline int asInteger(const nlohmann::json& v, const std::string& what, const std::string& context) {
  if (!v.is_number_integer()) throw std::runtime_error(context + ": field '" + what + "' must be an integer");
  if (v.is_number_unsigned() && v.get<unsigned long long>() > 1000000000ULL)
    throw std::runtime_error(context + ": field '" + what + "' is out of range");
  const auto x = v.get<long long>();
  if (x < -1000000000LL || x > 1000000000LL)
    throw std::runtime_error(context + ": field '" + what + "' is out of range");
  return static_cast<int>(x);
}

inline std::string asString(const nlohmann::json& v, const std::string& what, const std::string& context) {
  if (!v.is_string()) throw std::runtime_error(context + ": field '" + what + "' must be a string");
  return v.get<std::string>();
}

inline double numberField(const nlohmann::json& j, const char* name, const std::string& context) {
  return asNumber(requireField(j, name, context), name, context);
}

inline int integerField(const nlohmann::json& j, const char* name, const std::string& context) {
  return asInteger(requireField(j, name, context), name, context);
}

inline std::string stringField(const nlohmann::json& j, const char* name, const std::string& context) {
  return asString(requireField(j, name, context), name, context);
}

}  // namespace invjac::io
