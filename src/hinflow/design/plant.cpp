// Stage 6 of the design: the generalised plant of Fig. 7 and the unit conversions. See stages.hpp.
#include "hinflow/control/interconnect.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXd;
using cd = std::complex<double>;

StateSpace gain(const MatrixXd& d) { return StateSpace::gain(d); }

}  // namespace

StateSpace generalized_plant(const PlantBlocks& b) {
  const int k = b.G.outputs(), m = b.G.inputs(), nd = 1 + static_cast<int>(b.F_extra.size());
  const int nf = b.G_far.outputs();  // unmeasured rows of the downstream objective (rule (e))
  if (nf > 0 && (b.G_far.inputs() != m || static_cast<int>(b.q_far.size()) != nf))
    throw std::invalid_argument("generalized_plant: G_far must have the pairs as inputs and one weight per row");
  // Signals e = [w1 (k); w2 (nd); w3; w4 (k); u (m)]: one disturbance input per disturbance model.
  const int ne = k + nd + 1 + k + m;
  // Stage 1: [G  M^{-1}W1] on [u; w1] -> yg;  G_far on u -> yf;  W4 then [F; 1] on w2 -> [f (k); ff (nf); d];
  // pass w3, w4, u.
  // G and M^{-1} W1 share A and C (M^{-1} = (I - C (sI - A)^{-1} L) R^{1/2}): [G  M^{-1}W1] on one state.
  if ((b.Minv_W1.A - b.G.A).norm() > 1e-12 * (1 + b.G.A.norm()) || (b.Minv_W1.C - b.G.C).norm() > 1e-12 * (1 + b.G.C.norm()))
    throw std::invalid_argument("generalized_plant: M^{-1}W1 must share A and C with G");
  MatrixXd Bx(b.G.states(), m + k), Dx(k, m + k);
  Bx << b.G.B, b.Minv_W1.B;
  Dx << b.G.D, b.Minv_W1.D;
  const StateSpace gext(b.G.A, Bx, b.G.C, Dx);
  // w2_i -> W4 -> [F_i; 1], summed over the models: w2 (nd) -> [f (k); ff (nf); d]
  const int nfo = k + nf;  // outputs of each F
  std::vector<StateSpace> chains;
  for (int i = 0; i < nd; ++i) {
    const StateSpace& F = i == 0 ? b.F : b.F_extra[static_cast<std::size_t>(i - 1)];
    if (F.outputs() != nfo)
      throw std::invalid_argument("generalized_plant: every disturbance model needs one output per sensor and far point");
    StateSpace faug(F.A, F.B, MatrixXd(nfo + 1, F.states()), MatrixXd(nfo + 1, 1));
    faug.C << F.C, MatrixXd::Zero(1, F.states());
    faug.D << F.D, MatrixXd::Ones(1, 1);
    chains.push_back(control::series(b.W4, faug));
  }
  MatrixXd Sum = MatrixXd::Zero(nfo + 1, nd * (nfo + 1));
  for (int i = 0; i < nd; ++i) Sum.block(0, i * (nfo + 1), nfo + 1, nfo + 1).setIdentity();
  StateSpace dchain = nd == 1 ? chains.front() : control::series(control::append(chains), gain(Sum));
  const int npass = 1 + k + m;                      // w3, w4, u
  const int nu2 = nf > 0 ? m : 0;                   // u again, into G_far
  StateSpace stage1 = nf > 0 ? control::append({gext, b.G_far, dchain, gain(MatrixXd::Identity(npass, npass))})
                             : control::append({gext, dchain, gain(MatrixXd::Identity(npass, npass))});
  // input selection: stage1 inputs [u; w1; (u); w2 (nd); w3; w4; u] from e
  MatrixXd Pin = MatrixXd::Zero(m + k + nu2 + nd + npass, ne);
  const int iw1 = 0, iw2 = k, iw3 = k + nd, iw4 = k + nd + 1, iu = 2 * k + nd + 1;
  Pin.block(0, iu, m, m).setIdentity();
  Pin.block(m, iw1, k, k).setIdentity();
  if (nf > 0) Pin.block(m + k, iu, m, m).setIdentity();
  Pin.block(m + k + nu2, iw2, nd, nd).setIdentity();
  Pin(m + k + nu2 + nd, iw3) = 1;
  Pin.block(m + k + nu2 + nd + 1, iw4, k, k).setIdentity();
  Pin.block(m + k + nu2 + nd + 1 + k, iu, m, m).setIdentity();
  StateSpace s1 = control::series(gain(Pin), stage1);
  // stage-1 outputs: [yg (k); yf (nf); f (k); ff (nf); d; w3; w4 (k); u (m)]
  // Stage 2 (static): [ys = yg + f (k); yfar = yf + ff (nf); u (m); y1 = d + W5 w3; y2 = ys + W6 w4 (k)]
  const int n1 = k + nf + k + nf + 1 + 1 + k + m;
  const int oyf = k, of = k + nf, off = 2 * k + nf, od = 2 * k + 2 * nf, ow3 = od + 1, ow4 = od + 2, ou = od + 2 + k;
  MatrixXd T = MatrixXd::Zero(k + nf + m + 1 + k, n1);
  T.block(0, 0, k, k).setIdentity();
  T.block(0, of, k, k).setIdentity();
  if (nf > 0) {
    T.block(k, oyf, nf, nf).setIdentity();
    T.block(k, off, nf, nf).setIdentity();
  }
  T.block(k + nf, ou, m, m).setIdentity();
  T(k + nf + m, od) = 1;
  T(k + nf + m, ow3) = b.w5;
  T.block(k + nf + m + 1, 0, k, k).setIdentity();
  T.block(k + nf + m + 1, of, k, k).setIdentity();
  T.block(k + nf + m + 1, ow4, k, k) = b.w6 * MatrixXd::Identity(k, k);
  StateSpace s2 = control::series(s1, gain(T));
  // Stage 3: z1 = [diag(q2) w2(s) ys; diag(q_far) w2(s) yfar], z2 = diag(q3) w3(s) u, measurements passed through.
  std::vector<StateSpace> w;
  for (int i = 0; i < k; ++i) {
    StateSpace wi = b.w2;
    wi.C *= b.q2[static_cast<std::size_t>(i)];
    wi.D *= b.q2[static_cast<std::size_t>(i)];
    w.push_back(wi);
  }
  for (int i = 0; i < nf; ++i) {
    StateSpace wi = b.w2;
    wi.C *= b.q_far[static_cast<std::size_t>(i)];
    wi.D *= b.q_far[static_cast<std::size_t>(i)];
    w.push_back(wi);
  }
  for (int i = 0; i < m; ++i) {
    StateSpace wi = b.w3;
    wi.C *= b.q3[static_cast<std::size_t>(i)];
    wi.D *= b.q3[static_cast<std::size_t>(i)];
    w.push_back(wi);
  }
  w.push_back(gain(MatrixXd::Identity(1 + k, 1 + k)));
  return control::series(s2, control::append(w));
}

