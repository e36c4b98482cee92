// The linear closed-loop analysis of N control blocks cascaded along the channel. See cascade.hpp.
#include "hinflow/design/cascade.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "hinflow/design/schema.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"

namespace hinflow::design {

using Eigen::MatrixXcd;
using Eigen::VectorXcd;
using cd = std::complex<double>;

namespace {

std::string pi_text(double x) { return number_text(x / M_PI, 6) + "pi"; }

std::string block_text(std::size_t b, double shift) {
  return "block " + std::to_string(b + 1) + " (shift " + pi_text(shift) + ")";
}

/// The panels of a pair relative to its x0: [first panel's begin, last panel's end].
std::pair<double, double> panel_span(const channel::ModelParameters& chan) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& iv : chan.panels()) {
    lo = std::min(lo, iv.begin - chan.x0);
    hi = std::max(hi, iv.end - chan.x0);
  }
  return {lo, hi};
}

std::size_t nearest(const std::vector<double>& v, double t) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::abs(v[i] - t) < std::abs(v[best] - t)) best = i;
  return best;
}

/// The reductions |zu| / |zc| over the analysis frequencies at one x.
CascadeReduction reduction_at(const std::vector<double>& wa, const VectorXcd& zu, const VectorXcd& zc, double x,
                              const GrowthBand& band) {
  CascadeReduction r;
  r.x = x;
  const auto i22 = static_cast<Eigen::Index>(nearest(wa, kReferenceOmega));
  const auto ipk = static_cast<Eigen::Index>(nearest(wa, band.peak));
  r.at_reference = std::abs(zu(i22)) / std::abs(zc(i22));
  r.at_peak = std::abs(zu(ipk)) / std::abs(zc(ipk));
  const BandReduction b = band_reduction(wa, zu, zc, band);
  r.worst = b.worst;
  r.worst_omega = b.worst_omega;
  r.band_rms = b.band_rms;
  return r;
}

io::Json reduction_json(const CascadeReduction& r) {
  io::Json j;
  j["x"] = r.x;
  j["x_over_pi"] = r.x / M_PI;
  j["at_0.22"] = r.at_reference;
  j["at_growth_peak"] = r.at_peak;
  j["worst_in_band"] = r.worst;
  j["worst_omega"] = r.worst_omega;
  j["band_rms"] = r.band_rms;
  return j;
}

}  // namespace

// ---- configuration and checks -------------------------------------------------------------------

std::pair<double, double> block_extent(const channel::ModelParameters& chan, const Geometry& g, double shift) {
  const auto [plo, phi] = panel_span(chan);
  return {std::min(g.upstream, g.pairs.front() + plo) + shift, std::max(g.sensors.back(), g.pairs.back() + phi) + shift};
}

