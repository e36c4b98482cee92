// hinflow study STUDY.toml --out DIR [--set key=value]... [--json] [--no-figures] [--retry-failed]
//
// A grid of robust H-infinity designs (each point `hinflow design` on the point's configuration),
// optionally each followed by a short nonlinear check of its controller; one table (study.h5,
// study.csv), the points' design folders and figures of gamma and reduction against the
// parameters. Restartable (finished points are skipped); distributed with
// `mpirun -n N hinflow study ...` (the same binary runs without mpirun as one rank).
// Exit status: 0 all points finished (some may have failed: see the table); 2 bad input (before
// any work); 130 / 143 stopped by SIGINT / SIGTERM after the current point, table written.
#include <filesystem>

#include "command.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/report/report.hpp"
#include "hinflow/study/study.hpp"

namespace hinflow::app {
namespace {
// The top-level sections of the program's configuration (a study's base file may hold any).
std::vector<std::string> section_names() {
  std::vector<std::string> s;
  for (const auto& sec : config_schema().sections()) s.push_back(sec.name());
  return s;
}

struct Args {
  std::string study, out;
  std::vector<std::string> sets;
  bool json = false, no_figures = false, retry_failed = false;
};

Register reg("study", "a grid of robust designs with optional nonlinear checks; restartable; mpirun -n N for ranks",
             [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("study", a->study, "study file: [study] options, [study.grid] key = [values], base configuration "
                                    "(see examples/study_re_pairs.toml)")
      ->required();
  sub.add_option("--out", a->out, "output folder (study.h5, study.csv, study.json, figures, points/, uncontrolled/)")
      ->required();
  sub.add_option("--set", a->sets,
                 "override a key: of the base (channel.chebyshev_order=30), of [study] (study.check.enabled=true), or a "
                 "grid axis (study.grid.channel.re=[8000,9000])")
      ->type_name("KEY=VALUE");
  sub.add_flag("--json", a->json, "print the summary (study.json without the configuration) to stdout");
  sub.add_flag("--no-figures", a->no_figures, "skip the figures");
  sub.add_flag("--retry-failed", a->retry_failed, "compute the points that failed in an earlier run again");
  sub.footer([] {
    return "Restart: run the same command again; finished points are skipped. SIGINT/SIGTERM stop after the current\n"
           "point with the table written (exit 130/143). MPI: mpirun -n 2 hinflow study S.toml --out DIR (as root add\n"
           "--allow-run-as-root; more ranks than cores: --oversubscribe); each rank runs max(1, cores/ranks) threads\n"
           "unless OMP_NUM_THREADS is set. Under mpirun send the signal to the ranks (pgrep -f 'hinflow study'):\n"
           "mpirun itself kills them on a signal (nothing half-written; run again to continue).\n\n" +
           config_schema().help({"study"});
  });
  return [a]() {
    study::Parallel par;  // MPI only when started by mpirun
    par.apply_thread_policy();
    study::StudySpec spec;
    try {
      spec = study::read_study_spec(a->study, a->sets, section_names(), validate_config);
      spec.retry_failed = a->retry_failed;
      study::check_writable(a->out);
    } catch (const InputError&) {
      if (par.rank() != 0) return 2;  // every rank finds the same problem; rank 0 reports it
      throw;
    }
    study::StudyOptions opt;
    opt.out_dir = a->out;
    opt.progress = !a->json && !io::Progress::is_quiet();
    auto res = study::run_study(spec, opt, par);
    if (par.rank() != 0) return 0;
    io::Json figures = io::Json::array();
    if (!a->no_figures) {
      report::run_plot("plot_study.py", {res.table_h5, a->out});
      for (const char* f : {"study_gamma.png", "study_reduction.png"})
        if (std::filesystem::exists(std::filesystem::path(a->out) / f)) figures.push_back(f);
    }
    res.summary["figures"] = figures;
    if (a->json) {
      print_json(res.summary);
    } else {
      const auto& c = res.summary["counts"];
      std::printf("study: %d points (%d ok, %d no guarantee, %d amplifying downstream, %d failed), %d computed, %d "
                  "skipped, %.1f s on %d rank(s); wrote %s\n",
                  res.summary["points"].get<int>(), c["ok"].get<int>(), c["no_guarantee"].get<int>(),
                  c["amplifies"].get<int>(), c["failed"].get<int>(), res.summary["computed"].get<int>(),
                  res.summary["skipped"].get<int>(), res.summary["wall_seconds"].get<double>(), par.size(),
                  res.table_h5.c_str());
    }
    return 0;
  };
});

}  // namespace
}  // namespace hinflow::app
