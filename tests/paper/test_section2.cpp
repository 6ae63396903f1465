#include <gtest/gtest.h>

#include "invjac/paper/section2.hpp"

using namespace invjac::paper;

TEST(PaperQuadratic, ReproducesTheShapeOfTables1And2) {
  const QuadraticResult r = runQuadratic();
  ASSERT_EQ(r.N.size(), r.train.size());
  for (std::size_t i = 0; i < r.N.size(); ++i) {
    const int N = r.N[i];
    // Table 1: on its own learning samples J⊕ is exact for every N.
    EXPECT_LT(r.train[i].joplus, 1e-12) << "N = " << N;
    // J̃⁺ (5-parameter linear model) is exact throughout.
    EXPECT_LT(r.train[i].jtilde, 1e-12);
    EXPECT_LT(r.fresh[i].jtilde, 1e-12);
    // The local pseudo-inverse suffers from the quadratic terms.
    EXPECT_GT(r.fresh[i].jplus, 0.1);
    // Table 2: J⊕ falls to round-off once N reaches the hidden dimension 5.
    if (N >= 5) {
      EXPECT_LT(r.fresh[i].joplus, 1e-10) << "N = " << N;
      EXPECT_EQ(r.rank[i], 5);
    } else {
      EXPECT_GT(r.fresh[i].joplus, 1e-3) << "N = " << N;
      EXPECT_EQ(r.rank[i], N);
    }
  }
}

TEST(PaperRosenbrock, OneStepOfJoplusLandsOnTheTranslatedMinimum) {
  const RosenbrockResult r = runRosenbrock();
  EXPECT_EQ(r.rank, 5);
  ASSERT_FALSE(r.starts.empty());
  int lm_total = 0;
  for (const auto& s : r.starts) {
    EXPECT_LT(s.joplus_error, 1e-6) << "start " << s.start.transpose();
    EXPECT_TRUE(s.lm_converged);
    EXPECT_GT(s.lm_iterations, 1);  // LM needs several iterations for the same accuracy
    lm_total += s.lm_iterations;
  }
  EXPECT_GT(lm_total, 3 * static_cast<int>(r.starts.size()));
}

TEST(PaperRosenbrock, FewerThanFiveProbesOrPerturbationsIsNotEnough) {
  const auto rows = rosenbrockCountStudy({3, 4, 5, 8});
  for (const auto& row : rows) {
    if (row.probes >= 5 && row.perturbations >= 5) {
      EXPECT_LT(row.max_error, 1e-6) << row.probes << " probes, " << row.perturbations << " perturbations";
      EXPECT_EQ(row.rank, 5);
    } else {
      EXPECT_GT(row.max_error, 1e-2) << row.probes << " probes, " << row.perturbations << " perturbations";
      EXPECT_LT(row.rank, 5);
    }
  }
}
