// The library's modules form layers: the include edges between the folders
// of include/invjac and src (public `"invjac/<module>/..."` and private
// `"<module>/..."`) have no cycle, and the format-neutral `io` reaches down to
// `core` only. Domain formats live with the module that owns their type
// (scenario files in servo, track files in track, sequence folders and target
// files in scene, camera files in geometry).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace invjac {
namespace {

namespace fs = std::filesystem;
using Graph = std::map<std::string, std::map<std::string, std::string>>;  // from -> to -> an including file

// Every module-to-module include edge of the library, with one file showing it.
Graph moduleGraph() {
  const fs::path root(INVJAC_SOURCE_DIR);
  // Public headers as "invjac/<module>/...", private ones as "<module>/..." (src/).
  const std::regex include_re(R"re(^\s*#\s*include\s*"(?:invjac/)?([a-z_]+)/)re");
  Graph g;
  for (const fs::path& base : {root / "include" / "invjac", root / "src"}) {
    for (const auto& entry : fs::recursive_directory_iterator(base)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext != ".hpp" && ext != ".cpp") continue;
      const std::string from = fs::relative(entry.path(), base).begin()->string();
      g[from];  // every module is a node, even one without edges
      std::ifstream in(entry.path());
      std::string line;
      std::smatch m;
      while (std::getline(in, line))
        if (std::regex_search(line, m, include_re) && m[1] != from)
          g[from].emplace(m[1], fs::relative(entry.path(), root).string());
    }
  }
  return g;
}

// A cycle as "a -> b -> ... -> a", or "" when there is none.
std::string findCycle(const Graph& g) {
  std::map<std::string, int> state;  // 0 unvisited, 1 on the stack, 2 done
  std::vector<std::string> stack;
  std::string cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& u) {
    state[u] = 1;
    stack.push_back(u);
    const auto it = g.find(u);
    if (it != g.end())
      for (const auto& [v, file] : it->second) {
        if (state[v] == 1) {
          auto at = std::find(stack.begin(), stack.end(), v);
          for (; at != stack.end(); ++at) cycle += *at + " -> ";
          cycle += v;
          return true;
        }
        if (state[v] == 0 && visit(v)) return true;
      }
    stack.pop_back();
    state[u] = 2;
    return false;
  };
  for (const auto& [u, edges] : g)
    if (state[u] == 0 && visit(u)) return cycle;
  return "";
}

TEST(Modules, IncludeGraphHasNoCycle) {
  const Graph g = moduleGraph();
  ASSERT_GE(g.size(), 8u) << "expected the library's module folders under " << INVJAC_SOURCE_DIR;
  for (const auto& [from, edges] : g)
    for (const auto& [to, file] : edges) std::cout << "  " << from << " -> " << to << "  (" << file << ")\n";
  const std::string cycle = findCycle(g);
  EXPECT_TRUE(cycle.empty()) << "module include cycle: " << cycle;
}

TEST(Modules, IoDependsOnCoreOnly) {
  const Graph g = moduleGraph();
  ASSERT_TRUE(g.count("io"));
  for (const auto& [to, file] : g.at("io"))
    EXPECT_EQ(to, "core") << "io is format-neutral but " << file << " includes invjac/" << to << "/";
}

// The detector itself: a hand-made cycle is found, a chain is not.
TEST(Modules, CycleDetectorFindsCycles) {
  Graph chain;
  chain["a"]["b"] = "x";
  chain["b"]["c"] = "y";
  chain["c"];
  EXPECT_EQ(findCycle(chain), "");
  Graph loop = chain;
  loop["c"]["a"] = "z";
  EXPECT_EQ(findCycle(loop), "a -> b -> c -> a");
}

}  // namespace
}  // namespace invjac
