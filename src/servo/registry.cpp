#include "invjac/servo/registry.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/point_laws.hpp"

namespace invjac {

const std::vector<std::string>& methodNames() {
  static const std::vector<std::string> names = {"jplus-intensity", "jplus-points", "ibvs-current",
                                                 "ibvs-desired",    "ibvs-mean",    "photometric"};
  return names;
}

namespace {
std::string knownMethods() {
  std::string s;
  for (const auto& n : methodNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

std::unique_ptr<ServoLaw> makeLaw(const std::string& method, const ServoContext& context) {
  if (method == "jplus-points") {
    return std::make_unique<JPlusPointsLaw>(context, defaultPointsLearning(context));
  }
  if (method == "ibvs-current") return std::make_unique<IbvsLaw>(context, IbvsLaw::Matrix::Current);
  if (method == "ibvs-desired") return std::make_unique<IbvsLaw>(context, IbvsLaw::Matrix::Desired);
  if (method == "ibvs-mean") return std::make_unique<IbvsLaw>(context, IbvsLaw::Matrix::Mean);
  if (method == "jplus-intensity") return makeJPlusIntensityLaw(context, intensityOptionsFor(context));
  if (method == "photometric") {
    IntensityLawOptions options = intensityOptionsFor(context);
    options.roll_hypotheses = 0;
    options.far_refinements = 0;  // the classic law: one step of its maps per view
    return makePhotometricLaw(context, options);
  }
  // One law: "all" is a list (parseMethodList), not a law.
  throw std::invalid_argument("unknown servo method '" + method + "' (known: " + knownMethods() + ")");
}

std::vector<std::string> parseMethodList(const std::string& list) {
  if (list == "all") return methodNames();
  if (!list.empty() && (list.front() == ',' || list.back() == ','))
    throw std::invalid_argument("empty method name in '" + list + "'");
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) throw std::invalid_argument("empty method name in '" + list + "'");
    if (std::find(methodNames().begin(), methodNames().end(), item) == methodNames().end())
      throw std::invalid_argument("unknown servo method '" + item + "' (known: " + knownMethods() + ", all)");
    if (std::find(out.begin(), out.end(), item) != out.end())
      throw std::invalid_argument("servo method '" + item + "' listed twice");
    out.push_back(item);
  }
  if (out.empty()) throw std::invalid_argument("no servo method given");
  return out;
}

}  // namespace invjac
