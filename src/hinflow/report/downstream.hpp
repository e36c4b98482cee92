#pragma once
// hinflow::report — the design's prediction beside the flow's measurement, at the same points
// and frequencies (one measure, computed by both codes).
//
// For every controlled nonlinear run cfd_<case>_<controller> of a results folder with its
// uncontrolled sibling cfd_<case>_uncontrolled:
//   measured   cfd::measured_reduction of the two summary.json files: rms and amplitude at each
//              forcing omega over the last quarter, reference / controlled, at every sensor and
//              probe (cfd.sensors.x; probes.hpp);
//   predicted  the design's |Zu| / |Zc| at the same point (x - x0 of the first actuator pair) and
//              the same omega, linearly interpolated in omega, from the design.json beside the
//              run's controller file (cfd.control.file): "closed_loop_analysis.probes" for the
//              full-order controller at the design's Re, the "reynolds_robustness" row at another
//              Re, the "reduction" entry whose "file" is the controller's for a reduced one. The
//              predicted rms uses the uncontrolled run's measured amplitudes: rms_pred =
//              sqrt(sum_f A_f^2) / sqrt(sum_f (A_f / R(omega_f))^2), the quantity measured_forced_rms
//              measures (the forced content alone; measured_rms is the whole signal's ratio, mean
//              and harmonics included).
// Writes dir/downstream.json (what the tables and figure show) and adds the section.
#include <filesystem>
#include <string>
#include <vector>

#include "hinflow/io/json.hpp"

namespace hinflow::report {

/// The side-by-side data of every controlled run in dir (see above); an empty "runs" list when
/// there is none. Runs written before summary.json carried "forcing_omega" are left out.
io::Json prediction_against_measurement(const std::filesystem::path& dir);

/// The pairs (uncontrolled, controlled) of run folders in dir: cfd_<case>_uncontrolled and each
/// sibling cfd_<case>_<other> with a summary.json, in name order.
std::vector<std::pair<std::filesystem::path, std::filesystem::path>> run_pairs(const std::filesystem::path& dir);

}  // namespace hinflow::report
