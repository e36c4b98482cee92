#pragma once
// hinflow::design — the linear closed-loop analysis of N control blocks cascaded along the channel.
//
// Purpose
//   A block is one copy of the design's geometry (upstream sensor, m panel pairs, k sensors;
//   Geometry, positions relative to x0 of pair 1) shifted by `shift` along x, with its own
//   physical-unit controller K (u = K y, inputs [upstream sensor, sensors 1..k], outputs the m
//   pumps: the controller.mat that `hinflow design` writes). cascade_analysis solves, at each
//   analysis frequency, the loop of ALL blocks at once: y = every block's measurements stacked,
//   u = every pump, K = blkdiag(K_1, .., K_N), u = (I - K G_y)^{-1} K d_y, where G_y holds the
//   exact responses from every pair to every sensor, so that the upstream influence of block
//   n+1's panels on block n's sensors is in the loop. The shear is z(x) = d(x) + sum_j G(x - x0_j) u_j
//   over every pair (stage 9 of stages.hpp, for N blocks). The same solve restricted to blocks
//   1..n gives the shear of each prefix (1, 2, .., N blocks on one plot), and restricted to
//   block n alone the single-block loop at its place.
// Method
//   Far apart, the blocks act on a travelling Tollmien-Schlichting wave: past block n the
//   controlled shear is, up to decaying (non-TS) parts, the incoming wave scaled by a complex
//   factor, and block n+1 acts on that scaled wave linearly, so the reductions at x_end
//   multiply: R_cascade = prod_n R_n(alone). What breaks the product is the coupling: the
//   upstream influence of the later blocks' panels on the earlier blocks' sensors and the
//   evanescent parts of a block's field that reach the next block; both decay with the
//   spacing. The analysis computes it as R_cascade / prod_n R_n(alone) at x_end, per frequency
//   (CascadeCoupling).
// Errors (InputError, each naming the key and the block)
//   cascade.shifts: not strictly increasing; not a multiple of the output step (5 channel.delta);
//     two blocks overlapping (block extent [min(upstream sensor, first pair's first panel),
//     max(last sensor, last pair's last panel)]); block 1 not downstream of the disturbing pair.
//     The first shift may be any value (0: block 1 is the design's own geometry).
//   cascade.controllers: a controller whose inputs != k + 1 or outputs != m (names the file);
//     neither one file nor one per block.
//   cascade.x_end: not past the last block's extent.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Section III-B (Figs. 9-11) and the
//   conclusion's suggestion of independent blocks cascaded along the channel.
#include <string>
#include <vector>

#include "hinflow/design/design.hpp"
#include "hinflow/io/config.hpp"

