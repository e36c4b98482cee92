#pragma once
// hinflow::study — design studies: a grid of full H-infinity designs (and, optionally, a short
// nonlinear check of each controller), restartable, distributed over MPI ranks.
//
// Purpose
//   A control engineer rarely wants one design: how do gamma and the downstream reduction move
//   with the Reynolds number, the number of panel pairs, the sensor spacing? run_study() takes a
//   base configuration and a grid over any of its keys, runs design::run_design on every grid
//   point (each point is exactly `hinflow design` on the point's configuration), optionally
//   closes the loop in the nonlinear solver (cfd::run_simulation at a small setting) and
//   compares the rms wall shear at the most downstream sensor with an uncontrolled run of the
//   same point, and tables the results.
//
// The study file (read by read_study_spec; [study] declared in study/schema.cpp, every key
// documented in examples/study_re_pairs.toml and `hinflow config defaults`)
//   [study]          base = "paper.toml" (optional, relative to the study file), warm_start,
//                    chain_length
//   [study.grid]     "channel.re" = [8000.0, 10000.0]      one axis over one key, or
//                    pairs = [{"design.pairs" = 3, "design.weights.q3" = [..3..]}, ...]
//                    a linked axis: each entry sets several keys at once (keys that must change
//                    together, such as design.sensors and design.row_orders)
//                    Axes are taken in file order; the first varies slowest, the last fastest.
//   [study.check]    enabled, pair_x0, controller_order: the nonlinear check
//   [study.cascade]  enabled: the cascade of every point (below)
//   any other table  ([channel], [design], [cfd], ...) overrides the base configuration.
//   The base configuration (base file + inline tables + --set) must itself be valid; a grid key
//   must be one the design (or, with the check, the nonlinear solver) reads.
//
// Cascaded blocks (study.cascade.enabled; docs/design.md "Cascaded blocks")
//   Every point's controller (the one the check uses, study.check.controller_order) is placed in
//   every block of the point's cascade.shifts (a grid key like any other: the spacing study of
//   examples/study_cascade_spacing.toml) and design::cascade_analysis solves the coupled linear
//   loop up to cascade.x_end (points/<name>/cascade/: cascade.h5, cascade.json). With the check,
//   the nonlinear channel gets the same blocks (cfd.blocks.shifts relative to block 1, which sits
//   at check.pair_x0 + shifts[0]) and one probe at check.pair_x0 + the analysis's last x (cascade.x_end
//   on the output grid), not fed back;
//   the uncontrolled run has the same probe. At that probe the table holds the measured
//   reduction of the forced content (the amplitudes at the inlet modes' omega, cfd/probes.hpp)
//   beside the linear prediction at the same x and omega, weighted by the uncontrolled
//   amplitudes (reduction_nonlinear_forced, reduction_predicted_forced). cascade.controllers and
//   cfd.blocks.* are set by the study.
//
// Outputs (under DIR; every file carries the resolved configuration, version and git revision)
//   study.h5     /table/<column>: one row per grid point (numbers as float64, text as UTF-8
//                strings), attribute /table:columns lists the columns in order
//   study.csv    the same table; '#' lines on top hold version, revision and configuration
//   study.json   summary: counts, wall time, ranks, the rows
//   points/<name>/  the point's design folder (design.json, plant/controller .mat/.h5, ...),
//                point.json (its table row, warm-start poles, configuration) and check/ (the
//                controlled nonlinear run)
//   uncontrolled/<key>/  uncontrolled nonlinear runs, shared by every point with the same
//                flow, grid and sensor layout
//   Figures (gamma and reduction against the parameters) are drawn from study.h5 by
//   src/hinflow/report/plots/plot_study.py (the CLI runs it).
//
// Restart and faults
//   A point is finished when points/<name>/point.json exists and the configuration stored in it
//   equals the point's configuration now; finished points are skipped and the table is rebuilt
//   from their stored rows. Every point is computed in a hidden temporary folder
//   (points/.<name>.tmp.<pid>) renamed into place when complete, so a SIGKILL leaves no
//   half-written visible output. A point that fails records its error (status "failed") and the
//   study goes on; failed points count as finished (rerun them with retry_failed). SIGINT and
//   SIGTERM (io::stop_requested) stop every rank after its current point; the table is written
//   and io::Interrupted is thrown (exit status 130 / 143).
//
// Distribution and warm starts
//   Points are grouped into warm-start chains: the points that differ only in the last grid
//   axis, in grid order (cut into pieces of chain_length points when > 0; every point alone
//   when warm_start = false). A point starts its row fits from the poles of the nearest earlier
//   finished point of its chain with the same row orders (design::DesignParameters::
//   warm_start_poles). Whole chains are dealt to ranks, so which point warm-starts a point never
//   depends on the number of ranks, and the 1-rank and N-rank tables are the same. The chains
//   are dealt greedily by their number of unfinished points (largest first, to the least-loaded
//   rank). Uncontrolled runs are computed first, dealt round robin, then the points; rank 0
//   gathers every row (Parallel::gather) and writes the table. DIR must be on a file system
//   that every rank sees.
//
// Errors
//   InputError (exit 2) before any work for: an unreadable or malformed study file, an unknown
//   key (in [study] or in the base configuration), a [study] value of the wrong type or out of
//   range (each naming the file and the key), an empty grid or an empty list of values, a
//   grid over a key that does not exist, a grid key that the study sets itself, an invalid
//   base configuration, an output folder that cannot be written. A point whose configuration
//   is invalid, or whose design or check throws, is recorded as failed with the message.
//
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004 (the design of each point: Sections II-B to
//   III-C).
#include <functional>
#include <string>
#include <vector>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/design/cascade.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/study/parallel.hpp"

namespace hinflow::study {

/// One grid axis: one key with a list of values, or a linked axis whose every entry sets several
/// keys. values[i] holds (key, value as TOML text) for entry i.
struct GridAxis {
  std::string name;                 ///< the key, or the linked axis's name
  std::vector<std::string> keys;    ///< keys it sets (one for a plain axis)
  std::vector<std::vector<std::string>> values;  ///< values[entry][key index]: TOML text
};

struct CheckOptions {
  bool enabled = false;
  double pair_x0 = 4.5 * M_PI;  ///< nonlinear channel: x0 (eq. (20)) of actuator pair 1
  int controller_order = 0;     ///< 0: the full-order controller; n: controller_<n>.mat (design.reduced_orders)
};

struct StudySpec {
  std::string source;        ///< the study file
  std::string base_path;     ///< the base file ("" when none)
  io::Config base;           ///< base configuration with the inline tables and --set applied, unread
  std::vector<GridAxis> axes;
  bool warm_start = true;
  int chain_length = 0;      ///< 0: a chain is the whole last axis
  bool retry_failed = false; ///< recompute points that failed (CLI --retry-failed)
  CheckOptions check;
  bool cascade = false;      ///< study.cascade.enabled: the cascade analysis of every point (header)
  std::vector<std::string> known_sections;
  /// Validates a point's whole configuration (the program's schema: types, ranges, unknown
  /// keys with "did you mean"); when empty only unknown keys of the sections read are errors.
  std::function<void(const io::Config&)> validate;
  std::string resolved_toml; ///< the base's resolved configuration and the resolved [study]
};

/// Reads a study file: [study] through its schema (study/schema.hpp: types, ranges, unknown keys
/// with "did you mean"), the grid, the base configuration. sets: --set KEY=VALUE, for [study]
/// keys ("study.check.enabled=true"), for grid axes ("study.grid.channel.re=[8000, 9000]"
/// replaces that axis in place, or adds it after the others) and for base keys.
/// known_sections: top-level sections of the base configuration that are not errors.
/// validate: checks each point's whole configuration (CLI: the program's schema), see StudySpec.
/// Throws InputError naming the file and key (see Errors above).
StudySpec read_study_spec(const std::string& path, const std::vector<std::string>& sets,
                          const std::vector<std::string>& known_sections,
                          std::function<void(const io::Config&)> validate = {});

/// One grid point, resolved (configuration read, check configuration derived).
struct PointPlan {
  int id = 0;
  std::string name;                 ///< "p000", ...
  io::Json parameters;              ///< key -> value of the point's grid entries
  bool valid = false;
  std::string error;                ///< why the configuration is invalid
  channel::ModelParameters channel;
  channel::FreqRespJob job;
  design::DesignParameters design;
  bool check = false;
  cfd::SimulationConfig controlled, uncontrolled;  ///< the nonlinear check (controller file relative to the point folder)
  std::string uncontrolled_key, uncontrolled_toml;
  bool cascade = false;
  design::CascadeParameters cascade_params;  ///< controllers: the point's file, relative to the point folder
  double probe_x = NAN;             ///< cascade with the check: check.pair_x0 + cascade.x_end (the last sensor)
  std::string resolved_toml;        ///< the point's configuration (design and, with the check, cfd)
  int chain = 0;                    ///< warm-start chain
};

/// Number of grid points (product of the axis lengths).
int grid_size(const StudySpec& spec);
/// Resolves point id (0 <= id < grid_size): applies its grid values to the base and reads it.
PointPlan plan_point(const StudySpec& spec, int id);
/// The warm-start chains: chains[c] = point ids in grid order (see the header comment).
std::vector<std::vector<int>> warm_start_chains(const StudySpec& spec);
/// The rank of each chain: greedy by work[c] (largest first, ties in chain order) to the
/// least-loaded rank (ties to the lowest rank). Depends only on work and ranks.
std::vector<int> deal_chains(const std::vector<int>& work, int ranks);

// ---- results ------------------------------------------------------------------------------

/// The numbers of one design that the study table holds.
struct DesignNumbers {
  std::string status;  ///< "ok", "no_guarantee" or "amplifies" (design.analysis.amplification = "fail")
  std::string note;    ///< why no guarantee
  std::string warnings;  ///< design.json "warnings" joined by "; " (guarantee kept, downstream amplified)
  double gamma = NAN, rho = NAN, rs_norm = NAN, closed_loop_abscissa = NAN, theorem1_ratio = NAN;
  double reduction_022 = NAN, reduction_band_min = NAN, reduction_band_max = NAN, peak_control = NAN;
  /// at the same point as reduction_022, at the analysis frequency nearest the growth band's peak
  double reduction_peak = NAN, growth_peak_omega = NAN;
  /// the most downstream probe of the closed-loop analysis (design.analysis.probes): worst over the
  /// growth band, and the rms ratio for a flat-spectrum input over the band
  double far_reduction_band_min = NAN, far_reduction_band_rms = NAN;
  double model_order = NAN, plant_order = NAN, controller_order = NAN, fits_converged = NAN, seconds = NAN;
  bool closed_loop_stable = false;
  /// "32 32:hankel 24 32:performance_smallest" (order, and the method where it is not the
  /// primary one, design.reduction.methods[0]) and the closed-loop gamma of each, in the same order
  std::string reduced_orders, reduced_gamma;
};
/// The study table's numbers of a design: every number a study reports about a design is taken
/// here, from the typed result.
DesignNumbers design_numbers(const design::DesignResult& design);

/// Table columns in order for a study (id, name, the grid keys, status, ..., times, rank).
std::vector<std::string> table_columns(const StudySpec& spec);
/// The columns that depend on where and when a point ran (times, rank, warm-start time saved);
/// everything else is the same on any number of ranks.
const std::vector<std::string>& run_dependent_columns();
/// One table row from a point record (point.json); pending points get status "pending".
std::vector<io::Json> table_row(const StudySpec& spec, const io::Json& record, const std::vector<std::string>& columns);
/// Writes study.h5 and study.csv (atomically) from the records (one per point, id order).
void write_table(const std::string& dir, const StudySpec& spec, const std::vector<io::Json>& records);

struct StudyOptions {
  std::string out_dir;
  bool progress = true;  ///< progress line with ETA and one line per point on stderr
};

struct StudyResult {
  std::vector<io::Json> records;  ///< one per point (rank 0 only; empty elsewhere)
  io::Json summary;               ///< study.json (rank 0)
  std::string table_h5, table_csv;
};

/// Runs (or continues) the study; see the header comment. Call on every rank. Throws
/// io::Interrupted on every rank after writing the table when a stop was requested.
StudyResult run_study(const StudySpec& spec, const StudyOptions& opt, Parallel& par);

/// Checks before any work that dir can be created and written; InputError naming it otherwise.
void check_writable(const std::string& dir);

}  // namespace hinflow::study
