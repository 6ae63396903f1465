// invjac-paper: reproduces Section II of Lapresté et al. (ICRA 2004): the
// quadratic example's residual tables and the one-step Rosenbrock minimum
// against Ceres' Levenberg-Marquardt iterations.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"

#include "invjac/paper/section2.hpp"

namespace {

using invjac::paper::QuadraticResult;
using invjac::paper::ResidualRow;

void printTable(const char* title, const QuadraticResult& q, const std::vector<ResidualRow>& rows) {
  std::printf("\n%s\n", title);
  std::printf("%6s  %14s  %14s  %14s  %5s\n", "N", "|J_f+ dx - dt|", "|J_f(+) dx-dt|", "|J~_f+ dx-dt|", "rank");
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::printf("%6d  %14.3e  %14.3e  %14.3e  %5d\n", q.N[i], rows[i].jplus, rows[i].joplus, rows[i].jtilde, q.rank[i]);
}

nlohmann::json columns(const std::vector<ResidualRow>& rows) {
  nlohmann::json j = {{"jplus", nlohmann::json::array()}, {"joplus", nlohmann::json::array()},
                      {"jtilde", nlohmann::json::array()}};
  for (const auto& r : rows) {
    j["jplus"].push_back(r.jplus);
    j["joplus"].push_back(r.joplus);
    j["jtilde"].push_back(r.jtilde);
  }
  return j;
}

using invjac::paper::QuadraticOptions;
using invjac::paper::RosenbrockOptions;
using invjac::paper::QuadraticResult;
using invjac::paper::RosenbrockResult;
using CountStudy = std::vector<invjac::paper::RosenbrockCountRow>;

void printReport(const QuadraticOptions& qs, const RosenbrockOptions& rs, const QuadraticResult& q,
                 const RosenbrockResult& r, const CountStudy& counts) {
  std::printf("Quadratic example: f: R^2 -> R^%d, x_i = a_i1 t1 + a_i2 t2 + a_i3 t1 t2 + a_i4 t1^2 + a_i5 t2^2,\n"
              "a_ij ~ U[-1,1] (seed %llu), perturbations ~ U[-%g,%g]^2 around the origin; "
              "entries are mean |C dx - dtheta|.\n",
              qs.features, static_cast<unsigned long long>(qs.seed), qs.half_range, qs.half_range);
  printTable("Table 1: on the perturbations used for learning", q, q.train);
  printTable("Table 2: on fresh perturbations", q, q.fresh);

  std::printf("\nRosenbrock example: r(u,v) = (u-1)^2 + 10(u^2-v)^2 translated by s = (%g, %g); "
              "%d probes, %d perturbations.\n",
              rs.shift.x(), rs.shift.y(), rs.probes, rs.perturbations);
  std::printf("rank of dX: %d   singular values:", r.rank);
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i) std::printf(" %.3g", r.singular_values[i]);
  std::printf("\n%18s  %16s  %14s  %14s\n", "start", "J(+) 1-step err", "LM iterations", "LM final err");
  for (const auto& s : r.starts)
    std::printf("(%6.2f, %6.2f)  %16.3e  %14d  %14.3e%s\n", s.start.x(), s.start.y(), s.joplus_error,
                s.lm_iterations, s.lm_final_error, s.lm_converged ? "" : "  (not reached)");
  std::printf("\nOne J(+) step, worst error over the starts, by probe count p and perturbation count q:\n");
  std::printf("%4s %4s %5s %12s\n", "p", "q", "rank", "max error");
  for (const auto& c : counts) std::printf("%4d %4d %5d %12.3e\n", c.probes, c.perturbations, c.rank, c.max_error);
}

