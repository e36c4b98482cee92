// Verification of the Orr–Sommerfeld solver against published eigenvalues
// (/work/shared/REFERENCES.md, "Orr–Sommerfeld, temporal" and "spatial"), against
// the paper's statements (Baramov, Tutty & Rogers 2004, sec. on eqs. (31)-(32)),
// and against itself only through independent paths (temporal vs spatial solver,
// spectrum criterion vs continuation from the temporal mode, resolution study).
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "hinflow/io/error.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using hinflow::InputError;
using hinflow::stability::cdouble;
using hinflow::stability::OrrSommerfeld;
using hinflow::stability::OrrSommerfeldOptions;
using hinflow::stability::OsMode;

namespace {

// Nearest element of a spectrum to z.
cdouble nearest(const std::vector<cdouble>& spec, cdouble z) {
  cdouble best = spec.at(0);
  for (cdouble s : spec)
    if (std::abs(s - z) < std::abs(best - z)) best = s;
  return best;
}

}  // namespace

// REFERENCES.md: Orszag (1971), Re = 1e4, alpha = 1, c = 0.23752649 + 0.00373967i (8 decimals).
TEST(OrrSommerfeldTemporal, Orszag1971LeastStable) {
  OrrSommerfeld os(1e4);
  OsMode m = os.temporal_mode(1.0);
  const cdouble c = m.omega / m.alpha;
  std::printf("Re=1e4 alpha=1: c = %.12f %+.12fi (Orszag 0.23752649 + 0.00373967i)\n", c.real(), c.imag());
  EXPECT_NEAR(c.real(), 0.23752649, 1e-8);
  EXPECT_NEAR(c.imag(), 0.00373967, 1e-8);
  EXPECT_GT(c.imag(), 0.0);  // unstable
}

// REFERENCES.md: Orszag (1971) table 5, the next three modes at Re = 1e4, alpha = 1.
TEST(OrrSommerfeldTemporal, Orszag1971NextModes) {
  OrrSommerfeld os(1e4);
  const auto spec = os.temporal_spectrum(1.0);  // omega = c for alpha = 1
  const cdouble ref[] = {{0.96463092, -0.03516728}, {0.96464251, -0.03518658}, {0.27720434, -0.05089873}};
  for (cdouble r : ref) {
    const cdouble c = nearest(spec, r);
    std::printf("  c = %.10f %+.10fi (Orszag %.8f %+.8fi)\n", c.real(), c.imag(), r.real(), r.imag());
    EXPECT_NEAR(c.real(), r.real(), 1e-8);
    EXPECT_NEAR(c.imag(), r.imag(), 1e-8);
  }
  // The least stable is the TS mode, the others lie below it.
  EXPECT_NEAR(spec.front().imag(), 0.00373967, 1e-8);
}

// REFERENCES.md: Channelflow dnsOrrsommTest, Re = 7500, alpha = 1 (11 decimals). Our value is
// converged to ~1e-12 (n = 64..200 agree) and reproduces Nek5000's Re = 7000 value to 1e-12; it
// differs from this reference by 8e-11 (real) and 1.0e-10 (imag), so the reference itself
// carries ~1e-10 error (Channelflow's eigenfunction file is computed on 65 points). The test
// uses the project's accuracy target, 1e-8, tightened to 1e-9.
TEST(OrrSommerfeldTemporal, Channelflow7500) {
  OrrSommerfeld os(7500);
  const cdouble w = os.temporal_mode(1.0).omega;
  std::printf("Re=7500: omega = %.13f %+.13fi (ref 0.24989153647 + 0.00223497575i), diff %.2e\n", w.real(),
              w.imag(), std::abs(w - cdouble(0.24989153647, 0.00223497575)));
  EXPECT_NEAR(w.real(), 0.24989153647, 1e-9);
  EXPECT_NEAR(w.imag(), 0.00223497575, 1e-9);
}

