#pragma once
// Private helpers for strict JSON objects: parse with a context, reject
// unknown fields, typed field access with errors that name the field.
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace invjac::detail {

inline nlohmann::json parseJsonObject(const std::string& text, const std::string& context) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(context + ": malformed JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(context + ": expected a JSON object");
  return j;
}

inline void rejectUnknownFields(const nlohmann::json& j, std::initializer_list<const char*> known,
                                const std::string& context) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw std::runtime_error(context + ": unknown field '" + it.key() + "'");
  }
}

inline const nlohmann::json& requireField(const nlohmann::json& j, const char* name, const std::string& context) {
  const auto it = j.find(name);
  if (it == j.end()) throw std::runtime_error(context + ": missing field '" + name + "'");
  return *it;
}

inline double numberField(const nlohmann::json& j, const char* name, const std::string& context) {
  const nlohmann::json& v = requireField(j, name, context);
  if (!v.is_number()) throw std::runtime_error(context + ": field '" + name + "' must be a number");
  return v.get<double>();
}

inline int integerField(const nlohmann::json& j, const char* name, const std::string& context) {
  const nlohmann::json& v = requireField(j, name, context);
  if (!v.is_number_integer()) throw std::runtime_error(context + ": field '" + name + "' must be an integer");
  const auto x = v.get<long long>();
  if (x < -1000000000LL || x > 1000000000LL)
    throw std::runtime_error(context + ": field '" + name + "' is out of range");
  return static_cast<int>(x);
}

inline std::string stringField(const nlohmann::json& j, const char* name, const std::string& context) {
  const nlohmann::json& v = requireField(j, name, context);
  if (!v.is_string()) throw std::runtime_error(context + ": field '" + name + "' must be a string");
  return v.get<std::string>();
}

}  // namespace invjac::detail
