// SPDX-License-Identifier: MIT
// libFuzzer target: ProbeController<double>::update and CartesianCommandShaper on arbitrary
// doubles (NaN, Inf, 0, negative and huge dt, huge forces, garbage q), several cycles per input.
// Checks that every output is finite, the body twist obeys the safety speed limits, qdot the
// joint speed limits, the shaped twist the configured velocity/acceleration/jerk limits, and
// that every status is a defined one.
#include "fuzz_util.hpp"

#include "asee/control/command_shaper.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/asee2_rig.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace {

using asee::Status;
using asee_fuzz::ByteReader;

bool defined(Status s) { return std::string(asee::to_string(s)) != "unknown"; }

/// A double that is raw bits, a special value, or a plausible value near `base` of size `scale`.
double value(ByteReader& in, double base, double scale) {
  const std::uint8_t tag = in.u8();
  switch (tag >> 6) {
    case 0: return base + scale * (static_cast<double>(in.i8()) / 64.0);       // plausible
    case 1: return base + scale * (static_cast<double>(in.u16()) / 6553.6 - 5);  // wider
    case 2: return asee_fuzz::special<double>(tag);
    default: return in.raw_f64();
  }
}

/// A positive finite limit, from tiny to huge (the shaper accepts any).
double limit(ByteReader& in, double nominal) {
  const std::uint8_t t = in.u8();
  if (t < 128) return nominal;
  if (t < 224) return nominal * std::ldexp(1.0, static_cast<int>(t % 64) - 32) * (1.0 + in.u8() / 256.0);
  const double raw = std::abs(in.raw_f64());  // any positive finite double, denormals included
  return std::isfinite(raw) && raw > 0 ? raw : nominal;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::uint8_t flags = in.u8();

  asee::ProbeControllerSettings<double> cs;
  if (flags & 0x01) cs.flange_T_probe = asee::asee2::flange_T_probe<double>();
  if (flags & 0x02) cs.teleop_only_when_scanning = false;
  if (flags & 0x04) cs.moving_average.window = static_cast<int>(in.u8() % 70) - 2;  // may be invalid
  asee::ProbeController<double> ctrl(cs);
  const asee::SafetySettings& sf = ctrl.settings().safety;

  asee::CartesianShaperSettings ss;
  if (flags & 0x08) {
    ss.max_lin_vel = limit(in, ss.max_lin_vel);
    ss.max_lin_acc = limit(in, ss.max_lin_acc);
    ss.max_lin_jerk = limit(in, ss.max_lin_jerk);
    ss.max_rot_vel = limit(in, ss.max_rot_vel);
    ss.max_rot_acc = limit(in, ss.max_rot_acc);
    ss.max_rot_jerk = limit(in, ss.max_rot_jerk);
  }
  asee::CartesianCommandShaper<double> shaper;
  const Status sc = shaper.configure(ss);
  ASEE_FUZZ_CHECK(sc == Status::kOk);
  if (flags & 0x10) {  // invalid settings are refused and leave the limits unchanged
    asee::CartesianShaperSettings bad = ss;
    bad.max_lin_jerk = value(in, -1.0, 1.0);
    if (!(std::isfinite(bad.max_lin_jerk) && bad.max_lin_jerk > 0)) {
      ASEE_FUZZ_CHECK(shaper.configure(bad) == Status::kInvalidArgument);
      ASEE_FUZZ_CHECK(shaper.settings().max_lin_jerk == ss.max_lin_jerk);
    }
  }
  const double k = 1.0 / std::sqrt(3.0);
  const double T = ss.period;
  const double vmax[2] = {ss.max_lin_vel * k, ss.max_rot_vel * k};
  const double amax[2] = {ss.max_lin_acc * k, ss.max_rot_acc * k};
  const double jmax[2] = {ss.max_lin_jerk * k, ss.max_rot_jerk * k};

  asee::ControlInput<double> ci;
  ci.q << 0.0, -0.785398163, 0.0, -2.35619449, 0.0, 1.57079633, 0.785398163;
  double now = 0.0;
  Eigen::Matrix<double, 6, 1> v_prev = Eigen::Matrix<double, 6, 1>::Zero(), a_prev = v_prev;
  const int cycles = 1 + in.u8() % 16;
  for (int c = 0; c < cycles && !in.empty(); ++c) {
    const double dt_nominal = 1.0 / 30.0;
    ci.dt = value(in, dt_nominal, dt_nominal);
    now = value(in, now + dt_nominal, dt_nominal);
    ci.now = now;
    if (!std::isfinite(now)) now = 0.0;
    ci.normal_valid = in.u8() & 1;
    ci.normal_probe << value(in, 0.0, 0.3), value(in, 0.0, 0.3), value(in, 1.0, 0.5);
    ci.normal_time = value(in, ci.now, 0.1);
    ci.force_z = value(in, 3.5, 5.0);
    ci.force_time = value(in, ci.now, 0.05);
    ci.near_dz = value(in, 0.16, 0.05);
    ci.joystick.x = value(in, 0.0, 1.0);
    ci.joystick.y = value(in, 0.0, 1.0);
    ci.joystick.twist = value(in, 0.0, 1.0);
    const std::uint8_t qmask = in.u8();
    for (int j = 0; j < 7; ++j)
      if (qmask & (1u << j)) ci.q(j) = value(in, ci.q(j), 0.5);
    if (qmask & 0x80) ctrl.reset();

    asee::ControlOutput<double> out;
    const Status st = ctrl.update(ci, out);
    ASEE_FUZZ_CHECK(defined(st));
    ASEE_FUZZ_CHECK(out.twist_body.allFinite() && out.twist_space.allFinite() && out.tip_twist_base.allFinite());
    ASEE_FUZZ_CHECK(out.qdot.allFinite() && out.base_T_probe.matrix().allFinite() && std::isfinite(out.sigma_min));
    ASEE_FUZZ_CHECK(out.twist_body.head<3>().norm() <= sf.max_linear_speed * (1 + 1e-9) + 1e-15);
    ASEE_FUZZ_CHECK(out.twist_body.tail<3>().norm() <= sf.max_angular_speed * (1 + 1e-9) + 1e-15);
    for (int j = 0; j < 7; ++j)
      ASEE_FUZZ_CHECK(std::abs(out.qdot(j)) <= asee::panda_model().qdot_max[j] * (1 + 1e-9));
    // The tip twist is the body twist rotated into the base frame: same norms.
    ASEE_FUZZ_CHECK(std::abs(out.tip_twist_base.head<3>().norm() - out.twist_body.head<3>().norm()) <= 1e-9);
    ASEE_FUZZ_CHECK(std::abs(out.tip_twist_base.tail<3>().norm() - out.twist_body.tail<3>().norm()) <= 1e-9);
    const bool bad_cycle = !(std::isfinite(ci.now) && std::isfinite(ci.dt) && ci.q.allFinite()) || !(ci.dt > 0);
    if (bad_cycle) {
      ASEE_FUZZ_CHECK(st == Status::kNonFiniteInput || st == Status::kInvalidArgument);
      ASEE_FUZZ_CHECK(out.twist_body.isZero(0.0) && out.qdot.isZero(0.0) && out.flags.invalid_input);
    }
    if (st == Status::kOk) ASEE_FUZZ_CHECK(!out.flags.force_stale && !out.flags.force_cap && !out.flags.watchdog);
    if (!std::isfinite(ci.force_z)) ASEE_FUZZ_CHECK(st != Status::kOk);

    // The 1 kHz shaper between two control cycles: the controller's command, or a raw target.
    Eigen::Matrix<double, 6, 1> target = out.tip_twist_base;
    const std::uint8_t tsel = in.u8();
    if (tsel & 0x01)
      for (int i = 0; i < 6; ++i) target(i) = value(in, 0.0, i < 3 ? 2.0 : 3.0);
    const Status ts = shaper.set_target(target);
    ASEE_FUZZ_CHECK(ts == (target.allFinite() ? Status::kOk : Status::kNonFiniteInput));
    if (tsel & 0x02) {
      shaper.reset();
      v_prev.setZero();
      a_prev.setZero();
    }
    const int steps = 1 + in.u8() % 48;
    for (int t = 0; t < steps; ++t) {
      Eigen::Matrix<double, 6, 1> v;
      ASEE_FUZZ_CHECK(shaper.step(v) == Status::kOk);
      ASEE_FUZZ_CHECK(v.allFinite());
      for (int i = 0; i < 6; ++i) {
        const int g = i < 3 ? 0 : 1;
        const double a = (v(i) - v_prev(i)) / T;
        const double j = (a - a_prev(i)) / T;
        const double tol = 1e-6;
        // Velocities live on the double grid: a few ulps of the velocity scale, and never less
        // than the denormal spacing (limits so small that velocities are denormal).
        const double dv = 64 * std::max(2.3e-16 * vmax[g], std::numeric_limits<double>::denorm_min());
        ASEE_FUZZ_CHECK(std::abs(v(i)) <= vmax[g] * (1 + 1e-12));
        ASEE_FUZZ_CHECK(std::abs(a) <= amax[g] * (1 + tol) + dv / T);
        ASEE_FUZZ_CHECK(std::abs(j) <= jmax[g] * (1 + tol) + 2 * (amax[g] * tol + dv / T) / T);
        a_prev(i) = a;
      }
      v_prev = v;
    }
  }
  return 0;
}