// REFERENCES.md: Nek5000 os7000, Re = 7000, alpha = 1.
TEST(OrrSommerfeldTemporal, Nek5000Re7000) {
  OrrSommerfeld os(7000);
  const cdouble w = os.temporal_mode(1.0).omega;
  std::printf("Re=7000: omega = %.13f %+.13fi (ref 0.25292936546 + 0.00171539180i)\n", w.real(), w.imag());
  // the reference has 11 decimals (rounding 5e-12); measured 1.5e-12 and 2.9e-12
  EXPECT_NEAR(w.real(), 0.25292936546, 1e-11);
  EXPECT_NEAR(w.imag(), 0.00171539180, 1e-11);
}

// REFERENCES.md: spectralDNS demo, Re = 8000, alpha = 1, c = 0.2470750606 + 0.0026644127i.
// The demo's value differs from our converged one by 2.3e-9 in Im c (a demo resolution);
// the test uses the project's accuracy target 1e-8.
TEST(OrrSommerfeldTemporal, SpectralDns8000) {
  OrrSommerfeld os(8000);
  const cdouble c = os.temporal_mode(1.0).omega;
  std::printf("Re=8000: c = %.12f %+.12fi (ref 0.2470750606 + 0.0026644127i), diff %.2e\n", c.real(), c.imag(),
              std::abs(c - cdouble(0.2470750606, 0.0026644127)));
  EXPECT_NEAR(c.real(), 0.2470750606, 1e-8);
  EXPECT_NEAR(c.imag(), 0.0026644127, 1e-8);
}

// REFERENCES.md: Orszag (1971) critical point Re = 5772.22, alpha = 1.02056, Im c = 0, c = 0.264002.
TEST(OrrSommerfeldTemporal, NeutralPoint) {
  OrrSommerfeld os(5772.22);
  const cdouble c = os.temporal_mode(1.02056).omega / 1.02056;
  std::printf("Re=5772.22 alpha=1.02056: c = %.9f %+.3ei\n", c.real(), c.imag());
  // Rounding of the published Re (0.005) moves Im c by ~2e-9; measured Im c = -3.0e-9, and
  // c_r 2.6e-7 from the published six decimals (rounding 5e-7).
  EXPECT_NEAR(c.imag(), 0.0, 3e-8);
  EXPECT_NEAR(c.real(), 0.264002, 1e-6);
  // Slightly below/above the critical Re the mode is stable/unstable.
  EXPECT_LT(OrrSommerfeld(5700).temporal_mode(1.02056).omega.imag(), 0.0);
  EXPECT_GT(OrrSommerfeld(5850).temporal_mode(1.02056).omega.imag(), 0.0);
}