nlohmann::json summaryJson(const QuadraticOptions& qs, const RosenbrockOptions& rs, const QuadraticResult& q,
                           const RosenbrockResult& r, const CountStudy& counts) {
  nlohmann::json j;
  j["quadratic"] = {{"features", qs.features}, {"half_range", qs.half_range}, {"seed", qs.seed},
                    {"fresh_samples", qs.fresh_samples}, {"N", q.N}, {"rank", q.rank},
                    {"train", columns(q.train)}, {"fresh", columns(q.fresh)}};
  nlohmann::json starts = nlohmann::json::array(), it = nlohmann::json::array(), fe = nlohmann::json::array(),
                 lmerr = nlohmann::json::array();
  for (const auto& s : r.starts) {
    starts.push_back({s.start.x(), s.start.y()});
    it.push_back(s.lm_iterations);
    fe.push_back(s.joplus_error);
    lmerr.push_back(s.lm_final_error);
  }
  nlohmann::json grid = nlohmann::json::array();
  for (const auto& c : counts)
    grid.push_back({{"probes", c.probes}, {"perturbations", c.perturbations}, {"rank", c.rank},
                    {"max_error", c.max_error}});
  j["rosenbrock"] = {{"shift", {rs.shift.x(), rs.shift.y()}},
                     {"minimum", {r.minimum.x(), r.minimum.y()}},
                     {"probes", rs.probes},
                     {"perturbations", rs.perturbations},
                     {"rank", r.rank},
                     {"starts", starts},
                     {"joplus_iterations", 1},
                     {"joplus_final_error", fe},
                     {"lm_iterations", it},
                     {"lm_final_error", lmerr},
                     {"count_study", grid}};
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reproduces Section II of Lapresté, Jurie, Dhome, Chaumette (ICRA 2004): learned inverse "
               "Jacobian J⊕ versus the pseudo-inverse J⁺ on a quadratic function, and one-step minimisation "
               "of a translated Rosenbrock function versus Ceres Levenberg-Marquardt."};
  invjac::cli::standardOptions(app, "invjac-paper");
  invjac::paper::QuadraticOptions qs;
  invjac::paper::RosenbrockOptions rs;
  bool json = false;
  std::uint64_t seed = 2004;
  app.add_option("--features", qs.features, "quadratic example: number p of features")->check(CLI::Range(1, 100000));
  app.add_option("--half-range", qs.half_range, "quadratic example: perturbations uniform in [-h, h]^2")
      ->check(invjac::cli::positiveFinite());
  app.add_option("--probes", rs.probes, "Rosenbrock: number p of probe points")->check(CLI::Range(1, 100000));
  app.add_option("--perturbations", rs.perturbations, "Rosenbrock: number q of learning perturbations")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of every random draw")->check(invjac::cli::nonNegativeInteger());
  app.add_flag("--json", json, "print a machine-readable summary as the last thing on stdout");
  CLI11_PARSE(app, argc, argv);
  invjac::ignoreFileSizeSignal();
  qs.seed = rs.seed = seed;
  if (!std::isfinite(qs.half_range)) {
    std::cerr << "invjac-paper: error: --half-range must be finite\n";
    return 2;
  }

  // Refused before allocating: the learning matrices (features x samples,
  // probes x perturbations) and their SVD factors, about three copies each.
  double largest_n = qs.fresh_samples;
  for (int n : qs.N) largest_n = std::max(largest_n, static_cast<double>(n));
  const double gb = 3.0 * 8.0 *
                    (static_cast<double>(qs.features) * 2.0 * largest_n +
                     static_cast<double>(rs.probes) * static_cast<double>(rs.perturbations)) / 1e9;
  if (gb > 2.0) {
    std::fprintf(stderr,
                 "invjac-paper: error: --features %d, --probes %d and --perturbations %d would need %.3g GB of "
                 "learning matrices (limit 2 GB); lower them\n",
                 qs.features, rs.probes, rs.perturbations, gb);
    return 1;
  }
  try {
    const auto q = invjac::paper::runQuadratic(qs);
    const auto r = invjac::paper::runRosenbrock(rs);
    const auto counts = invjac::paper::rosenbrockCountStudy({2, 3, 4, 5, 6, 10}, rs);

    printReport(qs, rs, q, r, counts);
    if (json) std::cout << summaryJson(qs, rs, q, r, counts).dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "invjac-paper: error: " << e.what() << "\n";
    return 1;
  }
  return invjac::finishStandardOutput("invjac-paper", 0);
}
