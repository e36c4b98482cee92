// The model exports read back: write_statespace_mat / write_statespace_h5 and
// read_statespace (by extension), read_statespace_mat, read_statespace_h5.
//   - a random model with distinct input, output and state counts (a transposed or reshaped matrix
//     cannot pass), with the awkward values spliced in (-0, subnormals, 1e-300, 1e300, pi to the last
//     bit), round-trips through both formats BIT-FOR-BIT, and the two files read back equal;
//   - the .h5 datasets are in the documented row-major h5py layout (dims rows x cols, element (i, j)
//     at i * cols + j), read raw with io::H5Reader; the .mat variables read raw with io::MatReader;
//   - extra scalars (nmeas, ncon of a plant) round-trip in both formats;
//   - a static gain (no states) round-trips, and its response equals D.
// Independent reference: the model written (the values themselves, compared bit for bit); the Python
// readers (h5py, scipy.io) read the design's exports in tests/cli/test_design.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>

#include <unistd.h>

#include "hinflow/control/random.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/matfile.hpp"

using namespace hinflow;
using control::StateSpace;
using Eigen::MatrixXd;
namespace fs = std::filesystem;

namespace {

bool bit_equal(const MatrixXd& a, const MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * std::size_t(a.size())) == 0);
}

void expect_same(const StateSpace& a, const StateSpace& b, const std::string& what) {
  EXPECT_TRUE(bit_equal(a.A, b.A)) << what << ": A";
  EXPECT_TRUE(bit_equal(a.B, b.B)) << what << ": B";
  EXPECT_TRUE(bit_equal(a.C, b.C)) << what << ": C";
  EXPECT_TRUE(bit_equal(a.D, b.D)) << what << ": D";
}

struct TempDir {
  fs::path p;
  TempDir() : p(fs::temp_directory_path() / ("hinflow_control_test_statespace_io_" + std::to_string(::getpid()))) {
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
};

}  // namespace

TEST(StateSpaceFiles, MatAndH5RoundTripBitForBit) {
  const unsigned long long seed = 20240619;
  std::printf("[seed] MatAndH5RoundTripBitForBit: %llu\n", seed);
  std::mt19937_64 rng(seed);
  StateSpace g = control::rss(7, 3, 5, rng);  // 7 states, 3 outputs, 5 inputs
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (long i = 0; i < g.D.size(); ++i) g.D.data()[i] = U(rng);
  g.D(0, 0) = -0.0;
  g.D(0, 1) = std::numeric_limits<double>::denorm_min();
  g.D(1, 2) = 1e-300;
  g.B(6, 4) = 1e300;
  g.C(2, 6) = std::numbers::pi;
  g.A(3, 5) = -std::numeric_limits<double>::min();
  TempDir dir;
  const std::string mat = (dir.p / "G.mat").string(), h5 = (dir.p / "G.h5").string();
  control::write_statespace_mat(mat, g, "[x]\n", {{"nmeas", 2.0}, {"ncon", 4.0}});
  control::write_statespace_h5(h5, g, "[x]\n", {{"nmeas", 2.0}, {"ncon", 4.0}});
  const StateSpace from_mat = control::read_statespace_mat(mat), from_h5 = control::read_statespace_h5(h5);
  expect_same(g, from_mat, ".mat");
  expect_same(g, from_h5, ".h5");
  expect_same(from_mat, control::read_statespace(mat), "read_statespace(.mat)");
  expect_same(from_h5, control::read_statespace(h5), "read_statespace(.h5)");
  EXPECT_TRUE(std::signbit(from_mat.D(0, 0)) && std::signbit(from_h5.D(0, 0)));  // -0 kept
  // the same response (evaluated from what was read; equal bits give equal numbers)
  const std::complex<double> s(0.0, 0.37);
  EXPECT_EQ((g.eval(s) - from_h5.eval(s)).cwiseAbs().maxCoeff(), 0.0);

  // raw layouts: h5 row-major (h5py), dims rows x cols; .mat variables as matrices
  io::H5Reader r(h5);
  io::MatReader m(mat);
  for (const auto& [name, ref] : {std::pair{"A", &g.A}, {"B", &g.B}, {"C", &g.C}, {"D", &g.D}}) {
    const auto dims = r.dims(name);
    ASSERT_EQ(dims.size(), 2u) << name;
    EXPECT_EQ(dims[0], std::size_t(ref->rows())) << name;
    EXPECT_EQ(dims[1], std::size_t(ref->cols())) << name;
    const auto v = r.read(name);
    ASSERT_EQ(v.size(), std::size_t(ref->size())) << name;
    bool same = true;
    for (long i = 0; i < ref->rows(); ++i)
      for (long j = 0; j < ref->cols(); ++j)
        same = same && std::memcmp(&v[std::size_t(i * ref->cols() + j)], &(*ref)(i, j), sizeof(double)) == 0;
    EXPECT_TRUE(same) << name << ": raw values differ from the model (documented layout: row-major)";
    EXPECT_TRUE(bit_equal(m.matrix(name), *ref)) << name;
  }
  EXPECT_EQ(m.scalar("nmeas"), 2.0);
  EXPECT_EQ(m.scalar("ncon"), 4.0);
}

TEST(StateSpaceFiles, StaticGainRoundTrips) {
  MatrixXd d(2, 3);
  d << 1.5, -2.0, 0.25, 1e-12, 0.0, -7.0;
  const StateSpace k = StateSpace::gain(d);
  TempDir dir;
  for (const char* name : {"K.mat", "K.h5"}) {
    const std::string path = (dir.p / name).string();
    if (std::string(name).ends_with(".mat"))
      control::write_statespace_mat(path, k, "");
    else
      control::write_statespace_h5(path, k, "");
    const StateSpace back = control::read_statespace(path);
    EXPECT_EQ(back.states(), 0) << name;
    EXPECT_EQ(back.inputs(), 3) << name;
    EXPECT_EQ(back.outputs(), 2) << name;
    EXPECT_TRUE(bit_equal(back.D, d)) << name;
    EXPECT_EQ((back.eval({0.0, 1.0}).real() - d).cwiseAbs().maxCoeff(), 0.0) << name;
  }
}