// Eigenfunction: boundary conditions, normalisation, symmetry, and the ODE (32) residual
// at random points (seed printed).
TEST(OrrSommerfeldTemporal, EigenfunctionSolvesOdeAndBcs) {
  const double re = 1e4;
  OrrSommerfeld os(re);
  const OsMode m = os.temporal_mode(1.0);
  double bc0 = 0, bc1 = 0;
  for (double y : {-1.0, 1.0}) bc0 = std::max(bc0, std::abs(m.phi(y, 0))), bc1 = std::max(bc1, std::abs(m.phi(y, 1)));
  // normalisation: max |phi'| = 1 and phase: phi''(-1) real positive
  double mx = 0.0;
  for (int k = 0; k <= 4000; ++k) mx = std::max(mx, std::abs(m.phi(-1.0 + k / 2000.0, 1)));
  const cdouble w = m.phi(-1.0, 2);
  const double even = std::abs(m.phi(0.3) - m.phi(-0.3));
  std::printf("temporal TS eigenfunction: |phi(+-1)| %.1e, |phi'(+-1)| %.1e, max|phi'| - 1 = %.1e (sampled), "
              "Im phi''(-1)/|phi''| %.1e, |phi(0.3) - phi(-0.3)| %.1e\n",
              bc0, bc1, mx - 1, std::abs(w.imag()) / std::abs(w), even);
  EXPECT_LT(bc0, 3e-15);   // measured 3.1e-16
  EXPECT_LT(bc1, 5e-13);   // measured 7.7e-14
  EXPECT_NEAR(mx, 1.0, 1e-6);  // the maximum is sampled on a grid of 4001 points: measured -5.6e-7
  EXPECT_GT(w.real(), 0.0);
  EXPECT_LT(std::abs(w.imag()), 4e-15 * std::abs(w));  // measured 3.9e-16
  // TS mode: phi even in y
  EXPECT_LT(even, 1e-12);   // measured 1.9e-13
  // The residual is checked on a dense grid of 2001 points, so that its worst value does not
  // depend on where random points fall (20 random points gave 8e-11..6e-10 from run to run,
  // the larger ones near a wall), and at 20 random points besides (seed printed).
  const cdouble a = m.alpha, om = m.omega, i(0, 1);
  const auto residual = [&](double y) {
    const double U = 1 - y * y, Upp = -2;
    const cdouble p0 = m.phi(y, 0), p2 = m.phi(y, 2), p4 = m.phi(y, 4);
    const cdouble visc = (p4 - 2.0 * a * a * p2 + a * a * a * a * p0) / re;
    const cdouble conv = i * (a * U - om) * (p2 - a * a * p0);
    const cdouble res = visc - conv + i * a * Upp * p0;
    const double scale = std::abs(visc) + std::abs(conv) + std::abs(a * Upp * p0);
    return std::abs(res) / scale;
  };
  double interior = 0, whole = 0;  // |y| <= 0.99, and the whole grid including the walls
  for (int k = 0; k <= 2000; ++k) {
    const double y = -1.0 + k / 1000.0, r = residual(y);
    whole = std::max(whole, r);
    if (std::abs(y) <= 0.99) interior = std::max(interior, r);
  }
  const unsigned seed = std::random_device{}();
  std::printf("EigenfunctionSolvesOdeAndBcs: seed %u\n", seed);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  double random = 0;
  for (int k = 0; k < 20; ++k) random = std::max(random, residual(uni(gen)));
  std::printf("ODE (32) residual relative to its terms on 2001 grid points: %.1e for |y| <= 0.99, %.1e with "
              "the walls; %.1e at 20 random points\n", interior, whole, random);
  EXPECT_LT(interior, 5e-9);  // measured 5.9e-10, near |y| = 0.99
  EXPECT_LT(whole, 1e-7);   // measured 1.4e-8, at y = -1 (the fourth derivative's largest error)
  EXPECT_LT(random, 1e-7);  // bounded by the whole grid's value
}

// REFERENCES.md self-check: omega(alpha = 1) fed as a complex frequency returns alpha = 1.
TEST(OrrSommerfeldSpatial, RoundTripTemporalToSpatial) {
  OrrSommerfeld os(1e4);
  const cdouble w = os.temporal_mode(1.0).omega;
  const OsMode s = os.spatial_mode(w);
  std::printf("round trip: alpha = %.14f %+.3ei\n", s.alpha.real(), s.alpha.imag());
  EXPECT_NEAR(s.alpha.real(), 1.0, 1e-13);  // measured: exact (0) to double precision
  EXPECT_NEAR(s.alpha.imag(), 0.0, 1e-13);
}

