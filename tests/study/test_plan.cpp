// Warm-start chains and the dealing of chains to ranks: every point in exactly one chain, a
// chain's points differ only in the last grid axis and come in grid order, the dealing is a
// function of the work and the rank count only, and it balances (the busiest rank carries at
// most the mean load plus the largest chain: Graham's bound for list scheduling). Random work
// vectors from a printed seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include <unistd.h>

#include "hinflow/study/study.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

namespace {
study::StudySpec spec_with(const std::string& options, const std::vector<int>& sizes) {
  std::string text = "[study]\n" + options + "\n[study.grid]\n";
  const char* keys[] = {"channel.re", "design.gamma_tolerance", "design.analysis.points"};
  for (std::size_t a = 0; a < sizes.size(); ++a) {
    text += std::string("\"") + keys[a] + "\" = [";
    for (int i = 0; i < sizes[a]; ++i)
      text += (i ? ", " : "") + (a == 2 ? std::to_string(10 + i) : std::to_string(a == 0 ? 9000.0 + i : 1e-3 * (i + 1)));
    text += "]\n";
  }
  const fs::path p = fs::temp_directory_path() / ("hinflow_test_plan_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << text;
  return study::read_study_spec(p.string(), {}, {"channel", "freqresp", "design", "cfd"});
}
}  // namespace

TEST(StudyPlan, ChainsRunAlongTheLastAxis) {
  for (const auto& [opts, len] : std::vector<std::pair<std::string, int>>{{"", 4}, {"chain_length = 3", 3}, {"chain_length = 1", 1}, {"warm_start = false", 1}}) {
    auto spec = spec_with(opts, {2, 3, 4});
    const int n = study::grid_size(spec);
    ASSERT_EQ(n, 24);
    const auto chains = study::warm_start_chains(spec);
    std::vector<int> count(static_cast<std::size_t>(n), 0);
    for (const auto& c : chains) {
      EXPECT_LE(static_cast<int>(c.size()), len) << opts;
      for (std::size_t i = 0; i < c.size(); ++i) {
        count[static_cast<std::size_t>(c[i])]++;
        if (i == 0) continue;
        EXPECT_EQ(c[i], c[i - 1] + 1) << opts;          // grid order, last axis fastest
        EXPECT_EQ(c[i] / 4, c[0] / 4) << opts;          // same values of the other axes
        const auto a = study::plan_point(spec, c[i]).parameters, b = study::plan_point(spec, c[0]).parameters;
        EXPECT_EQ(a["channel.re"], b["channel.re"]);
        EXPECT_EQ(a["design.gamma_tolerance"], b["design.gamma_tolerance"]);
      }
    }
    for (int v : count) EXPECT_EQ(v, 1) << opts;
  }
}

TEST(StudyPlan, DealingDependsOnWorkAndRanksAndBalances) {
  const unsigned seed = 20261215;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> w(0, 6), nc(1, 12), nr(1, 5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<int> work(static_cast<std::size_t>(nc(rng)));
    for (auto& x : work) x = w(rng);
    const int ranks = nr(rng);
    const auto owner = study::deal_chains(work, ranks);
    ASSERT_EQ(owner, study::deal_chains(work, ranks));  // deterministic
    std::vector<long> load(static_cast<std::size_t>(ranks), 0);
    for (std::size_t c = 0; c < work.size(); ++c) {
      ASSERT_GE(owner[c], 0);
      ASSERT_LT(owner[c], ranks);
      load[static_cast<std::size_t>(owner[c])] += work[c];
    }
    const long total = std::accumulate(work.begin(), work.end(), 0L);
    const long biggest = *std::max_element(work.begin(), work.end());
    // list scheduling (Graham): the busiest rank has at most the mean load plus the largest chain
    const long busiest = *std::max_element(load.begin(), load.end());
    EXPECT_LE(static_cast<double>(busiest), static_cast<double>(total) / ranks + static_cast<double>(biggest)) << trial;
    EXPECT_GE(busiest, std::max(biggest, (total + ranks - 1) / ranks)) << trial;  // nobody beats the lower bound
  }
  // the example of examples/study_re_pairs.toml: chains of 2, 1, 2, 1, 2, 1 points on 2 ranks
  const auto owner = study::deal_chains({2, 1, 2, 1, 2, 1}, 2);
  long l0 = 0;
  for (std::size_t c = 0; c < owner.size(); ++c) l0 += owner[c] == 0 ? std::vector<int>{2, 1, 2, 1, 2, 1}[c] : 0;
  EXPECT_EQ(l0, 5);
  EXPECT_EQ(study::deal_chains({3, 3, 3}, 2), (std::vector<int>{0, 1, 0}));
}
