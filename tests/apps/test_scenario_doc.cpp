// docs/scenario.md's complete example, as a user would run it: the JSON
// block saved as tilted-roll.json, then every command of the page's shell
// block, in a fresh folder with its own cache. The first command's stop
// reasons must be the page's table (converged: under 1 mm and 0.1° from
// the true goal).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../common/temp_dir.hpp"
#include "child_process.hpp"

namespace invjac {
namespace {

// The first fenced block of `language` after `marker` in `text`.
std::string fencedBlock(const std::string& text, const std::string& marker, const std::string& language) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) return "";
  const std::string open = "```" + language + "\n";
  const std::size_t start = text.find(open, at);
  if (start == std::string::npos) return "";
  const std::size_t end = text.find("```", start + open.size());
  return text.substr(start + open.size(), end - start - open.size());
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

TEST(ScenarioDoc, TheCompleteExampleRunsAsDocumented) {
  const std::string page = testing::slurp(std::string(INVJAC_SOURCE_DIR) + "/docs/scenario.md");
  const std::string json = fencedBlock(page, "## A complete example", "json");
  const std::string sh = fencedBlock(page, "Saved as `tilted-roll.json`", "sh");
  ASSERT_FALSE(json.empty());
  ASSERT_FALSE(sh.empty());

  const testing::TempDir tmp("scenario_doc");
  const std::string d = tmp.str();
  std::ofstream(d + "/tilted-roll.json") << json;
  // The commands share one cache, as a user's runs do; it is this test's own.
  ASSERT_EQ(setenv("XDG_CACHE_HOME", (d + "/cache").c_str(), 1), 0);
  std::istringstream lines(sh);
  int commands = 0;
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> args = words(line);
    if (args.empty()) continue;
    ASSERT_EQ(args[0], "invjac-servo") << line;
    args.erase(args.begin());
    // Relative paths are the folder's: the page runs them from where the file was saved.
    for (std::string& a : args)
      if (a == "tilted-roll.json" || a.rfind("out/", 0) == 0) a = d + "/" + a;
    args.push_back("--quiet");
    const testing::AppResult r = testing::runApp("invjac-servo", args, d, 300);
    EXPECT_EQ(r.exit_code, 0) << line << "\n" << r.err;
    ++commands;
  }
  unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(commands, 3);

  // The page's table: method | stop reason | iterations.
  const auto summary = nlohmann::json::parse(testing::slurp(d + "/out/tilted-roll/summary.json"));
  const std::size_t table = page.find("| method | stop reason | iterations |");
  ASSERT_NE(table, std::string::npos);
  std::istringstream rows(page.substr(table));
  std::string row;
  std::getline(rows, row), std::getline(rows, row);  // header and rule
  int checked = 0;
  while (std::getline(rows, row) && row.rfind("| ", 0) == 0) {
    std::vector<std::string> cells;
    std::stringstream cs(row.substr(1));
    for (std::string c; std::getline(cs, c, '|');) cells.push_back(words(c).empty() ? "" : words(c)[0]);
    ASSERT_GE(cells.size(), 2u) << row;
    const auto& m = summary.at("methods").at(cells[0]);
    EXPECT_EQ(m.at("stop_reason").get<std::string>(), cells[1]) << cells[0];
    ASSERT_GE(cells.size(), 3u) << row;
    const int iterations = std::stoi(cells[2]);  // the table's, within a tenth and 2
    EXPECT_NEAR(m.at("iterations").get<int>(), iterations, 0.1 * iterations + 2) << cells[0];
    if (cells[1] == "converged") {
      EXPECT_LT(m.at("final_translation_error_m").get<double>(), 0.001) << cells[0];
      EXPECT_LT(m.at("final_rotation_error_deg").get<double>(), 0.1) << cells[0];
    }
    ++checked;
  }
  EXPECT_EQ(checked, 6);
  EXPECT_TRUE(std::ifstream(d + "/out/tr/summary.json").good());
  EXPECT_TRUE(std::ifstream(d + "/out/tr-study/study.json").good());
}

}  // namespace
}  // namespace invjac
