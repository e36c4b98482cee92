#include "hinflow/control/statespace.hpp"

#include <cmath>
#include <stdexcept>

#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/matfile.hpp"

namespace hinflow::control {

StateSpace::StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d)
    : A(std::move(a)), B(std::move(b)), C(std::move(c)), D(std::move(d)) {
  check();
}

StateSpace StateSpace::gain(const Eigen::MatrixXd& d) {
  return StateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, d.cols()), Eigen::MatrixXd(d.rows(), 0), d);
}

void StateSpace::check() const {
  const auto n = A.rows();
  if (A.cols() != n || B.rows() != n || C.cols() != n || D.rows() != C.rows() || D.cols() != B.cols())
    throw std::invalid_argument("StateSpace: inconsistent sizes A " + std::to_string(A.rows()) + "x" +
                                std::to_string(A.cols()) + ", B " + std::to_string(B.rows()) + "x" +
                                std::to_string(B.cols()) + ", C " + std::to_string(C.rows()) + "x" +
                                std::to_string(C.cols()) + ", D " + std::to_string(D.rows()) + "x" +
                                std::to_string(D.cols()));
}

Eigen::MatrixXcd StateSpace::eval(std::complex<double> s) const {
  const auto n = A.rows();
  Eigen::MatrixXcd G = D.cast<std::complex<double>>();
  if (n == 0) return G;
  Eigen::MatrixXcd M = -A.cast<std::complex<double>>();
  M.diagonal().array() += s;
  G += C.cast<std::complex<double>>() * M.partialPivLu().solve(B.cast<std::complex<double>>());
  return G;
}

FrequencyResponse FrequencyResponse::of(const StateSpace& g, const std::vector<double>& omega) {
  FrequencyResponse f;
  f.omega = omega;
  f.data.reserve(omega.size());
  for (double w : omega) f.data.push_back(g.eval({0.0, w}));
  return f;
}

namespace {

// Shapes consistent and every entry finite, or InputError naming the file.
StateSpace checked(StateSpace g, const std::string& path) {
  // MATLAB stores an empty A as 0x0; normalise empty B/C shapes.
  if (g.A.size() == 0) {
    g.A.resize(0, 0);
    g.B.resize(0, g.D.cols());
    g.C.resize(g.D.rows(), 0);
  }
  try {
    g.check();
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what());
  }
  // x * 0 is 0 for a finite x and NaN otherwise, so the sum is finite exactly when every entry
  // is: one branch-free pass (allFinite compares every entry twice, which the fuzzer's coverage
  // instrumentation made the slowest part of reading a 3000-state model).
  for (auto [name, m] : {std::pair{"A", &g.A}, {"B", &g.B}, {"C", &g.C}, {"D", &g.D}})
    if (!std::isfinite((m->array() * 0.0).sum())) throw InputError(path + ": " + std::string(name) + " has entries that are not finite numbers");
  return g;
}

}  // namespace

StateSpace read_statespace_mat(const std::string& path) {
  io::MatReader r(path);
  StateSpace g;
  g.A = r.matrix("A");
  g.B = r.matrix("B");
  g.C = r.matrix("C");
  g.D = r.matrix("D");
  return checked(std::move(g), path);
}

StateSpace read_statespace_h5(const std::string& path) {
  io::H5Reader r(path);
  StateSpace g;
  g.A = r.read_matrix("A");
  g.B = r.read_matrix("B");
  g.C = r.read_matrix("C");
  g.D = r.read_matrix("D");
  return checked(std::move(g), path);
}

StateSpace read_statespace(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  return ext == ".h5" || ext == ".hdf5" ? read_statespace_h5(path) : read_statespace_mat(path);
}

void write_statespace_mat(const std::string& path, const StateSpace& g, const std::string& resolved_toml,
                          const std::vector<std::pair<std::string, double>>& extra) {
  io::MatWriter w(path);
  w.write("A", g.A);
  w.write("B", g.B);
  w.write("C", g.C);
  w.write("D", g.D);
  for (const auto& [name, v] : extra) w.write(name, v);
  w.provenance(resolved_toml);
  w.commit();
}

void write_statespace_h5(const std::string& path, const StateSpace& g, const std::string& resolved_toml,
                         const std::vector<std::pair<std::string, double>>& extra) {
  io::H5Writer w(path);
  w.write("A", g.A);
  w.write("B", g.B);
  w.write("C", g.C);
  w.write("D", g.D);
  for (const auto& [name, v] : extra) w.attr("/", name, v);
  io::write_provenance(w, resolved_toml);
  w.commit();
}

}  // namespace hinflow::control
