#include <filesystem>

#include "hinflow/design/design.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"

namespace fs = std::filesystem;

namespace hinflow::design {
namespace {

void write_model(const std::string& base, const control::StateSpace& g, const std::string& toml,
                 const std::vector<std::pair<std::string, double>>& extra) {
  control::write_statespace_mat(base + ".mat", g, toml, extra);
  io::H5Writer w(base + ".h5");
  w.write("A", g.A);
  w.write("B", g.B);
  w.write("C", g.C);
  w.write("D", g.D);
  for (const auto& [name, v] : extra) w.write_scalar(name, v);
  io::write_provenance(w, toml);
  w.commit();
}

std::vector<double> magnitudes(const control::StateSpace& g, const std::vector<double>& w) {
  std::vector<double> out;
  for (double v : w) out.push_back(std::abs(g.eval({0.0, v})(0, 0)));
  return out;
}

}  // namespace

void write_design(const std::string& dir, const DesignResult& r, const std::string& toml) {
  io::ensure_directory(dir);
  const std::string d = (fs::path(dir) / "").string();
  write_model(d + "plant", r.plant, toml, {{"nmeas", r.nmeas}, {"ncon", r.ncon}});
  write_model(d + "controller", r.controller, toml, {});
  for (const auto& g : r.reduced)
    if (g.states() > 0) write_model(d + "controller_" + std::to_string(g.states()), g, toml, {});
  io::Json j = r.report;
  io::add_provenance(j, toml);
  io::write_json(d + "design.json", j);

  // data behind Figs. 6 and 8 and the fit
  {
    io::H5Writer w(d + "design_data.h5");
    const auto& om = r.mimo_data.omega;
    w.write("omega", om);
    const auto k = r.mimo_data.data.empty() ? 0 : r.mimo_data.data[0].rows();
    const auto m = r.mimo_data.data.empty() ? 0 : r.mimo_data.data[0].cols();
    std::vector<std::complex<double>> data, fitted;
    for (std::size_t q = 0; q < om.size(); ++q) {
      auto gf = r.fit.eval({0.0, om[q]});
      for (Eigen::Index i = 0; i < k; ++i)
        for (Eigen::Index jj = 0; jj < m; ++jj) {
          data.push_back(r.mimo_data.data[q](i, jj));
          fitted.push_back(gf(i, jj));
        }
    }
    w.write("G_data", data, {om.size(), static_cast<std::size_t>(k), static_cast<std::size_t>(m)});
    w.write("G_fit", fitted, {om.size(), static_cast<std::size_t>(k), static_cast<std::size_t>(m)});
    w.write("F2pi_data", r.f2pi_data, {r.f2pi_data.size()});
    std::vector<std::complex<double>> ff;
    for (double v : r.f2pi_omega) ff.push_back(r.f2pi_fit.eval({0.0, v})(0, 0));
    w.write("F2pi_fit", ff, {ff.size()});
    std::vector<double> wl;
    for (int i = 0; i < 400; ++i) wl.push_back(std::pow(10.0, -3 + 4.0 * i / 399));
    w.write("weight_omega", wl);
    w.write("w2_mag", magnitudes(weight_w2(r.report["weights"]["w2_gain"].get<double>()), wl));
    w.write("w3_mag", magnitudes(weight_w3(), wl));
    w.write("W4_mag", magnitudes(weight_W4(), wl));
    io::write_provenance(w, toml);
    w.commit();
  }
  // closed-loop analysis (Figs. 9–11)
  {
    io::H5Writer w(d + "closedloop.h5");
    w.write("omega", r.analysis_omega);
    w.write("x", r.analysis_x);
    w.write("Z_uncontrolled", r.Zu);
    w.write("Z_controlled", r.Zc);
    w.write("U", r.U);
    w.write("sensors", r.sensors);
    w.write("pair_centres", r.panel_centres);
    w.attr("/", "description",
           "shear at x (relative to x0 of pair 1) for a panel-pair disturbance upstream, without and with the "
           "full-order controller; U: pump inputs of the pairs; sensors: [upstream, 1..k]");
    io::write_provenance(w, toml);
    w.commit();
  }
}

}  // namespace hinflow::design
