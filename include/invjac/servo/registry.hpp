#pragma once
// The servo methods by name: the laws invjac-servo, the studies and Python
// build from a method name (law.hpp is the interface they implement).
#include <memory>
#include <string>
#include <vector>

#include "invjac/servo/law.hpp"

namespace invjac {

// Method names accepted by makeLaw, in the order "all" runs them.
const std::vector<std::string>& methodNames();

// Builds and prepares (learns, or loads from the cache) the law `method`.
// Throws std::invalid_argument for an unknown method, listing the known ones.
std::unique_ptr<ServoLaw> makeLaw(const std::string& method, const ServoContext& context);

// Parses "M[,M...]" or "all"; throws std::invalid_argument on unknown or
// duplicate names or an empty list.
std::vector<std::string> parseMethodList(const std::string& list);

}  // namespace invjac