void check_cascade_geometry(const channel::ModelParameters& chan, const Geometry& g, const DesignParameters& p,
                            const std::vector<double>& shifts, double x_end) {
  if (shifts.empty()) throw InputError("cascade.shifts: at least one block");
  const double step = chan.delta * chan.sample_every;
  for (std::size_t b = 0; b < shifts.size(); ++b) {
    const double n = shifts[b] / step;
    if (std::abs(n - std::round(n)) > 1e-6)
      throw InputError("cascade.shifts: " + block_text(b, shifts[b]) + " is not a multiple of the output step 5 "
                       "channel.delta = " + pi_text(step) + " (the sensors and pairs must stay on the output grid)");
    if (b > 0 && !(shifts[b] > shifts[b - 1]))
      throw InputError("cascade.shifts: " + block_text(b, shifts[b]) + " is not downstream of block " +
                       std::to_string(b) + " (shift " + pi_text(shifts[b - 1]) + "): shifts must be strictly increasing");
  }
  const auto [plo, phi] = panel_span(chan);
  const auto first = block_extent(chan, g, shifts.front());
  if (!(p.disturbance_pair + phi < first.first - 1e-9))
    throw InputError("cascade.shifts: " + block_text(0, shifts.front()) + " begins at x - x0 = " + pi_text(first.first) +
                     ", not downstream of the disturbing pair (design.analysis.disturbance_pair = " +
                     pi_text(p.disturbance_pair) + ", its panels end at " + pi_text(p.disturbance_pair + phi) + ")");
  for (std::size_t b = 1; b < shifts.size(); ++b) {
    const auto prev = block_extent(chan, g, shifts[b - 1]), cur = block_extent(chan, g, shifts[b]);
    if (!(cur.first > prev.second + 1e-9))
      throw InputError("cascade.shifts: " + block_text(b, shifts[b]) + " overlaps block " + std::to_string(b) +
                       ": it spans [" + pi_text(cur.first) + ", " + pi_text(cur.second) + "], block " +
                       std::to_string(b) + " [" + pi_text(prev.first) + ", " + pi_text(prev.second) +
                       "] (x - x0 of the design's pair 1; a block spans its upstream sensor or first panel to its "
                       "last sensor or last panel, " + pi_text(cur.second - cur.first) +
                       "): shift it by more than that");
  }
  const auto last = block_extent(chan, g, shifts.back());
  if (!(x_end > last.second + 1e-9))
    throw InputError("cascade.x_end: " + pi_text(x_end) + " is not past the last block: " +
                     block_text(shifts.size() - 1, shifts.back()) + " ends at x - x0 = " + pi_text(last.second));
}

void check_cascade(const channel::ModelParameters& chan, const Geometry& g, const DesignParameters& p,
                   const std::vector<CascadeBlock>& blocks, double x_end) {
  std::vector<double> shifts;
  for (const auto& b : blocks) shifts.push_back(b.shift);
  check_cascade_geometry(chan, g, p, shifts, x_end);
  const int k = static_cast<int>(g.sensors.size()), m = static_cast<int>(g.pairs.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const auto& K = blocks[b].K;
    if (K.inputs() != k + 1 || K.outputs() != m)
      throw InputError("cascade.controllers: " + block_text(b, blocks[b].shift) + ", controller '" + blocks[b].name +
                       "': " + std::to_string(K.inputs()) + " inputs and " + std::to_string(K.outputs()) +
                       " outputs, the design's block needs k + 1 = " + std::to_string(k + 1) +
                       " inputs ([upstream, sensors 1..k]) and m = " + std::to_string(m) + " outputs (the pumps)");
  }
}

CascadeParameters read_cascade_parameters(io::Config& cfg, const channel::ModelParameters& chan,
                                          const DesignParameters& p) {
  io::SectionReader r(cfg, cascade_section());  // types, defaults: schema.cpp
  CascadeParameters c;
  c.shifts = read_lengths(r, "shifts");
  c.controllers = r.strings("controllers");
  if (c.controllers.size() != 1 && c.controllers.size() != c.shifts.size())
    r.invalid("controllers", "one file for every block or one per block (" + std::to_string(c.shifts.size()) +
                                 " shifts), got " + std::to_string(c.controllers.size()));
  const Geometry g = design_geometry(p);
  c.x_end = r.number("x_end", g.sensors.back() + c.shifts.back() + p.analysis_downstream);
  check_cascade_geometry(chan, g, p, c.shifts, c.x_end);
  return c;
}

std::vector<CascadeBlock> load_cascade_blocks(const CascadeParameters& c) {
  std::vector<CascadeBlock> out;
  for (std::size_t b = 0; b < c.shifts.size(); ++b) {
    const std::string& file = c.controller(b);
    try {
      out.push_back({c.shifts[b], control::read_statespace(file), file});
    } catch (const InputError& e) {
      throw InputError("cascade.controllers: " + block_text(b, c.shifts[b]) + ": " + e.what());
    }
  }
  return out;
}

// ---- the analysis ---------------------------------------------------------------------------------

