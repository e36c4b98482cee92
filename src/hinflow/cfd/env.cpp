#include "hinflow/cfd/env.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

namespace hinflow::cfd {

Env::Env(const SimulationConfig& cfg, std::string resolved_toml)
    : loop_(cfg), toml_(std::move(resolved_toml)), phases_(cfg.inflow_phase) {
  const auto& e = cfg.env;
  for (int i = 0; i < loop_.dns().nx(); ++i) {
    const double x = loop_.dns().x()(i);
    if (x >= e.reward_x_start && x <= e.reward_x_end) window_.push_back(i);
  }
  require(!window_.empty(), "cfd.env.reward_x_start: no grid point lies in the reward window");
  loop_.enable_external_actions();
}

Eigen::VectorXd Env::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.seed(*seed);
  if (loop_.config().env.random_phase) {
    std::uniform_real_distribution<double> u(0.0, 2 * std::numbers::pi);
    for (double& p : phases_) p = u(rng_);
    loop_.reset(&phases_);
  } else {
    loop_.reset();
  }
  done_ = false;
  return observation();
}

double Env::reward() const {
  const Eigen::VectorXd tau = loop_.dns().wall_shear();
  double acc = 0;
  for (int i : window_) acc += tau(i) * tau(i);
  return -acc / double(window_.size());
}

EnvStep Env::step(const Eigen::VectorXd& action) {
  require(!done_, "step: the episode has ended (terminated or truncated): call reset() first");
  const double bound = action_bound();
  loop_.set_external_action(action.cwiseMax(-bound).cwiseMin(bound));
  const auto& cfg = loop_.config();
  const long last = std::lround(cfg.t_end / cfg.dns.dt);
  EnvStep r;
  for (int s = 0; s < cfg.env.steps_per_action && loop_.step_count() < last; ++s) {
    loop_.step(loop_.sensor_shear());
    if (const auto d = loop_.divergence(loop_.dns().wall_shear())) {
      r.terminated = true;
      r.message = fmt::format("diverged at t = {:.4f}, x = {:.4f}: |wall shear perturbation| = {} > "
                              "cfd.divergence.max_shear = {}",
                              d->t, d->x, d->max_shear, cfg.max_shear);
      break;
    }
  }
  r.truncated = !r.terminated && loop_.step_count() >= last;
  done_ = r.terminated || r.truncated;
  r.observation = observation();
  r.reward = r.terminated ? -cfg.max_shear * cfg.max_shear : reward();
  return r;
}

void Env::actuator_state(Eigen::VectorXd& q, Eigen::VectorXd& u) const {
  loop_.actuator_state(loop_.sensor_shear(), q, u);
}

void Env::save(const std::string& path) const {
  io::H5Writer w(path);
  io::write_provenance(w, toml_);
  loop_.write_state(w);
  std::ostringstream rng;
  rng << rng_;
  w.attr("/", "env_rng", rng.str());
  w.write("/env/phases", phases_);
  w.write_scalar("/env/done", done_ ? 1.0 : 0.0);
  w.commit();
}

void Env::load(const std::string& path) {
  io::H5Reader r(path);
  loop_.read_state(r, path);
  std::istringstream rng(r.attr_string("/", "env_rng"));
  rng >> rng_;
  require(!rng.fail(), path + ": attribute env_rng is not a generator state");
  const auto ph = r.exists("/env/phases") ? r.read("/env/phases") : std::vector<double>{};
  require(ph.size() == phases_.size(), fmt::format("{}: /env/phases has {} values, the configuration has {} inlet modes",
                                                   path, ph.size(), phases_.size()));
  phases_ = ph;
  loop_.set_phases(phases_);  // the fringe's inflow state; the field itself comes from the file
  done_ = r.read_scalar("/env/done") != 0;
}

}  // namespace hinflow::cfd
