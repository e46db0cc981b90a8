#include "riderless/model/whipple.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "riderless/model/require.h"

namespace riderless::model {
namespace {

void Require(bool ok, const char* name, double value, const char* expected) {
  // Quoted: a parameter file's key, as the loader's other messages name keys.
  if (!ok) model::Require(ok, "Whipple parameter ", "'" + std::string(name) + "'", value, expected);
}

// A planar (x–z) inertia tensor [[Ixx, Ixz], [Ixz, Izz]] with Iyy must be positive definite.
void RequireInertia(const char* body, double ixx, double iyy, double izz, double ixz) {
  const bool ok = ixx > 0 && iyy > 0 && izz > 0 && ixx * izz - ixz * ixz > 0;
  if (!ok) {
    std::ostringstream os;
    os << "Whipple parameters: the inertia of body " << body << " (Ixx = " << ixx
       << ", Iyy = " << iyy << ", Izz = " << izz << ", Ixz = " << ixz
       << ") is not positive definite; expected Ixx, Iyy, Izz > 0 and Ixx·Izz > Ixz²";
    throw std::invalid_argument(os.str());
  }
}

void Validate(const WhippleParameters& p) {
  const std::pair<const char*, double> all[] = {
      {"w", p.w},       {"c", p.c},       {"lambda", p.lambda}, {"g", p.g},
      {"rR", p.rR},     {"mR", p.mR},     {"IRxx", p.IRxx},     {"IRyy", p.IRyy},
      {"xB", p.xB},     {"zB", p.zB},     {"mB", p.mB},         {"IBxx", p.IBxx},
      {"IByy", p.IByy}, {"IBzz", p.IBzz}, {"IBxz", p.IBxz},     {"xH", p.xH},
      {"zH", p.zH},     {"mH", p.mH},     {"IHxx", p.IHxx},     {"IHyy", p.IHyy},
      {"IHzz", p.IHzz}, {"IHxz", p.IHxz}, {"rF", p.rF},         {"mF", p.mF},
      {"IFxx", p.IFxx}, {"IFyy", p.IFyy}};
  for (const auto& [name, value] : all) Require(std::isfinite(value), name, value, "a finite number");
  Require(p.w > 0, "w", p.w, "a positive wheelbase (m)");
  Require(p.g > 0, "g", p.g, "positive gravity (m/s²)");
  Require(std::abs(p.lambda) < std::numbers::pi / 2, "lambda", p.lambda,
          "a steer axis tilt in (−π/2, π/2) rad");
  Require(p.rR > 0, "rR", p.rR, "a positive rear wheel radius (m)");
  Require(p.rF > 0, "rF", p.rF, "a positive front wheel radius (m)");
  Require(p.mR > 0, "mR", p.mR, "a positive mass (kg)");
  Require(p.mB > 0, "mB", p.mB, "a positive mass (kg)");
  Require(p.mH > 0, "mH", p.mH, "a positive mass (kg)");
  Require(p.mF > 0, "mF", p.mF, "a positive mass (kg)");
  RequireInertia("R (rear wheel)", p.IRxx, p.IRyy, p.IRxx, 0.0);
  RequireInertia("B (rear body)", p.IBxx, p.IByy, p.IBzz, p.IBxz);
  RequireInertia("H (front fork)", p.IHxx, p.IHyy, p.IHzz, p.IHxz);
  RequireInertia("F (front wheel)", p.IFxx, p.IFyy, p.IFxx, 0.0);
}

}  // namespace

WhippleParameters BenchmarkParameters() {
  WhippleParameters p{};
  p.w = 1.02;
  p.c = 0.08;
  p.lambda = std::numbers::pi / 10.0;
  p.g = 9.81;
  p.rR = 0.3;
  p.mR = 2.0;
  p.IRxx = 0.0603;
  p.IRyy = 0.12;
  p.xB = 0.3;
  p.zB = -0.9;
  p.mB = 85.0;
  p.IBxx = 9.2;
  p.IByy = 11.0;
  p.IBzz = 2.8;
  p.IBxz = 2.4;
  p.xH = 0.9;
  p.zH = -0.7;
  p.mH = 4.0;
  p.IHxx = 0.05892;
  p.IHyy = 0.06;
  p.IHzz = 0.00708;
  p.IHxz = -0.00756;
  p.rF = 0.35;
  p.mF = 3.0;
  p.IFxx = 0.1405;
  p.IFyy = 0.28;
  return p;
}

WhippleMatrices ComputeMCK(const WhippleParameters& p) {
  Validate(p);
  const double sl = std::sin(p.lambda);
  const double cl = std::cos(p.lambda);
  const double IRzz = p.IRxx;
  const double IFzz = p.IFxx;

  // Total mass and centre of mass (A.1–A.3).
  const double mT = p.mR + p.mB + p.mH + p.mF;
  const double xT = (p.xB * p.mB + p.xH * p.mH + p.w * p.mF) / mT;
  const double zT = (-p.rR * p.mR + p.zB * p.mB + p.zH * p.mH - p.rF * p.mF) / mT;

  // Inertia of the whole bicycle about the rear contact point (A.4–A.6).
  const double ITxx = p.IRxx + p.IBxx + p.IHxx + p.IFxx + p.mR * p.rR * p.rR +
                      p.mB * p.zB * p.zB + p.mH * p.zH * p.zH + p.mF * p.rF * p.rF;
  const double ITxz = p.IBxz + p.IHxz - p.mB * p.xB * p.zB - p.mH * p.xH * p.zH +
                      p.mF * p.w * p.rF;
  const double ITzz = IRzz + p.IBzz + p.IHzz + IFzz + p.mB * p.xB * p.xB +
                      p.mH * p.xH * p.xH + p.mF * p.w * p.w;

  // Front assembly A = H + F (A.7–A.12).
  const double mA = p.mH + p.mF;
  const double xA = (p.xH * p.mH + p.w * p.mF) / mA;
  const double zA = (p.zH * p.mH - p.rF * p.mF) / mA;
  const double IAxx = p.IHxx + p.IFxx + p.mH * (p.zH - zA) * (p.zH - zA) +
                      p.mF * (p.rF + zA) * (p.rF + zA);
  const double IAxz = p.IHxz - p.mH * (p.xH - xA) * (p.zH - zA) +
                      p.mF * (p.w - xA) * (p.rF + zA);
  const double IAzz = p.IHzz + IFzz + p.mH * (p.xH - xA) * (p.xH - xA) +
                      p.mF * (p.w - xA) * (p.w - xA);

  // Front assembly about the steer axis (A.13–A.16).
  const double uA = (xA - p.w - p.c) * cl - zA * sl;
  const double IAll = mA * uA * uA + IAxx * sl * sl + 2.0 * IAxz * sl * cl + IAzz * cl * cl;
  const double IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl;
  const double IAlz = mA * uA * xA + IAxz * sl + IAzz * cl;

  // Trail ratio and gyrostatic coefficients (A.17–A.20).
  const double mu = p.c / p.w * cl;
  const double SR = p.IRyy / p.rR;
  const double SF = p.IFyy / p.rF;
  const double ST = SR + SF;
  const double SA = mA * uA + mu * mT * xT;

  WhippleMatrices out;
  out.M << ITxx, IAlx + mu * ITxz,  //
      IAlx + mu * ITxz, IAll + 2.0 * mu * IAlz + mu * mu * ITzz;
  out.K0 << mT * zT, -SA,  //
      -SA, -SA * sl;
  out.K2 << 0.0, (ST - mT * zT) / p.w * cl,  //
      0.0, (SA + SF * sl) / p.w * cl;
  out.C1 << 0.0, mu * ST + SF * cl + ITxz / p.w * cl - mu * mT * zT,  //
      -(mu * ST + SF * cl), IAlz / p.w * cl + mu * (SA + ITzz / p.w * cl);
  return out;
}

LpvModel WhippleModel(const WhippleParameters& p, std::string name, std::string source) {
  const WhippleMatrices m = ComputeMCK(p);
  return FromSecondOrder(std::move(name), m.M, m.C1, p.g * m.K0, m.K2, std::move(source));
}

}  // namespace riderless::model