PairResponse cascade_response(const channel::ModelParameters& chan, const Geometry& g, const DesignParameters& p,
                              const std::vector<CascadeBlock>& blocks, double x_end, bool progress) {
  // sources: every pair and the disturbing pair; targets: every sensor and the x range
  double s_lo = p.disturbance_pair, s_hi = p.disturbance_pair;
  double t_lo = g.analysis_lo + blocks.front().shift, t_hi = x_end;
  for (const auto& b : blocks) {
    for (double x0 : g.pairs) s_lo = std::min(s_lo, x0 + b.shift), s_hi = std::max(s_hi, x0 + b.shift);
    for (double y : g.measured()) t_lo = std::min(t_lo, y + b.shift), t_hi = std::max(t_hi, y + b.shift);
  }
  Geometry wide = g;
  wide.xi_lo = t_lo - s_hi;
  wide.xi_hi = t_hi - s_lo;
  return analysis_response(chan, wide, p, progress);
}

CascadeAnalysis cascade_analysis(const PairResponse& pa, const channel::ModelParameters& chan, const Geometry& g,
                                 const DesignParameters& p, const std::vector<CascadeBlock>& blocks,
                                 const GrowthBand& band, double x_end) {
  check_cascade(chan, g, p, blocks, x_end);
  CascadeAnalysis r;
  const auto& wa = pa.data.omega;
  const int N = static_cast<int>(blocks.size()), m = static_cast<int>(g.pairs.size());
  const int ny = static_cast<int>(g.sensors.size()) + 1;
  const double lo = g.analysis_lo + blocks.front().shift;
  for (double x = std::ceil(lo / pa.step) * pa.step; x <= x_end + 1e-9; x += pa.step) r.x.push_back(x);
  const int nx = static_cast<int>(r.x.size()), nw = static_cast<int>(wa.size());
  r.omega = wa;
  r.x_end = r.x.back();
  r.band = band;
  r.disturbance_pair = p.disturbance_pair;
  r.Zu.resize(nw, nx);
  r.Zc_prefix.assign(static_cast<std::size_t>(N), MatrixXcd(nw, nx));
  r.Zc_alone_end.resize(nw, N);
  // positions relative to x0 of the design's pair 1: measurements [upstream, 1..k] and pairs, block by block
  std::vector<double> ys, xp;
  for (const auto& b : blocks) {
    for (double y : g.measured()) ys.push_back(y + b.shift);
    for (double x0 : g.pairs) xp.push_back(x0 + b.shift);
  }
  const int NY = N * ny, NU = N * m;
  for (int q = 0; q < nw; ++q) {
    const double w = wa[static_cast<std::size_t>(q)];
    MatrixXcd Gy(NY, NU);  // every pair -> every sensor: the upstream influence between blocks included
    VectorXcd dy(NY);
    for (int i = 0; i < NY; ++i) {
      dy(i) = pa.at(q, ys[static_cast<std::size_t>(i)] - p.disturbance_pair);
      for (int j = 0; j < NU; ++j) Gy(i, j) = pa.at(q, ys[static_cast<std::size_t>(i)] - xp[static_cast<std::size_t>(j)]);
    }
    MatrixXcd Gx(nx, NU);  // every pair -> the shear along x
    VectorXcd d(nx);
    for (int i = 0; i < nx; ++i) {
      d(i) = pa.at(q, r.x[static_cast<std::size_t>(i)] - p.disturbance_pair);
      for (int j = 0; j < NU; ++j) Gx(i, j) = pa.at(q, r.x[static_cast<std::size_t>(i)] - xp[static_cast<std::size_t>(j)]);
    }
    r.Zu.row(q) = d.transpose();
    std::vector<MatrixXcd> Kq;
    for (const auto& b : blocks) Kq.push_back(b.K.eval({0.0, w}));
    // the loop of blocks [b0, b1): u = (I - K G_y)^{-1} K d_y with K = blkdiag(K_b0, .., K_b1-1)
    auto solve = [&](int b0, int b1) {
      const int nb = b1 - b0;
      MatrixXcd K = MatrixXcd::Zero(nb * m, nb * ny);
      for (int b = b0; b < b1; ++b) K.block((b - b0) * m, (b - b0) * ny, m, ny) = Kq[static_cast<std::size_t>(b)];
      const MatrixXcd G = Gy.block(b0 * ny, b0 * m, nb * ny, nb * m);
      const VectorXcd u = (MatrixXcd::Identity(nb * m, nb * m) - K * G).partialPivLu().solve(K * dy.segment(b0 * ny, nb * ny));
      return u;
    };
    for (int n = 1; n <= N; ++n) {
      const VectorXcd u = solve(0, n);
      r.Zc_prefix[static_cast<std::size_t>(n - 1)].row(q) = (d + Gx.leftCols(n * m) * u).transpose();
    }
    for (int b = 0; b < N; ++b) {
      const VectorXcd u = solve(b, b + 1);
      r.Zc_alone_end(q, b) = d(nx - 1) + (Gx.block(nx - 1, b * m, 1, m) * u)(0, 0);
    }
  }
  r.Zc = r.Zc_prefix.back();
  // reductions: per block at its last sensor + analysis_downstream, per prefix and alone at x_end
  const auto iend = static_cast<Eigen::Index>(nx - 1);
  for (int n = 0; n < N; ++n)
    r.prefix_end.push_back(reduction_at(wa, r.Zu.col(iend), r.Zc_prefix[static_cast<std::size_t>(n)].col(iend), r.x_end, band));
  r.total = r.prefix_end.back();
  for (int b = 0; b < N; ++b) {
    CascadeBlockResult br;
    const auto& blk = blocks[static_cast<std::size_t>(b)];
    br.name = blk.name;
    br.shift = blk.shift;
    std::tie(br.extent_lo, br.extent_hi) = block_extent(chan, g, blk.shift);
    const double xd = std::min(g.sensors.back() + blk.shift + p.analysis_downstream, r.x_end);
    const auto id = static_cast<Eigen::Index>(nearest(r.x, xd));
    br.downstream = reduction_at(wa, r.Zu.col(id), r.Zc.col(id), r.x[static_cast<std::size_t>(id)], band);
    br.alone_at_end = reduction_at(wa, r.Zu.col(iend), r.Zc_alone_end.col(b), r.x_end, band);
    r.blocks.push_back(br);
  }
  // the coupling: R_cascade / prod_n R_n(alone) at x_end
  auto& c = r.coupling;
  for (int q = 0; q < nw; ++q) {
    const double au = std::abs(r.Zu(q, iend));
    double ratio = au / std::abs(r.Zc(q, iend));
    for (int b = 0; b < N; ++b) ratio /= au / std::abs(r.Zc_alone_end(q, b));
    c.ratio.push_back(ratio);
    const double w = wa[static_cast<std::size_t>(q)];
    if (w >= band.lo && w <= band.hi && std::abs(std::log10(ratio)) >= c.max_log10) {
      c.max_log10 = std::abs(std::log10(ratio));
      c.omega_of_max = w;
    }
  }
  c.at_reference = c.ratio[nearest(wa, kReferenceOmega)];
  return r;
}

