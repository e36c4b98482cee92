#pragma once
// hinflow::cfd::Env — the nonlinear channel as a stepping environment (reset / step / save / load).
//
// Purpose
//   The core of the Python stepping interface (python/hinflow: ChannelEnv, VectorEnv), in the
//   Gymnasium signature without depending on it. One Env is one ClosedLoop (loop.hpp) of a [cfd]
//   configuration, its [cfd.env] keys read by read_simulation_config:
//     observation  the wall-shear perturbation du'/dy at every sensor of cfd.sensors.x;
//     action       one pump input u per actuator pair of cfd.actuators.x0, in the units of a .mat
//                  controller's output, clipped to [-env.action_bound, env.action_bound] and held
//                  over env.steps_per_action solver steps (zero-order hold, pumps (18)-(19)
//                  integrated exactly); with a controller inside (cfd.control.type statespace or
//                  gain) the action is added to its pump inputs, and action 0 is that controller;
//     reward       -(1/|W|) sum over the grid points x_i in W of tau'(x_i)^2 at the end of the
//                  step, W = [env.reward_x_start, env.reward_x_end] (default: from the last sensor
//                  to the outflow): minus the mean downstream shear energy;
//     terminated   the flow diverged (ClosedLoop::divergence: NaN or |tau'| > cfd.divergence.max_shear);
//     truncated    t reached cfd.t_end (the episode length).
//   reset(seed) restores the initial state; with env.random_phase the inlet modes' phases are drawn
//   uniformly from [0, 2 pi) by a mt19937_64 seeded by the seed (a reset without a seed continues
//   the generator). save()/load() write and read the complete state (flow, pumps, controller,
//   time, the generator, the last action) in HDF5 with provenance: a loaded env continues
//   bit-identically.
// Errors
//   InputError: actions of the wrong length or not finite, a step after the episode ended, a
//   state file that does not match the configuration (names the file and the dataset).
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/cfd/loop.hpp"

namespace hinflow::cfd {

struct EnvStep {
  Eigen::VectorXd observation;
  double reward = 0;
  bool terminated = false, truncated = false;
  std::string message;  ///< why it terminated
};

class Env {
 public:
  Env(const SimulationConfig& cfg, std::string resolved_toml);

  /// Back to t = 0 (see above); returns the observation.
  Eigen::VectorXd reset(std::optional<std::uint64_t> seed = std::nullopt);
  /// One action held over env.steps_per_action solver steps.
  EnvStep step(const Eigen::VectorXd& action);

  void save(const std::string& path) const;
  void load(const std::string& path);

  const ClosedLoop& loop() const { return loop_; }
  int observations() const { return loop_.sensors(); }
  int actions() const { return loop_.actuators(); }
  double action_bound() const { return loop_.config().env.action_bound; }
  double time() const { return loop_.time(); }
  bool done() const { return done_; }
  /// Current observation and reward (without stepping).
  Eigen::VectorXd observation() const { return loop_.sensor_shear(); }
  double reward() const;
  /// Panel amplitudes q and pump inputs u per actuator now (controller and action together).
  void actuator_state(Eigen::VectorXd& q, Eigen::VectorXd& u) const;
  /// The inlet modes' phases of this episode.
  const std::vector<double>& phases() const { return phases_; }

 private:
  ClosedLoop loop_;
  std::string toml_;
  std::vector<int> window_;  // grid points of the reward window
  std::mt19937_64 rng_;
  std::vector<double> phases_;
  bool done_ = false;
};

}  // namespace hinflow::cfd