PlantBlocks plant_blocks(const StateSpace& model, const UncertaintyModel& u, const DisturbanceModel& d,
                         const Weights& w, const DesignParameters& p, double rho) {
  const int k = model.outputs();
  PlantBlocks b;
  b.G = model;
  // M^{-1} W1 = (I - C (sI - A)^{-1} L) R^{1/2} W1, R = I + D D^T (normalised LCF, coprime.hpp).
  MatrixXd R = MatrixXd::Identity(k, k) + model.D * model.D.transpose();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(R);
  MatrixXd Rh = es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  MatrixXd W1 = Eigen::Map<const Eigen::VectorXd>(u.q1.data(), k).asDiagonal();
  b.Minv_W1 = StateSpace(model.A, -u.lcf.L * Rh * W1, model.C, Rh * W1);
  {  // check against the factor M itself at the growth band centre
    auto Mj = u.lcf.M.eval({0.0, w.centre});
    auto MiW = b.Minv_W1.eval({0.0, w.centre});
    if ((Mj * MiW - W1.cast<cd>()).norm() > 1e-6 * (1 + W1.norm()))
      throw std::runtime_error("design: M^{-1}W1 realisation does not invert the coprime factor M");
  }
  b.F = d.far.empty() ? d.F : d.far.F;  // with far points: [sensors; far points] (rule (e))
  b.F_extra = d.F_extra;
  if (!d.far.empty()) {
    if (d.far.G.outputs() != static_cast<int>(d.far.distance.size()) || d.far.q.size() != d.far.distance.size())
      throw std::logic_error("plant_blocks: the far points' rows (DisturbanceModel::far.G, q) are not set");
    b.G_far = d.far.G;
    b.q_far = d.far.q;
  }
  b.W4 = w.W4;
  b.W4.C *= rho;
  b.W4.D *= rho;
  b.w2 = w.w2;
  b.w3 = w.w3;
  b.q1 = u.q1;
  b.q2 = u.q2;
  b.q3 = u.q3;
  b.w5 = p.w5 * rho;
  b.w6 = p.w6 * rho;
  return b;
}

StateSpace to_physical_plant(const StateSpace& plant, int nmeas, double s) {
  StateSpace g = plant;
  g.C.bottomRows(nmeas) *= s;
  g.D.bottomRows(nmeas) *= s;
  return g;
}

StateSpace to_physical_controller(const StateSpace& k, double s) {
  StateSpace g = k;
  g.B /= s;
  g.D /= s;
  return g;
}

StateSpace to_design_controller(const StateSpace& k, double s) {
  StateSpace g = k;
  g.B *= s;
  g.D *= s;
  return g;
}

}  // namespace hinflow::design
