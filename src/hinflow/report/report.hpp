#pragma once
// hinflow::report — figures and a summary from the stored data of a results folder.
//
// Purpose
//   make_report(dir) looks for the files that the other stages write into a results folder
//   (os_*.json, freqresp.h5, freqresp_w022.h5, design/design.json, cfd_*/...), runs the
//   matching plotting scripts (matplotlib from Debian, /usr/bin/python3, reading the HDF5
//   files — no figure is drawn from numbers held in memory), and writes dir/summary.md with
//   the key numbers read back from those files, and dir/index.html: one static page (no
//   scripts, nothing fetched from elsewhere) with summary.md's sections and tables, the
//   paper's values beside hinflow's, the tables of any design study (study.json in dir or a
//   folder below it) and every PNG found below dir, each with a caption (figures.hpp). Both
//   files are rendered from one Document (document.hpp), so their numbers and tables are the
//   same; both are written under a temporary name and renamed. Only what is present is shown;
//   the page links only to files that exist, by paths relative to dir.
// Errors
//   InputError if dir does not exist or holds none of the known files; a plotting script
//   that fails is reported by name with its exit status.
#include <string>
#include <vector>

namespace hinflow::report {

struct ReportResult {
  std::vector<std::string> figures;  ///< PNG files written
  std::string summary;               ///< path of summary.md
  std::string page;                  ///< path of index.html
};

ReportResult make_report(const std::string& dir);

/// Directory of the plotting scripts (src/hinflow/report/plots of the source tree, or
/// $HINFLOW_PLOTS_DIR).
std::string plots_dir();

/// Runs /usr/bin/python3 SCRIPT ARGS...; throws InputError naming the script on failure.
void run_plot(const std::string& script, const std::vector<std::string>& args);

}  // namespace hinflow::report
