// write_design: the design's files (see design.hpp). Every model is in physical units (the
// measured shear is du/dy at the wall), so that lft(plant, controller) of any two files written
// here gives the closed loop whose norm design.json reports.
#include <filesystem>

#include "hinflow/design/design.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/matfile.hpp"
#include "hinflow/numerics/grid.hpp"

namespace fs = std::filesystem;

namespace hinflow::design {
namespace {

struct ModelFile {
  std::string units, description;
  std::vector<std::pair<std::string, double>> scalars;
};

void write_model(const std::string& base, const control::StateSpace& g, const std::string& toml, const ModelFile& f) {
  {
    io::MatWriter w(base + ".mat");
    w.write("A", g.A);
    w.write("B", g.B);
    w.write("C", g.C);
    w.write("D", g.D);
    for (const auto& [name, v] : f.scalars) w.write(name, v);
    w.write("units", f.units);
    w.write("description", f.description);
    w.provenance(toml);
    w.commit();
  }
  io::H5Writer w(base + ".h5");
  w.write("A", g.A);
  w.write("B", g.B);
  w.write("C", g.C);
  w.write("D", g.D);
  for (const auto& [name, v] : f.scalars) w.write_scalar(name, v);
  w.attr("/", "units", f.units);
  w.attr("/", "description", f.description);
  io::write_provenance(w, toml);
  w.commit();
}

std::vector<double> magnitudes(const control::StateSpace& g, const std::vector<double>& w) {
  std::vector<double> out;
  for (double v : w) out.push_back(std::abs(g.eval({0.0, v})(0, 0)));
  return out;
}

}  // namespace

std::string controller_file_name(const ReducedController& red) {
  // the primary method's controllers by order alone (the main job and the study read them so)
  const bool bare = red.primary && !red.smallest;
  return bare ? "controller_" + std::to_string(red.order)
              : "controller_" + method_label(red) + "_" + std::to_string(red.order);
}

namespace {

// plant, controller and every reduced controller (.mat and .h5)
void write_models(const std::string& d, const DesignResult& r, const std::string& toml) {
  const std::string shear = "measured shear y1 (upstream sensor), y2 (sensors 1..k): du/dy at the lower wall "
                            "(nondimensional, U0/h), physical units";
  ModelFile pf;
  pf.units = shear + "; controls u: pump inputs of eqs. (18)-(19); performance outputs z1 = W2 (y/" +
             std::to_string(r.shear_scale) + "), z2 = W3 u (unit free)";
  pf.description = "generalised plant of Fig. 7: inputs [w1 (k); w2 (one per disturbance model); w3; w4 (k); u (m)], outputs [z1 (k); z2 (m); y1; "
                   "y2 (k)]; close with u = K y (positive feedback): lft(P, K, ncon, nmeas) in Octave/MATLAB";
  pf.scalars = {{"nmeas", r.nmeas}, {"ncon", r.ncon}, {"shear_scale", r.shear_scale}};
  write_model(d + "plant", r.plant, toml, pf);
  ModelFile kf;
  kf.units = "inputs: " + shear + "; outputs: pump inputs u";
  kf.description = "H-infinity controller u = K y (positive feedback), gamma-optimal at the performance level rho";
  kf.scalars = {{"gamma", r.gamma()}};
  write_model(d + "controller", r.controller, toml, kf);
  for (const auto& red : r.reduced) {
    if (!red.error.empty() || red.controller.states() == 0) continue;
    ModelFile f = kf;
    f.description = "reduced controller (" + method_label(red) + ", " + std::to_string(red.order) + " states), u = K y";
    f.scalars = {{"gamma", red.norms.total}};
    write_model(d + controller_file_name(red), to_physical_controller(red.controller, r.shear_scale), toml, f);
  }
}

// data behind Figs. 6 and 8 and the fit
void write_design_data(const std::string& d, const DesignResult& r, const std::string& toml) {
  io::H5Writer w(d + "design_data.h5");
  const auto& om = r.mimo_data.omega;
  w.write("omega", om);
  const auto k = r.mimo_data.data.empty() ? 0 : r.mimo_data.data[0].rows();
  const auto m = r.mimo_data.data.empty() ? 0 : r.mimo_data.data[0].cols();
  std::vector<std::complex<double>> data, fitted;
  for (std::size_t q = 0; q < om.size(); ++q) {
    auto gf = r.fits.fit.model.eval({0.0, om[q]});
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index jj = 0; jj < m; ++jj) {
        data.push_back(r.mimo_data.data[q](i, jj));
        fitted.push_back(gf(i, jj));
      }
  }
  w.write("G_data", data, {om.size(), static_cast<std::size_t>(k), static_cast<std::size_t>(m)});
  w.write("G_fit", fitted, {om.size(), static_cast<std::size_t>(k), static_cast<std::size_t>(m)});
  w.attr("/", "G_units", "shear / shear_scale per pump input (design units)");
  const auto& dist = r.disturbance;
  w.write("F2pi_data", dist.f2pi, {dist.f2pi.size()});
  std::vector<std::complex<double>> ff;
  for (double v : dist.omega) ff.push_back(dist.fit.model.eval({0.0, v})(0, 0));
  w.write("F2pi_fit", ff, {ff.size()});
  const std::vector<double> wl = numerics::decade_grid(-3, 1, 400);
  w.write("weight_omega", wl);
  w.write("w2_mag", magnitudes(r.weights.w2, wl));
  w.write("w3_mag", magnitudes(r.weights.w3, wl));
  w.write("W4_mag", magnitudes(r.weights.W4, wl));
  w.attr("/", "weights", "shapes as used: w2, w3 normalised to 1 at the growth band centre, W4 as printed; "
                         "frequency axis scaled by the band shift");
  io::write_provenance(w, toml);
  w.commit();
}

// closed-loop analysis (Figs. 9-11)
void write_closed_loop(const std::string& d, const DesignResult& r, const std::string& toml) {
  const auto& a = r.analysis;
  io::H5Writer w(d + "closedloop.h5");
  w.write("omega", a.omega);
  w.write("x", a.x);
  w.write("Z_uncontrolled", a.Zu);
  w.write("Z_controlled", a.Zc);
  w.write("U", a.U);
  w.write("sensors", r.geometry.measured());
  w.write("pair_centres", r.geometry.pairs);
  // the probes of design.json "closed_loop_analysis.probes" at every analysis omega
  Eigen::MatrixXd red(static_cast<Eigen::Index>(a.probes.size()), static_cast<Eigen::Index>(a.omega.size()));
  std::vector<double> px, fed;
  std::string names;
  for (std::size_t i = 0; i < a.probes.size(); ++i) {
    for (std::size_t q = 0; q < a.omega.size(); ++q) red(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(q)) = a.probes[i].reduction[q];
    px.push_back(a.probes[i].x);
    fed.push_back(a.probes[i].fed_back ? 1.0 : 0.0);
    names += (i ? ";" : "") + a.probes[i].name;
  }
  if (!a.probes.empty()) {
    w.write("probes/x", px);
    w.write("probes/fed_back", fed);
    w.write("probes/reduction", red);
    w.attr("probes/x", "names", names);
  }
  w.attr("/", "description",
         "shear at x (relative to x0 of pair 1) for a panel-pair disturbance upstream, without and with the "
         "full-order controller; U: pump inputs of the pairs; sensors: [upstream, 1..k]");
  io::write_provenance(w, toml);
  w.commit();
}

}  // namespace

void write_design(const std::string& dir, const DesignResult& r, const std::string& toml) {
  io::ensure_directory(dir);
  const std::string d = (fs::path(dir) / "").string();
  write_models(d, r, toml);
  io::Json j = design_report(r);
  io::add_provenance(j, toml);
  io::write_json(d + "design.json", j);

  write_design_data(d, r, toml);
  write_closed_loop(d, r, toml);
}

}  // namespace hinflow::design
