#pragma once
// hinflow::cfd — what a run measures at its sensors and probes, and the reduction against an
// uncontrolled reference run: the nonlinear side of the one measure the design predicts
// (design.json "closed_loop_analysis.probes", design/stages.hpp ProbeReduction).
//
// Every entry of cfd.sensors.x is recorded; the controller reads those in cfd.control.sensor_order
// (fed back), the others are probes only. Over the last quarter of the recorded series each
// sensor's shear gets
//   - its rms (summary.json "sensor_rms_last_quarter");
//   - the amplitude |A_f| at every forcing frequency omega_f (the inlet modes' omega, the
//     disturbing pair's), fitted by least squares to y(t) = c + sum_f Re(A_f e^{i omega_f t})
//     ("forcing_omega", "sensor_amplitude_last_quarter"). The fit separates frequencies closer
//     than a DFT of the window could (the packet's modes are 0.02 apart, the window of the
//     shortened runs is 150 long: 2 pi / 150 = 0.04).
// The measured reduction at a sensor is reference / run, of the rms and per forcing omega: the
// quantity the design's |Zu| / |Zc| predicts at the same x and omega.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/io/json.hpp"

namespace hinflow::cfd {

/// |A_f| of each series over samples [from, t.size()): y holds the samples row by row (ns per
/// sample). Returns ns x omega.size(). Needs more samples than 2 omega.size() + 1.
Eigen::MatrixXd forced_amplitudes(const std::vector<double>& t, const std::vector<double>& y, int ns,
                                  const std::vector<double>& omega, std::size_t from);

struct MeasuredReduction {
  std::vector<double> x;                   ///< sensors both runs have
  std::vector<bool> fed_back;              ///< in the controlled run
  std::vector<double> rms;                 ///< rms reference / rms run
  std::vector<double> omega;               ///< forcing frequencies
  std::vector<std::vector<double>> per_omega;  ///< [sensor][omega]: |A| reference / |A| run
  /// sqrt(sum_f |A_ref,f|^2 / sum_f |A_run,f|^2): the rms ratio of the forced content alone, the
  /// quantity a linear prediction per omega weighted by the reference's amplitudes predicts
  std::vector<double> forced_rms;
  io::Json json() const;
};

/// The amplitudes (sensors x forcing omega) as summary.json holds them: one array per sensor.
io::Json amplitude_rows(const Eigen::MatrixXd& amplitude);

/// f(x) linearly interpolated at t between the listed points (x increasing); NaN outside them.
double interpolate_linear(const std::vector<double>& x, const std::vector<double>& f, double t);

/// The forced-content reduction that a linear prediction R_f = |Zu| / |Zc| at each forcing omega
/// gives for the reference (uncontrolled) amplitudes A_f: sqrt(sum_f A_f^2 / sum_f A_f^2 / R_f^2),
/// the quantity MeasuredReduction::forced_rms measures.
double predicted_forced_rms(const std::vector<double>& reference_amplitude, const std::vector<double>& reduction);

/// InputError naming `what` unless the reference summary.json is forced at `omega` and has at
/// least one of the positions `sensor_x` (what measured_reduction needs; simulate checks it before
/// a run with cfd.output.reference).
void require_comparable(const io::Json& reference, const std::vector<double>& omega, const std::vector<double>& sensor_x,
                        const std::string& what);

/// From two summary.json objects (the reference: uncontrolled); require_comparable first.
MeasuredReduction measured_reduction(const io::Json& reference, const io::Json& run, const std::string& what);

}  // namespace hinflow::cfd
