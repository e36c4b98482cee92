#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/schema.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

namespace hinflow::channel {

FreqRespJob read_freqresp_job(io::Config& cfg) {
  io::SectionReader r(cfg, freqresp_section());  // defaults and ranges: schema.cpp
  FreqRespJob job;
  // absent: the paper's frequencies (not recorded, as the list is implied by the version)
  job.omega = r.has("omega") ? r.numbers("omega", {}) : paper_frequencies();
  job.options.method = parse_method(r.string("method"));
  job.options.threads = r.integer("threads");
  return job;
}

void write_frequency_response(const std::string& path, const FrequencyResponseData& d, const ChannelModel& model,
                              FreqRespMethod method, const std::string& resolved_toml) {
  io::H5Writer w(path);
  w.write("omega", d.omega);
  w.write("x", d.x);
  w.write("G_uz", d.G);
  io::write_provenance(w, resolved_toml);
  w.attr("/", "x0", model.parameters().x0);
  w.attr("/", "re", model.parameters().re);
  w.attr("/", "method", method_name(method));
  w.attr("/G_uz", "description", "G_uz(j omega_k, x_p - x0): pump input u to lower-wall shear, rows omega, columns x");
  std::vector<double> panels;
  for (const auto& p : model.parameters().panels()) {
    panels.push_back(p.begin - model.parameters().x0);
    panels.push_back(p.end - model.parameters().x0);
  }
  w.write("panels", panels, {panels.size() / 2, 2});
  w.attr("/panels", "description", "panel intervals [begin, end] relative to x0");
  w.commit();
}

FrequencyResponseData read_frequency_response(const std::string& path) {
  io::H5Reader r(path);
  for (const char* name : {"omega", "x", "G_uz"})
    if (!r.exists(name)) throw InputError(path + ": no dataset '" + std::string(name) + "' (not a freqresp file?)");
  FrequencyResponseData d;
  d.omega = r.read("omega");
  d.x = r.read("x");
  d.G = r.read_complex_matrix("G_uz");
  return d;
}

DownstreamFit fit_downstream(const std::vector<double>& x, const std::vector<std::complex<double>>& g, double a,
                             double b) {
  if (x.size() != g.size()) throw std::invalid_argument("fit_downstream: x and g differ in length");
  double sx = 0, sxx = 0, sm = 0, sxm = 0, sp = 0, sxp = 0, prev = 0, off = 0;
  int n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double ph = std::arg(g[i]);
    if (i > 0) {  // unwrap
      while (ph + off - prev > M_PI) off -= 2 * M_PI;
      while (ph + off - prev < -M_PI) off += 2 * M_PI;
    }
    prev = ph + off;
    if (x[i] < a || x[i] > b) continue;
    const double lm = std::log(std::abs(g[i]));
    sx += x[i], sxx += x[i] * x[i], sm += lm, sxm += x[i] * lm, sp += prev, sxp += x[i] * prev;
    ++n;
  }
  if (n < 2) throw InputError("fit_downstream: fewer than two points in [a, b]");
  const double den = n * sxx - sx * sx;
  return {std::exp((n * sxm - sx * sm) / den * 2 * M_PI), -(n * sxp - sx * sp) / den};
}

}  // namespace hinflow::channel