CascadeAnalysis cascade_analysis(const channel::ModelParameters& chan, const Geometry& g, const DesignParameters& p,
                                 const std::vector<CascadeBlock>& blocks, const GrowthBand& band, double x_end,
                                 bool progress) {
  check_cascade(chan, g, p, blocks, x_end);  // before the responses are computed
  const PairResponse pa = cascade_response(chan, g, p, blocks, x_end, progress);
  return cascade_analysis(pa, chan, g, p, blocks, band, x_end);
}

GrowthBand design_growth_band(const channel::ModelParameters& chan, const DesignParameters& p,
                              const std::vector<double>& omega, bool progress) {
  const Geometry g = design_geometry(p);  // the offsets of stage 1, so that the band is design.json's
  return disturbance_model(pair_response(chan, g.xi_lo, g.xi_hi, omega, progress), p, omega).band();
}

// ---- output ---------------------------------------------------------------------------------------

io::Json cascade_report(const CascadeAnalysis& a) {
  io::Json J;
  J["x_end"] = a.x_end;
  J["x_end_over_pi"] = a.x_end / M_PI;
  J["disturbance_pair"] = a.disturbance_pair;
  J["growth_band"] = {{"lo", a.band.lo}, {"hi", a.band.hi}, {"peak", a.band.peak}};
  J["omega_range"] = {a.omega.front(), a.omega.back()};
  io::Json shifts = io::Json::array(), files = io::Json::array(), blocks = io::Json::array();
  for (const auto& b : a.blocks) {
    shifts.push_back(b.shift);
    files.push_back(b.name);
    io::Json j;
    j["controller"] = b.name;
    j["shift"] = b.shift;
    j["shift_over_pi"] = b.shift / M_PI;
    j["extent"] = {b.extent_lo, b.extent_hi};
    j["downstream"] = reduction_json(b.downstream);
    j["alone_at_x_end"] = reduction_json(b.alone_at_end);
    blocks.push_back(j);
  }
  J["shifts"] = shifts;
  J["controllers"] = files;
  J["blocks"] = blocks;
  io::Json prefixes = io::Json::array();
  for (std::size_t n = 0; n < a.prefix_end.size(); ++n) {
    io::Json j = reduction_json(a.prefix_end[n]);
    j["blocks"] = n + 1;
    prefixes.push_back(j);
  }
  J["prefixes_at_x_end"] = prefixes;
  J["total"] = reduction_json(a.total);
  double prod = 1;
  for (const auto& b : a.blocks) prod *= b.alone_at_end.at_reference;
  J["coupling"] = {{"definition", "R_cascade / prod_n R_n(alone) at x_end, R = |Zu| / |Zc|"},
                   {"at_0.22", a.coupling.at_reference},
                   {"max_abs_log10_in_band", a.coupling.max_log10},
                   {"omega_of_max", a.coupling.omega_of_max},
                   {"product_of_alone_at_0.22", prod}};
  J["files"] = {{"fields", "cascade.h5"}};
  return J;
}