// Resolution study: alpha_TS(omega = 0.22) changes < 4e-11 between n and n + 20 (n = 60..140),
// and at the ends of the paper's band, omega = 0.15 and 0.30, the default n = 100 agrees with
// n = 120 and 140 to 1e-11 (the accuracy target is 1e-8 on alpha for omega in [0.15, 0.30]).
TEST(OrrSommerfeldSpatial, ConvergenceInN) {
  cdouble prev;
  for (int n = 60; n <= 140; n += 20) {
    const cdouble a = OrrSommerfeld(1e4, {n}).spatial_mode(0.22).alpha;
    std::printf("n = %3d: alpha(0.22) = %.14f %+.14fi\n", n, a.real(), a.imag());
    if (n > 60) {
      EXPECT_LT(std::abs(a - prev), 4e-11) << "n = " << n;  // measured at most 4.5e-12 (n = 60 -> 80)
    }
    prev = a;
  }
  for (double w : {0.15, 0.30}) {
    const cdouble a = OrrSommerfeld(1e4).spatial_mode(w).alpha;
    for (int n : {120, 140}) {
      const cdouble b = OrrSommerfeld(1e4, {n}).spatial_mode(w).alpha;
      std::printf("omega = %.2f: |alpha(n=%d) - alpha(n=100)| = %.2e\n", w, n, std::abs(b - a));
      EXPECT_LT(std::abs(b - a), 1e-11) << "omega = " << w << ", n = " << n;  // measured at most 1.2e-12
    }
  }
}

// The companion linearisation (second discretisation: phi and chi collocated separately)
// agrees with the polished Newton root on the temporal discretisation.
TEST(OrrSommerfeldSpatial, SpectrumAgreesWithPolishedMode) {
  OrrSommerfeld os(1e4);
  for (double w : {0.15, 0.22, 0.30}) {
    const cdouble a = os.spatial_mode(w).alpha;
    const cdouble b = nearest(os.spatial_spectrum(w), a);
    std::printf("omega = %.2f: polished %.12f %+.12fi, companion differs by %.2e\n", w, a.real(), a.imag(),
                std::abs(a - b));
    EXPECT_LT(std::abs(a - b), 3e-12);  // measured at most 3.5e-13
  }
}

// The spatial spectrum is computed on the even and odd subspaces separately: the near-degenerate
// centre-mode pair of Orszag's table (one even, one odd phi) fed back as complex frequencies must
// both give alpha = 1 in the spatial spectrum.
TEST(OrrSommerfeldSpatial, SpectrumHasEvenAndOddModes) {
  OrrSommerfeld os(1e4);
  const auto tspec = os.temporal_spectrum(1.0);
  for (cdouble r : {cdouble(0.96463092, -0.03516728), cdouble(0.96464251, -0.03518658)}) {
    const cdouble w = nearest(tspec, r);
    const cdouble a = nearest(os.spatial_spectrum(w), 1.0);
    std::printf("omega = %.8f %+.8fi: spatial alpha = %.10f %+.2ei\n", w.real(), w.imag(), a.real(), a.imag());
    EXPECT_LT(std::abs(a - 1.0), 2e-13);  // measured 2.0e-14, 3.2e-15
  }
  EXPECT_EQ(os.spatial_spectrum(0.22).size(), 4u * 99u);
}