namespace hinflow::design {

struct CascadeBlock {
  double shift = 0;          ///< along x, relative to the design geometry (x0 of its pair 1)
  control::StateSpace K;     ///< physical units: [upstream, sensors 1..k] -> m pump inputs
  std::string name;          ///< for messages and cascade.json (the controller file)
};

/// [cascade] of the configuration (keys: schema.cpp, cascade_section()).
struct CascadeParameters {
  std::vector<double> shifts = {0.0};
  std::vector<std::string> controllers = {"results/design/controller.mat"};  ///< one, or one per block
  double x_end = 0;          ///< as read: the default is the last block's last sensor + design.analysis.downstream
  /// The controller file of block b (0-based).
  const std::string& controller(std::size_t b) const { return controllers.size() == 1 ? controllers[0] : controllers[b]; }
};
/// Reads [cascade]; checks the geometry of the blocks (check_cascade_geometry). InputError naming
/// the key and the block.
CascadeParameters read_cascade_parameters(io::Config& cfg, const channel::ModelParameters& channel,
                                          const DesignParameters& p);

/// One block per shift, its controller read from its file (control::read_statespace); InputError
/// naming the block when a file cannot be read.
std::vector<CascadeBlock> load_cascade_blocks(const CascadeParameters& c);

/// [extent_lo, extent_hi] of a block at `shift` (relative to x0 of the design's pair 1): from
/// min(upstream sensor, first pair's first panel) to max(last sensor, last pair's last panel).
std::pair<double, double> block_extent(const channel::ModelParameters& channel, const Geometry& g, double shift);

/// The checks of the header's Errors on shifts and x_end (not the controllers).
void check_cascade_geometry(const channel::ModelParameters& channel, const Geometry& g, const DesignParameters& p,
                            const std::vector<double>& shifts, double x_end);
/// check_cascade_geometry and the controllers' channel counts.
void check_cascade(const channel::ModelParameters& channel, const Geometry& g, const DesignParameters& p,
                   const std::vector<CascadeBlock>& blocks, double x_end);

/// The reductions |Zu| / |Zc| at one x over the analysis frequencies.
struct CascadeReduction {
  double x = 0;              ///< relative to x0 of the design's pair 1 (on the output grid)
  double at_reference = 0;   ///< at kReferenceOmega (0.22)
  double at_peak = 0;        ///< at the analysis frequency nearest the growth-band peak
  double worst = 0;          ///< smallest over [band.lo, band.hi]
  double worst_omega = 0;
  double band_rms = 0;       ///< sqrt(int |Zu|^2 / int |Zc|^2) over the growth band (band_integral)
};

/// R_cascade / prod_n R_n(alone) at x_end (R = |Zu| / |Zc|): 1 when the blocks do not interact.
struct CascadeCoupling {
  std::vector<double> ratio;    ///< per analysis omega
  double at_reference = 0;      ///< the ratio at 0.22
  double max_log10 = 0;         ///< max |log10 ratio| over the growth band
  double omega_of_max = 0;
};

struct CascadeBlockResult {
  std::string name;
  double shift = 0;
  double extent_lo = 0, extent_hi = 0;
  /// The whole cascade's reduction at this block's last sensor + design.analysis.downstream
  /// (clipped to x_end): what the blocks 1..N together achieve there.
  CascadeReduction downstream;
  CascadeReduction alone_at_end;  ///< this block alone (single-block loop at its place), at x_end
};

struct CascadeAnalysis {
  std::vector<double> omega, x;        ///< x from block 1's analysis_lo to x_end, multiples of the output step
  Eigen::MatrixXcd Zu, Zc;             ///< uncontrolled / controlled (all blocks) shear, omega x x
  std::vector<Eigen::MatrixXcd> Zc_prefix;  ///< [n - 1]: blocks 1..n only (Zc_prefix.back() == Zc)
  Eigen::MatrixXcd Zc_alone_end;       ///< omega x N: block n alone, the shear at x_end
  double x_end = 0;                    ///< the last point of x
  std::vector<CascadeBlockResult> blocks;
  std::vector<CascadeReduction> prefix_end;  ///< [n - 1]: blocks 1..n, at x_end
  CascadeReduction total;              ///< all blocks at x_end (prefix_end.back())
  CascadeCoupling coupling;
  GrowthBand band;
  double disturbance_pair = 0;
};

/// The pair response covering every offset cascade_analysis needs (all blocks' sensors and pairs,
/// the disturbing pair, x up to x_end) on the analysis frequencies (analysis_response's).
PairResponse cascade_response(const channel::ModelParameters& channel, const Geometry& g, const DesignParameters& p,
                              const std::vector<CascadeBlock>& blocks, double x_end, bool progress);

/// Purpose  The coupled loop of N blocks (header), with the disturbing pair at p.disturbance_pair.
/// Arguments pair: a response covering the offsets (cascade_response); band: the growth band the
///          reductions are measured over (design_growth_band, or DisturbanceModel::band()).
/// Errors   as check_cascade; InputError when an offset is outside `pair`.
CascadeAnalysis cascade_analysis(const PairResponse& pair, const channel::ModelParameters& channel, const Geometry& g,
                                 const DesignParameters& p, const std::vector<CascadeBlock>& blocks,
                                 const GrowthBand& band, double x_end);
/// The same with its own pair response (cascade_response).
CascadeAnalysis cascade_analysis(const channel::ModelParameters& channel, const Geometry& g, const DesignParameters& p,
                                 const std::vector<CascadeBlock>& blocks, const GrowthBand& band, double x_end,
                                 bool progress);

/// The growth band of the design (stages 1-2 of run_design without the rest: the pair response on
/// the design's offsets and frequencies, disturbance_model): the band design.json reports.
GrowthBand design_growth_band(const channel::ModelParameters& channel, const DesignParameters& p,
                              const std::vector<double>& omega, bool progress);

/// cascade.json: the shifts, files, band, per block and total reductions, the coupling.
io::Json cascade_report(const CascadeAnalysis& a);
/// DIR/cascade.h5 and DIR/cascade.json, each written atomically, with provenance.
void write_cascade(const std::string& dir, const CascadeAnalysis& a, const std::string& resolved_toml);

}  // namespace hinflow::design
