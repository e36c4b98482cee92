// Writes the binary seeds of the .mat fuzz target: fuzz_make_seeds DIR (DIR/mat/*.mat).
// Models of several shapes as hinflow writes them (a controller, a static gain, a plant with
// nmeas/ncon, an empty model, an empty model with 2e9 inputs). Run once; the files are committed under tests/fuzz/corpus/mat.
#include <cstdio>
#include <string>

#include "hinflow/control/statespace.hpp"
#include "hinflow/io/matfile.hpp"

int main(int argc, char** argv) {
  using namespace hinflow;
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds DIR\n");
    return 1;
  }
  const std::string dir = std::string(argv[1]) + "/mat/";
  Eigen::MatrixXd a(3, 3), b(3, 2), c(2, 3), d(2, 2);
  a << -1, 0.5, 0, 0, -2, 0.1, 0.3, 0, -0.5;
  b << 1, 0, 0, 1, 0.5, 0.5;
  c << 1, 0, 1, 0, 1, 0;
  d << 0, 0, 0, 0.1;
  control::write_statespace_mat(dir + "controller.mat", control::StateSpace(a, b, c, d), "[cfd]\nre = 1e4\n");
  control::write_statespace_mat(dir + "gain.mat", control::StateSpace::gain(d), "");
  control::write_statespace_mat(dir + "plant.mat", control::StateSpace(a, b, c, d), "", {{"nmeas", 1.0}, {"ncon", 1.0}});
  // A, B, C, D only, no provenance: what a user's tool might write
  auto bare = [&](const std::string& name, Eigen::Index inputs) {
    io::MatWriter w(dir + name);
    w.write("A", Eigen::MatrixXd(0, 0));
    w.write("B", Eigen::MatrixXd(0, inputs));
    w.write("C", Eigen::MatrixXd(0, 0));
    w.write("D", Eigen::MatrixXd(0, inputs));
    w.commit();
  };
  bare("empty.mat", 0);
  // No states, no outputs and 2e9 inputs: no data at all, yet Eigen's allFinite walked the
  // 2e9 empty columns one by one (42 s under the sanitizers; the fuzzer's first hang, CI of
  // ceb272a). Kept as a seed so that the 10 s hang limit catches it again.
  bare("wide_empty.mat", 2000000000);
  std::printf("wrote %s{controller,gain,plant,empty,wide_empty}.mat\n", dir.c_str());
  return 0;
}