// Paper (text after Fig. 3 / REFERENCES.md): Re = 1e4, omega = 0.22: growth about 1.08 per 2 pi,
// a phase change of about 9240 degrees over x = 170.
TEST(OrrSommerfeldSpatial, PaperGrowthAtOmega022) {
  OrrSommerfeld os(1e4);
  const OsMode m = os.spatial_mode(0.22);
  const double phase_deg = m.alpha.real() * 170.0 * 180.0 / M_PI;
  std::printf("omega=0.22: alpha = %.12f %+.12fi, growth/2pi = %.6f, phase over 170 = %.1f deg\n", m.alpha.real(),
              m.alpha.imag(), m.growth_per_2pi(), phase_deg);
  EXPECT_NEAR(m.growth_per_2pi(), 1.08, 0.005);
  EXPECT_NEAR(phase_deg, 9240.0, 5.0);  // "about 9240" (rounding 5); measured 9240.8
  EXPECT_LT(m.alpha.imag(), 0.0);
  // spatial eigenfunction (complex alpha) also satisfies the BCs and eq. (32)
  const double sbc1 = std::abs(m.phi(-1.0, 1)), sbc0 = std::abs(m.phi(1.0, 0));
  const cdouble a = m.alpha, om = m.omega, i(0, 1);
  double worst = 0;
  for (double y : {-0.95, -0.6, -0.2, 0.1, 0.5, 0.9}) {
    const double U = 1 - y * y;
    const cdouble p0 = m.phi(y, 0), p2 = m.phi(y, 2), p4 = m.phi(y, 4);
    const cdouble visc = (p4 - 2.0 * a * a * p2 + a * a * a * a * p0) / 1e4;
    const cdouble conv = i * (a * U - om) * (p2 - a * a * p0);
    const cdouble res = visc - conv - 2.0 * i * a * p0;
    worst = std::max(worst, std::abs(res) / (std::abs(visc) + std::abs(conv) + std::abs(2.0 * a * p0)));
  }
  std::printf("spatial eigenfunction: |phi'(-1)| %.1e, |phi(1)| %.1e, ODE residual %.1e\n", sbc1, sbc0, worst);
  EXPECT_LT(sbc1, 2e-12);   // measured 2.1e-13
  EXPECT_LT(sbc0, 1e-15);   // measured 9.5e-17
  EXPECT_LT(worst, 2e-9);  // measured 3.6e-10
}

// spatial_mode_for_alpha_r (inlet disturbances, eq. (31)): the mode has Re alpha = alpha_r and a
// real omega; checked by the other solvers: the spatial solver at that omega returns the same
// alpha, the companion spectrum contains it, and the temporal solver (ZGEEV) at that complex
// alpha has omega in its spectrum. Also Gaster's relation alpha_i ~ -omega_i,T / c_g.
TEST(OrrSommerfeldSpatial, ModeForAlphaR) {
  OrrSommerfeld os(1e4);
  for (double ar : {0.6, 0.8, 1.0, 1.2, 1.3}) {
    const OsMode c = os.spatial_mode_for_alpha_r(ar);
    std::printf("alpha_r = %.1f: Re alpha - alpha_r = %.1e\n", ar, c.alpha.real() - ar);
    EXPECT_NEAR(c.alpha.real(), ar, 5e-13);  // measured at most 8.6e-14
    EXPECT_EQ(c.omega.imag(), 0.0);
    const OsMode s = os.spatial_mode(c.omega);
    const cdouble e = nearest(os.spatial_spectrum(c.omega), s.alpha);
    const cdouble wt = nearest(os.temporal_spectrum(c.alpha), c.omega);
    std::printf("alpha_r = %.1f: omega = %.12f, alpha = %.12f %+.12fi; spatial %.1e, companion %.1e, temporal %.1e\n",
                ar, c.omega.real(), c.alpha.real(), c.alpha.imag(), std::abs(s.alpha - c.alpha), std::abs(e - s.alpha),
                std::abs(wt - c.omega));
    // measured at most 2.1e-13, 1.1e-12, 1.6e-13
    EXPECT_LT(std::abs(s.alpha - c.alpha), 2e-12) << "alpha_r = " << ar;
    EXPECT_LT(std::abs(e - s.alpha), 1e-11) << "alpha_r = " << ar;
    EXPECT_LT(std::abs(wt - c.omega), 2e-12) << "alpha_r = " << ar;
  }
  // Gaster (1962): at alpha_r = 1 the temporal growth rate over the group velocity.
  const OsMode t = os.temporal_mode(1.0);
  const double cg = (os.temporal_mode(1.0 + 1e-4).omega.real() - os.temporal_mode(1.0 - 1e-4).omega.real()) / 2e-4;
  const double gaster = -t.omega.imag() / cg, exact = os.spatial_mode_for_alpha_r(1.0).alpha.imag();
  std::printf("Gaster: alpha_i = %.6f, -omega_i/c_g = %.6f (difference %.1e)\n", exact, gaster, exact - gaster);
  EXPECT_NEAR(exact, gaster, 2e-4);  // an approximation (first order in the growth rate): measured 7.3e-5
}

