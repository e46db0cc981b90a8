#include "riderless/gains/segment_proof.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <optional>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "bounded_matrix.h"

namespace riderless::gains {
namespace {

using Eigen::MatrixXd;
using proof::BoundedMatrix;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kUnitRoundoff = 0x1p-53;

// A matrix polynomial on a piece, s ∈ [0, 1], by its *scaled* Bernstein coefficients:
// P(s) = Σ_k c_k·s^k·(1 − s)^(d−k). The Bernstein coefficient is c_k / C(d, k) > 0 times
// c_k, so it is negative definite exactly when c_k is; the scaled form needs no division
// (products and degree elevation are sums of products, which BoundedMatrix bounds).
using Poly = std::vector<BoundedMatrix>;

// The same polynomial one degree up (times (1 − s) + s).
Poly Elevated(const Poly& p) {
  Poly out{p.front()};
  for (size_t k = 1; k < p.size(); ++k) out.push_back(p[k - 1] + p[k]);
  out.push_back(p.back());
  return out;
}

Poly ElevatedTo(Poly p, size_t degree) {
  while (p.size() < degree + 1) p = Elevated(p);
  return p;
}

template <typename Op>
Poly Combine(const Poly& a, const Poly& b, Op op) {
  const size_t d = std::max(a.size(), b.size()) - 1;
  const Poly x = ElevatedTo(a, d), y = ElevatedTo(b, d);
  Poly out;
  for (size_t k = 0; k <= d; ++k) out.push_back(op(x[k], y[k]));
  return out;
}

Poly operator+(const Poly& a, const Poly& b) {
  return Combine(a, b, [](const BoundedMatrix& x, const BoundedMatrix& y) { return x + y; });
}
Poly operator-(const Poly& a, const Poly& b) {
  return Combine(a, b, [](const BoundedMatrix& x, const BoundedMatrix& y) { return x - y; });
}

// The product: in the scaled basis c_k = Σ_{i+j=k} a_i·b_j.
Poly operator*(const Poly& a, const Poly& b) {
  Poly out;
  for (size_t k = 0; k + 2 <= a.size() + b.size(); ++k) {
    std::optional<BoundedMatrix> sum;
    for (size_t i = 0; i < a.size(); ++i) {
      if (k < i || k - i >= b.size()) continue;
      const BoundedMatrix term = a[i] * b[k - i];
      sum = sum ? *sum + term : term;
    }
    out.push_back(*sum);
  }
  return out;
}

template <typename Op>
Poly Map(const Poly& p, Op op) {
  Poly out;
  for (const BoundedMatrix& c : p) out.push_back(op(c));
  return out;
}

Poly Times(const Poly& p, const BoundedMatrix& scalar) {
  return Map(p, [&](const BoundedMatrix& c) { return c.Times(scalar); });
}
Poly Transposed(const Poly& p) {
  return Map(p, [](const BoundedMatrix& c) { return c.transpose(); });
}

Poly Blocks(const Poly& a, const Poly& b, const Poly& c, const Poly& d) {
  const size_t n = std::max({a.size(), b.size(), c.size(), d.size()}) - 1;
  const Poly pa = ElevatedTo(a, n), pb = ElevatedTo(b, n), pc = ElevatedTo(c, n),
             pd = ElevatedTo(d, n);
  Poly out;
  for (size_t k = 0; k <= n; ++k) out.push_back(BoundedMatrix::Blocks(pa[k], pb[k], pc[k], pd[k]));
  return out;
}

double Binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;  // exact for these small n
  return c;
}

// Y as the controller factors it: Eigen's LLT reads the lower triangle only.
MatrixXd LowerSymmetric(const Matrix4& y) {
  MatrixXd out = y;
  for (int i = 0; i < 4; ++i) {
    for (int k = i + 1; k < 4; ++k) out(i, k) = out(k, i);
  }
  return out;
}

// The schedule's numbers on one segment, and the design constants, as exact inputs.
struct SegmentInputs {
  BoundedMatrix va, vb;        // the segment's speeds
  BoundedMatrix ya, yb;        // Y at its ends
  BoundedMatrix ka, kb;        // K̄ at its ends ("paper"), or K ("linear-K")
  Matrix4 ya_plain, yb_plain;  // the same, for the normalisation (any W is sound)
  bool linear_k = false;
};

struct DesignInputs {
  BoundedMatrix a0, a1, a2, b;
  BoundedMatrix rho, two_alpha, minus_r, s, c;
};

// The matrix polynomials of one piece [t0, t1] of a segment (t0, t1 dyadic, so 1 − t is
// exact): the local parameter s ∈ [0, 1] runs over v = v(t0) … v(t1).
struct PiecePolys {
  Poly y, m;
  BoundedMatrix h = BoundedMatrix::Scalar(0.0);   // v_j+1 − v_j
  BoundedMatrix dy = BoundedMatrix::Scalar(0.0);  // Y_j+1 − Y_j
};

PiecePolys BuildPiece(const SegmentInputs& in, const DesignInputs& d, double t0, double t1) {
  const BoundedMatrix T0 = BoundedMatrix::Scalar(t0), T1 = BoundedMatrix::Scalar(t1);
  const BoundedMatrix U0 = BoundedMatrix::Scalar(1.0 - t0), U1 = BoundedMatrix::Scalar(1.0 - t1);
  PiecePolys p;
  p.h = in.vb - in.va;
  const BoundedMatrix p0 = in.va + p.h.Times(T0), p1 = in.va + p.h.Times(T1);
  auto a_at = [&](const BoundedMatrix& v) { return d.a0 + d.a1.Times(v) + d.a2.Times(v.Times(v)); };
  // A(v) = A0 + A1·v + A2·v² has Bernstein coefficients A(p0), its blossom
  // A0 + A1·(p0 + p1)/2 + A2·p0·p1, A(p1); scaled: the middle one twice.
  const BoundedMatrix q = p0.Times(p1);
  const Poly a{a_at(p0), d.a0 + d.a0 + d.a1.Times(p0 + p1) + d.a2.Times(q + q), a_at(p1)};
  p.y = {in.ya.Times(U0) + in.yb.Times(T0), in.ya.Times(U1) + in.yb.Times(T1)};
  const Poly k{in.ka.Times(U0) + in.kb.Times(T0), in.ka.Times(U1) + in.kb.Times(T1)};
  const Poly kbar = in.linear_k ? k * p.y : k;
  p.m = a * p.y + Poly{d.b} * kbar;
  p.dy = in.yb - in.ya;
  return p;
}

// A condition's polynomial on a piece, and how its coefficients are normalised for the
// report (the rate family is proved multiplied by h > 0, so that nothing is divided).
struct ConditionPoly {
  Poly p;
  double per = 1.0;  // the reported margin is the bound divided by this (> 0)
};

std::array<ConditionPoly, kProofConditions> Conditions(const PiecePolys& pp, const DesignInputs& d) {
  const Poly mt = Transposed(pp.m);
  const Poly l = pp.m + mt;
  const Poly lyapunov = Times(l + Times(pp.y, d.two_alpha), pp.h);  // h·(L + 2αY)
  const BoundedMatrix slope = pp.dy.Times(d.rho);                    // h·ρ·Y'
  const Poly ry = Times(pp.y, d.minus_r);
  const Poly ls = Times(l, d.s);
  const Poly skew = Times(pp.m - mt, d.c);
  const Poly skew_t = Times(mt - pp.m, d.c);
  const double h = pp.h.value()(0, 0);
  return {{{Map(pp.y, [](const BoundedMatrix& c) { return -c; }), 1.0},
           {lyapunov + Poly{slope}, h},
           {lyapunov - Poly{slope}, h},
           {Blocks(ry, pp.m, mt, ry), 1.0},
           {Blocks(ls, skew, skew_t, ls), 1.0}}};
}

// W = chol(Y(v_mid))⁻¹, lower triangular with a non-zero diagonal: exactly invertible, so
// W·F·Wᵀ ≺ 0 ⇔ F ≺ 0 whatever rounding went into W; W·Y(v_mid)·Wᵀ ≈ I makes the margins
// scale-free. For an 8×8 block matrix, diag(W, W).
MatrixXd Normaliser(const SegmentInputs& in, double t_mid) {
  const Matrix4 y = (1.0 - t_mid) * in.ya_plain + t_mid * in.yb_plain;
  const Eigen::LLT<Matrix4> llt(0.5 * (y + y.transpose()));
  Matrix4 w = Matrix4::Identity();
  if (llt.info() == Eigen::Success) {
    w = llt.matrixL().solve(Matrix4::Identity());
    for (int i = 0; i < 4; ++i) {
      for (int k = i + 1; k < 4; ++k) w(i, k) = 0.0;
      if (w(i, i) == 0.0 || !std::isfinite(w(i, i))) return Matrix4::Identity();
    }
  }
  return w;
}

struct ConditionResult {
  bool proved = false;
  double margin = -std::numeric_limits<double>::infinity();  // worst normalised bound
  double estimate = -std::numeric_limits<double>::infinity();  // worst normalised estimate
};

// Every coefficient of `cp`, congruent by W, negative definite? The bounds and estimates are
// normalised: divided by C(d, k) (back to the Bernstein coefficient) and by cp.per.
ConditionResult ProveCondition(const ConditionPoly& cp, const MatrixXd& w4) {
  const int n = cp.p.front().rows();
  MatrixXd w = MatrixXd::Zero(n, n);
  for (int b = 0; b < n / 4; ++b) w.block(4 * b, 4 * b, 4, 4) = w4;
  const BoundedMatrix W = BoundedMatrix::Exact(w), Wt = BoundedMatrix::Exact(w.transpose());
  const int d = static_cast<int>(cp.p.size()) - 1;
  ConditionResult r;
  r.proved = true;
  for (int k = 0; k <= d; ++k) {
    const proof::EigenvalueBound e = proof::MaxEigenvalueBound((W * cp.p[k] * Wt).Symmetrized());
    // Normalised outward: a negative bound divided by a positive number and nudged up.
    const double per = cp.per * Binomial(d, k);
    r.estimate = std::max(r.estimate, e.estimate / per);
    if (!e.proved) {
      r.proved = false;
      continue;
    }
    r.margin = std::max(r.margin, e.bound / per * (1.0 - 8 * kUnitRoundoff));
  }
  return r;
}

// λ_max of W·F(s = ½)·Wᵀ in plain double arithmetic: F(½) = 2^−d·Σ c_k. Clearly positive
// means the condition fails inside the piece, and halving it cannot help.
double MidpointEstimate(const ConditionPoly& cp, const MatrixXd& w4) {
  MatrixXd f = cp.p.front().value();
  for (size_t k = 1; k < cp.p.size(); ++k) f += cp.p[k].value();
  f *= std::ldexp(1.0, -static_cast<int>(cp.p.size() - 1)) / cp.per;
  const int n = static_cast<int>(f.rows());
  MatrixXd w = MatrixXd::Zero(n, n);
  for (int b = 0; b < n / 4; ++b) w.block(4 * b, 4 * b, 4, 4) = w4;
  const MatrixXd x = w * f * w.transpose();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (x + x.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(n - 1);
}

struct Recursion {
  const SegmentInputs& in;
  const DesignInputs& d;
  double v_lo, v_hi;
  int min_halvings, max_halvings;
  SegmentProof* out;
};

// Proves the conditions still `open` on [t0, t1], halving where a coefficient is not
// negative; records margins, pieces and the first failure in rec.out.
void ProvePiece(const Recursion& rec, double t0, double t1, int depth,
                std::array<bool, kProofConditions> open) {
  SegmentProof& out = *rec.out;
  if (!out.failed.empty()) return;  // the segment is already unproved
  if (depth < rec.min_halvings) {
    ProvePiece(rec, t0, 0.5 * (t0 + t1), depth + 1, open);
    ProvePiece(rec, 0.5 * (t0 + t1), t1, depth + 1, open);
    return;
  }
  const auto conditions = Conditions(BuildPiece(rec.in, rec.d, t0, t1), rec.d);
  const double t_mid = 0.5 * (t0 + t1);
  const MatrixXd w = Normaliser(rec.in, t_mid);
  std::array<bool, kProofConditions> halve{};
  bool any = false;
  for (int c = 0; c < kProofConditions; ++c) {
    if (!open[c]) continue;
    const ConditionResult r = ProveCondition(conditions[c], w);
    if (r.proved) {
      out.margins[c] = std::max(out.margins[c], r.margin);
      continue;
    }
    const double mid = MidpointEstimate(conditions[c], w);
    if (depth < rec.max_halvings && !(mid >= 0.0)) {
      halve[c] = any = true;
      continue;
    }
    out.failed = ToString(static_cast<ProofCondition>(c));
    out.failed_lo = rec.v_lo + t0 * (rec.v_hi - rec.v_lo);
    out.failed_hi = rec.v_lo + t1 * (rec.v_hi - rec.v_lo);
    out.failed_estimate = std::max(mid, r.estimate);
    return;
  }
  if (!any) {
    ++out.pieces;
    return;
  }
  ProvePiece(rec, t0, t_mid, depth + 1, halve);
  ProvePiece(rec, t_mid, t1, depth + 1, halve);
}

SegmentProof ProveSegment(const GainSchedule& s, const DesignInputs& d, int j, const ProofOptions& o) {
  const bool linear_k = s.interpolation == Interpolation::kLinearK;
  const auto& ka = linear_k ? s.K : s.Kbar;
  const SegmentInputs in{BoundedMatrix::Scalar(s.speeds[j]),     BoundedMatrix::Scalar(s.speeds[j + 1]),
                         BoundedMatrix::Exact(LowerSymmetric(s.Y[j])),
                         BoundedMatrix::Exact(LowerSymmetric(s.Y[j + 1])),
                         BoundedMatrix::Exact(ka[j]),            BoundedMatrix::Exact(ka[j + 1]),
                         LowerSymmetric(s.Y[j]),                 LowerSymmetric(s.Y[j + 1]),
                         linear_k};
  SegmentProof out;
  out.segment = j;
  out.v_lo = s.speeds[j];
  out.v_hi = s.speeds[j + 1];
  out.margins.fill(-std::numeric_limits<double>::infinity());
  out.pieces = 0;
  std::array<bool, kProofConditions> all;
  all.fill(true);
  ProvePiece(Recursion{in, d, out.v_lo, out.v_hi, o.min_halvings, std::max(o.max_halvings, o.min_halvings), &out},
             0.0, 1.0, 0, all);
  out.proved = out.failed.empty();
  if (!out.proved) {
    out.margins.fill(kNaN);
    out.margin = kNaN;
  } else {
    out.margin = *std::max_element(out.margins.begin(), out.margins.end());
  }
  return out;
}

}  // namespace

const char* ToString(ProofCondition condition) {
  switch (condition) {
    case ProofCondition::kPositivity: return "positivity (7)";
    case ProofCondition::kRatePlus: return "rate (8) +rho";
    case ProofCondition::kRateMinus: return "rate (8) -rho";
    case ProofCondition::kDisk: return "disk (9)";
    case ProofCondition::kSector: return "sector (10)";
  }
  return "?";
}

const char* Key(ProofCondition condition) {
  switch (condition) {
    case ProofCondition::kPositivity: return "positivity";
    case ProofCondition::kRatePlus: return "rate_plus";
    case ProofCondition::kRateMinus: return "rate_minus";
    case ProofCondition::kDisk: return "disk";
    case ProofCondition::kSector: return "sector";
  }
  return "?";
}

ProofReport ProveSchedule(const GainSchedule& s, const model::LpvModel& model,
                          const ProofOptions& o) {
  if (o.max_halvings < 0 || o.max_halvings > 20 || o.min_halvings < 0 || o.min_halvings > 10) {
    throw std::invalid_argument(
        "ProveSchedule: max_halvings must be in [0, 20] and min_halvings in [0, 10]");
  }
  const Stopwatch time;
  const DesignParameters& dp = s.design;
  ProofReport rep;
  rep.decay_rate = dp.decay_rate;
  rep.rho = dp.rho;
  rep.zeta = dp.zeta;
  rep.disk_radius = dp.disk_radius;
  const DesignInputs d{BoundedMatrix::Exact(model.A0()),
                       BoundedMatrix::Exact(model.A1()),
                       BoundedMatrix::Exact(model.A2()),
                       BoundedMatrix::Exact(model.B()),
                       BoundedMatrix::Scalar(dp.rho),
                       BoundedMatrix::Scalar(2.0 * dp.decay_rate),  // doubling is exact
                       BoundedMatrix::Scalar(-dp.disk_radius),
                       BoundedMatrix::Scalar(std::sqrt(1.0 - dp.zeta * dp.zeta)),
                       BoundedMatrix::Scalar(dp.zeta)};
  rep.worst_margins.fill(-std::numeric_limits<double>::infinity());
  rep.worst_margin = -std::numeric_limits<double>::infinity();
  for (int j = 0; j + 1 < static_cast<int>(s.speeds.size()); ++j) {
    SegmentProof sp = ProveSegment(s, d, j, o);
    if (sp.proved) {
      for (int c = 0; c < kProofConditions; ++c) {
        rep.worst_margins[c] = std::max(rep.worst_margins[c], sp.margins[c]);
      }
      if (sp.margin > rep.worst_margin) {
        rep.worst_margin = sp.margin;
        rep.worst_segment = j;
      }
      if (sp.pieces > (1 << o.min_halvings)) ++rep.refined_segments;
    } else {
      ++rep.unproved_segments;
    }
    rep.segments.push_back(std::move(sp));
  }
  rep.proved = rep.unproved_segments == 0 && !rep.segments.empty();
  rep.method =
      "On each segment [v_j, v_j+1], with Y and Kbar (K for linear-K) linear in v as the file "
      "interpolates them and M = A(v)Y + B Kbar: (7) Y > 0, (8) M + M^T +- rho dY/dv + "
      "2 alpha Y < 0 (alpha = design.decay_rate), (9) [[-rY, M], [M^T, -rY]] < 0, (10) "
      "[[s(M + M^T), c(M - M^T)], [c(M^T - M), s(M + M^T)]] < 0 for every v in the segment: "
      "each is a matrix polynomial of degree <= 3 in v, proved negative definite through "
      "its Bernstein coefficient matrices (all negative definite => the polynomial is, on the "
      "whole segment). The coefficients are computed from the file's numbers with a bound on "
      "their rounding error (gamma_N times the same sums of magnitudes), made scale-free by "
      "the congruence W = chol(Y(v_mid))^-1, and each is shown negative definite by a "
      "floating-point Cholesky factorisation of (b I - C) with Higham's backward-error bound "
      "(Thm 10.3); no SDP solver is involved. A segment whose coefficients are not all "
      "negative is halved (at most " +
      std::to_string(o.max_halvings) +
      " times). Margin: the proved upper bound on the largest eigenvalue of the normalised "
      "coefficients, 1/s (for (7): of -W Y W^T). Implies: the poles of A(v) + B K(v) have "
      "damping > zeta and modulus < r, and x^T Y(v)^-1 x decays at least as exp(-2 alpha t) for "
      "any speed history in the proved range with |dv/dt| <= rho.";
  rep.time = time.Elapsed();
  return rep;
}

std::vector<std::pair<double, double>> UnprovedRanges(const ProofReport& p) {
  std::vector<std::pair<double, double>> out;
  for (const SegmentProof& sp : p.segments) {
    if (sp.proved) continue;
    if (!out.empty() && out.back().second == sp.v_lo) {
      out.back().second = sp.v_hi;
    } else {
      out.push_back({sp.v_lo, sp.v_hi});
    }
  }
  return out;
}

std::string FormatProofReport(const ProofReport& p) {
  std::ostringstream os;
  os << "  proof between grid points  " << p.segments.size() - p.unproved_segments << " of "
     << p.segments.size() << " segments proved for every v (Bernstein coefficients, "
     << p.refined_segments << " needing halving; " << std::setprecision(3) << p.time.wall_s * 1e3
     << " ms)\n";
  if (p.unproved_segments < static_cast<int>(p.segments.size())) {
    os << "                        worst proved margins (1/s, < 0 holds):";
    for (int c = 1; c < kProofConditions; ++c) {
      os << (c > 1 ? "," : "") << " " << ToString(static_cast<ProofCondition>(c)) << " "
         << std::setprecision(4) << p.worst_margins[c];
    }
    os << " (decay rate " << p.decay_rate << " 1/s in (8))\n";
  }
  int shown = 0;
  for (const SegmentProof& sp : p.segments) {
    if (sp.proved) continue;
    if (++shown > 5) {
      os << "                        ... " << p.unproved_segments - 5 << " more unproved\n";
      break;
    }
    os << std::fixed << std::setprecision(3) << "  NOT PROVED            segment " << sp.segment << " ["
       << sp.v_lo << ", " << sp.v_hi << "] m/s: " << sp.failed << " not proved on ["
       << std::setprecision(6) << sp.failed_lo << ", " << sp.failed_hi
       << "] m/s (largest eigenvalue there " << std::defaultfloat << std::setprecision(3)
       << sp.failed_estimate << " 1/s)\n";
  }
  return os.str();
}

}  // namespace riderless::gains
