// docs/learner.md shows invjac-paper's tables at the default seed: they are
// the numbers runQuadratic and runRosenbrock give. Values at round-off
// (below 1e-10) depend on the compiler and the machine: there both must be
// at round-off; every other number must agree to the digits printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "invjac/paper/section2.hpp"

using namespace invjac::paper;

namespace {

const char* kRegenerate = "regenerate the tables of docs/learner.md with build/apps/invjac-paper";

std::vector<std::string> docLines() {
  std::ifstream in(std::string(INVJAC_SOURCE_DIR) + "/docs/learner.md");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// The lines after the one starting with `title` (and its header line), up to a blank one.
std::vector<std::string> block(const std::vector<std::string>& lines, const std::string& title, int header = 1) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(title, 0) != 0) continue;
    for (std::size_t k = i + 1 + static_cast<std::size_t>(header); k < lines.size() && !lines[k].empty(); ++k) {
      if (lines[k].rfind("```", 0) == 0) break;
      out.push_back(lines[k]);
    }
    break;
  }
  return out;
}

// As invjac-paper prints it: %.3e, or %.3g for the singular values.
enum class Format { Scientific, General };
std::string printed(Format format, double v) {
  char s[64];
  if (format == Format::Scientific)
    std::snprintf(s, sizeof s, "%.3e", v);
  else
    std::snprintf(s, sizeof s, "%.3g", v);
  return s;
}

// The documented value `doc` against the one computed now.
void expectSame(double doc, double now, const std::string& what, Format format = Format::Scientific) {
  if (doc < 1e-10) {
    EXPECT_LT(now, 1e-10) << what << "; " << kRegenerate;
    return;
  }
  EXPECT_EQ(printed(format, now), printed(format, doc)) << what << "; " << kRegenerate;
}

void expectTable(const std::vector<std::string>& rows, const QuadraticResult& q, const std::vector<ResidualRow>& r,
                 const std::string& table) {
  ASSERT_EQ(rows.size(), q.N.size()) << table << "; " << kRegenerate;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::istringstream is(rows[i]);
    int n = 0, rank = 0;
    double jplus = 0, joplus = 0, jtilde = 0;
    ASSERT_TRUE(is >> n >> jplus >> joplus >> jtilde >> rank) << rows[i];
    const std::string what = table + " N = " + std::to_string(n);
    EXPECT_EQ(n, q.N[i]) << what;
    EXPECT_EQ(rank, q.rank[i]) << what;
    expectSame(jplus, r[i].jplus, what + " J_f+");
    expectSame(joplus, r[i].joplus, what + " J_f(+)");
    expectSame(jtilde, r[i].jtilde, what + " J~_f+");
  }
}

}  // namespace

TEST(PaperDocs, TheQuadraticTablesAreWhatInvjacPaperPrints) {
  const std::vector<std::string> lines = docLines();
  ASSERT_FALSE(lines.empty()) << "docs/learner.md not found";
  const QuadraticResult q = runQuadratic();
  expectTable(block(lines, "Table 1:"), q, q.train, "Table 1");
  expectTable(block(lines, "Table 2:"), q, q.fresh, "Table 2");
}

TEST(PaperDocs, TheRosenbrockRunIsWhatInvjacPaperPrints) {
  const std::vector<std::string> lines = docLines();
  const RosenbrockResult r = runRosenbrock();
  const std::vector<std::string> rank = block(lines, "Rosenbrock example:", 0);
  ASSERT_FALSE(rank.empty()) << kRegenerate;
  std::istringstream is(rank[0]);
  std::string word;
  int doc_rank = 0;
  is >> word >> word >> word >> doc_rank >> word >> word;  // "rank of dX: 5   singular values:"
  EXPECT_EQ(doc_rank, r.rank) << kRegenerate;
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i) {
    double v = 0;
    ASSERT_TRUE(is >> v) << rank[0];
    expectSame(v, r.singular_values[i], "singular value " + std::to_string(i), Format::General);
  }
  const std::vector<std::string> starts = block(lines, "rank of dX:");
  ASSERT_EQ(starts.size() >= r.starts.size(), true) << kRegenerate;
  for (std::size_t i = 0; i < r.starts.size(); ++i) {
    double u = 0, v = 0, step = 0, lm_error = 0;
    int lm = 0;
    ASSERT_EQ(std::sscanf(starts[i].c_str(), " (%lf, %lf) %lf %d %lf", &u, &v, &step, &lm, &lm_error), 5) << starts[i];
    const std::string what = "start " + std::to_string(i);
    EXPECT_NEAR(u, r.starts[i].start.x(), 0.005) << what;
    EXPECT_NEAR(v, r.starts[i].start.y(), 0.005) << what;
    expectSame(step, r.starts[i].joplus_error, what + " J(+) step");
    EXPECT_EQ(lm, r.starts[i].lm_iterations) << what << "; " << kRegenerate;
    expectSame(lm_error, r.starts[i].lm_final_error, what + " LM final error");
  }
}