void write_cascade(const std::string& dir, const CascadeAnalysis& a, const std::string& toml) {
  namespace fs = std::filesystem;
  io::ensure_directory(dir);
  const std::string d = (fs::path(dir) / "").string();
  {
    io::H5Writer w(d + "cascade.h5");
    w.write("omega", a.omega);
    w.write("x", a.x);
    w.write("Z_uncontrolled", a.Zu);
    w.write("Z_controlled", a.Zc);
    const std::size_t N = a.Zc_prefix.size(), nw = a.omega.size(), nx = a.x.size();
    std::vector<cd> pre;
    pre.reserve(N * nw * nx);
    for (const auto& Z : a.Zc_prefix)
      for (std::size_t q = 0; q < nw; ++q)
        for (std::size_t i = 0; i < nx; ++i) pre.push_back(Z(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(i)));
    w.write("Z_controlled_prefix", pre, {N, nw, nx});
    w.write("Z_alone_x_end", a.Zc_alone_end);
    std::vector<double> shifts, lo, hi;
    for (const auto& b : a.blocks) shifts.push_back(b.shift), lo.push_back(b.extent_lo), hi.push_back(b.extent_hi);
    w.write("shifts", shifts);
    w.write("extent_lo", lo);
    w.write("extent_hi", hi);
    w.write("coupling_ratio", a.coupling.ratio);
    w.write_scalar("x_end", a.x_end);
    w.write("growth_band", std::vector<double>{a.band.lo, a.band.hi, a.band.peak});
    w.attr("/", "description",
           "shear at x (relative to x0 of the design's pair 1) for a panel-pair disturbance upstream, without "
           "control (Z_uncontrolled, omega x x), with every block in one coupled loop (Z_controlled) and with blocks "
           "1..n only (Z_controlled_prefix[n-1]); Z_alone_x_end: each block alone, the shear at x_end (omega x "
           "block); coupling_ratio: R_cascade / prod R_alone at x_end per omega");
    io::write_provenance(w, toml);
    w.commit();
  }
  io::Json j = cascade_report(a);
  io::add_provenance(j, toml);
  io::write_json(d + "cascade.json", j);
}

}  // namespace hinflow::design