// The simple criterion "smallest Im alpha among Re alpha > 0, 0 < c_r < 1" picks the TS mode
// inside the unstable band but not outside it (a centre mode is less damped at omega = 0.30),
// which is why spatial_mode continues from the temporal TS mode instead.
TEST(OrrSommerfeldSpatial, SimpleCriterionOnlyInsideUnstableBand) {
  OrrSommerfeld os(1e4);
  auto simple = [&](double w) {
    cdouble best(0, 1e300);
    for (cdouble a : os.spatial_spectrum(w)) {
      const double cr = (w / a).real();
      if (a.real() > 0 && cr > 0 && cr < 1 && std::abs(a.imag()) < a.real() && a.imag() < best.imag()) best = a;
    }
    return best;
  };
  for (double w : {0.18, 0.22, 0.26}) {
    const double d = std::abs(simple(w) - os.spatial_mode(w).alpha);
    std::printf("omega = %.2f: simple criterion vs TS mode %.1e\n", w, d);
    EXPECT_LT(d, 3e-12) << w;  // measured at most 5.7e-13
  }
  const cdouble ts = os.spatial_mode(0.30).alpha, other = simple(0.30);
  std::printf("omega = 0.30: TS alpha = %.8f %+.8fi, least damped candidate %.8f %+.8fi (c_r = %.3f)\n", ts.real(),
              ts.imag(), other.real(), other.imag(), (0.30 / other).real());
  EXPECT_GT(std::abs(other - ts), 0.1);
  EXPECT_GT((0.30 / other).real(), 0.8);  // a centre mode
}

// Briggs–Bers: the TS branch is downstream-travelling, Im alpha increases with Im omega.
TEST(OrrSommerfeldSpatial, TsBranchIsDownstream) {
  OrrSommerfeld os(1e4);
  double prev = -1e300;
  for (double s : {0.0, 0.02, 0.04, 0.08}) {
    const double ai = os.spatial_mode(cdouble(0.22, s)).alpha.imag();
    std::printf("omega = 0.22 + %.2fi: Im alpha = %.6f\n", s, ai);
    EXPECT_GT(ai, prev);
    prev = ai;
  }
  EXPECT_GT(prev, 0.0);
}

// Neutral frequencies at Re = 1e4 (paper: instability for omega in about [0.17, 0.27]).
TEST(OrrSommerfeldSpatial, NeutralFrequenciesRe1e4) {
  OrrSommerfeld os(1e4);
  const auto nf = os.neutral_frequencies();
  std::printf("neutral frequencies at Re = 1e4:");
  for (double w : nf) std::printf(" %.10f", w);
  std::printf("\n");
  ASSERT_EQ(nf.size(), 2u);
  // the paper gives two digits (rounding 0.005); measured 0.169619, 0.269876
  EXPECT_NEAR(nf[0], 0.17, 0.005);
  EXPECT_NEAR(nf[1], 0.27, 0.005);
  // each is neutral for the TS mode found by the spectrum criterion, unstable between, stable outside
  for (double w : nf) {
    const double ai = std::abs(os.spatial_mode(w).alpha.imag());
    std::printf("|Im alpha| at the neutral frequency %.6f: %.1e\n", w, ai);
    EXPECT_LT(ai, 1e-12);  // measured at most 1.4e-13
  }
  EXPECT_LT(os.spatial_mode(0.5 * (nf[0] + nf[1])).alpha.imag(), 0.0);
  EXPECT_GT(os.spatial_mode(nf[0] - 0.01).alpha.imag(), 0.0);
  EXPECT_GT(os.spatial_mode(nf[1] + 0.01).alpha.imag(), 0.0);
  // below the critical Reynolds number there is none
  EXPECT_TRUE(OrrSommerfeld(5000).neutral_frequencies().empty());
}

// Orszag's critical point (Re_c = 5772.22, alpha_c = 1.02056, c = 0.264002) seen from the spatial
// side: just above Re_c the unstable band is a narrow interval around omega_c = alpha_c c_c, just
// below it there is none.
TEST(OrrSommerfeldSpatial, NeutralBandOpensAtCriticalReynolds) {
  const double wc = 1.02056 * 0.264002;
  double width = 1.0;
  // At 5775 the band (width ~0.004) lies strictly between the scan points 0.265 and 0.275.
  for (double re : {5800.0, 5775.0}) {
    const auto above = OrrSommerfeld(re).neutral_frequencies(0.205, 0.355);
    std::printf("Re = %g: neutral frequencies", re);
    for (double w : above) std::printf(" %.8f", w);
    std::printf(" (omega_c = %.6f)\n", wc);
    ASSERT_EQ(above.size(), 2u);
    EXPECT_LT(above[0], wc);
    EXPECT_GT(above[1], wc);
    EXPECT_LT(above[1] - above[0], width);
    width = above[1] - above[0];
  }
  EXPECT_LT(width, 0.01);
  EXPECT_TRUE(OrrSommerfeld(5750).neutral_frequencies(0.2, 0.35).empty());
}

// The TS anchor (wall family, c_r < 0.6) over a range of Re: at Re = 1e5 the least stable temporal
// mode at alpha = 1 is a centre mode, which must not be taken. Each neutral frequency found is
// checked with the temporal solver (ZGEEV at the real alpha): omega is in its spectrum.
TEST(OrrSommerfeldSpatial, TsAnchorOverReynoldsRange) {
  EXPECT_TRUE(OrrSommerfeld(1000).neutral_frequencies().empty());
  for (double re : {2e4, 1e5}) {
    OrrSommerfeld os(re);
    const auto nf = os.neutral_frequencies();
    std::printf("Re = %g: neutral frequencies", re);
    for (double w : nf) std::printf(" %.8f", w);
    std::printf("\n");
    ASSERT_EQ(nf.size(), 2u) << "Re = " << re;
    for (double w : nf) {
      const OsMode m = os.spatial_mode(w);
      EXPECT_LT(std::abs(m.alpha.imag()), 1e-9);
      EXPECT_LT((m.omega / m.alpha).real(), 0.6);  // wall (TS) family, not a centre mode
      const cdouble wt = nearest(os.temporal_spectrum(m.alpha.real()), w);
      EXPECT_LT(std::abs(wt - w), 1e-9) << "Re = " << re << ", omega = " << w;
    }
  }
}

TEST(OrrSommerfeldInput, BadInputNamesParameter) {
  auto expect_error = [](auto f, const std::string& name) {
    try {
      f();
      ADD_FAILURE() << "no InputError for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expect_error([] { OrrSommerfeld(0.0); }, "re");
  expect_error([] { OrrSommerfeld(-5.0); }, "re");
  expect_error([] { OrrSommerfeld(std::nan("")); }, "re");
  expect_error([] { OrrSommerfeld(1e4, {19}); }, "n");
  OrrSommerfeld os(1e4, {40});
  const double nan = std::nan("");
  expect_error([&] { os.temporal_mode(cdouble(nan, 0)); }, "alpha");
  expect_error([&] { os.temporal_spectrum(cdouble(1, nan)); }, "alpha");
  expect_error([&] { os.spatial_mode(nan); }, "omega");
  expect_error([&] { os.spatial_spectrum(nan); }, "omega");
  expect_error([&] { os.spatial_mode(-0.2); }, "omega");
  expect_error([&] { os.spatial_mode_for_alpha_r(nan); }, "alpha_r");
  expect_error([&] { os.neutral_frequencies(0.3, 0.2); }, "omega_min");
  const OsMode m = os.temporal_mode(1.0);
  expect_error([&] { m.phi(1.5); }, "y");
  expect_error([&] { m.phi(0.0, 5); }, "deriv");
}
