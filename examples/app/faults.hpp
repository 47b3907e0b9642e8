// SPDX-License-Identifier: MIT
// Fault injection for the simulated rig: a FaultInjector that wraps the ClosedLoop's
// inputs. Each fault is an episode [start, start + duration) of one kind: a camera (or both)
// drops out, bursts of NaN/inf points, the body moves away (the ROI empties), force-sensor
// spikes, a frozen or stale force reading, camera stamps that run backwards or into the future,
// a host clock that jumps, joystick noise. Example-side code, not part of the library.
#pragma once

#include "sim/surfaces.hpp"

#include <asee/pipeline/pipeline.hpp>
#include <asee/points/organized_cloud.hpp>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace asee::app {

/// A group of surfaces (the patient's body, its table) that can be moved as one rigid
/// translation: `offset` [m, base frame] is applied to everything in `parts`.
class MovableBody final : public sim::Surface {
 public:
  sim::Scene parts;                                   ///< the surfaces, at offset zero
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< [m], base frame

  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, sim::Hit& hit) const override {
    sim::Hit h;
    if (!parts.intersect(o - offset, d, h, t_min)) return false;
    if (!(h.t < hit.t)) return false;
    hit.t = h.t;
    hit.normal = h.normal;
    return true;
  }
};

enum class FaultKind : std::uint8_t {
  kCam1Dropout = 0,  ///< camera 1 delivers nothing (empty cloud, NaN stamp) or a blank frame
  kCam2Dropout,      ///< the same for camera 2
  kBothCameras,      ///< both cameras drop out
  kNanBurst,         ///< a random fraction of each cloud's points become NaN or +-inf
  kBodyAway,         ///< the body moves out of the cameras' range (empty ROI), then comes back
  kForceSpike,       ///< single-frame spikes of the measured force, above the cap
  kForceFrozen,      ///< the force reading freezes at its last value, stamps still fresh
  kForceStale,       ///< the force reading and its stamp freeze (the sensor stopped)
  kStampsBackward,   ///< camera stamps run backwards
  kStampsFuture,     ///< camera stamps lie in the future of the host clock
  kClockJump,        ///< the host clock (now and every stamp) jumps forward, then back
  kJoystickNoise,    ///< noise, out-of-range values and NaN on the joystick axes
  kCount
};

constexpr const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kCam1Dropout: return "cam1_dropout";
    case FaultKind::kCam2Dropout: return "cam2_dropout";
    case FaultKind::kBothCameras: return "both_cameras";
    case FaultKind::kNanBurst: return "nan_burst";
    case FaultKind::kBodyAway: return "body_away";
    case FaultKind::kForceSpike: return "force_spike";
    case FaultKind::kForceFrozen: return "force_frozen";
    case FaultKind::kForceStale: return "force_stale";
    case FaultKind::kStampsBackward: return "stamps_backward";
    case FaultKind::kStampsFuture: return "stamps_future";
    case FaultKind::kClockJump: return "clock_jump";
    case FaultKind::kJoystickNoise: return "joystick_noise";
    case FaultKind::kCount: break;
  }
  return "unknown";
}

/// One fault episode. Times on the simulation clock [s].
struct FaultEpisode {
  FaultKind kind = FaultKind::kCam1Dropout;
  double start = 0.0;     ///< [s]
  double duration = 1.0;  ///< [s]
  double end() const { return start + duration; }
};

struct FaultSettings {
  double spike_force = 40.0;       ///< force-spike amplitude [N] (well above the 10 N cap)
  double spike_probability = 0.3;  ///< per frame during a spike episode [1]
  double nan_fraction_min = 0.2;   ///< fraction of points spoiled per frame, drawn in [min, 1] [1]
  double stamp_offset = 0.5;       ///< kStampsFuture: stamps this far ahead [s]; kStampsBackward: rate of fall [s/s]
  double clock_jump = 5.0;         ///< kClockJump: forward jump of the whole host clock [s]
  double joystick_sigma = 0.3;     ///< joystick noise [-]
  double away_distance = 0.6;      ///< kBodyAway: beyond the D405's 0.5 m range [m]
  double return_gap = 0.01;        ///< kBodyAway: the body comes back this far short of where it was [m]
  double return_speed = 0.005;     ///< ... then closes that gap at this speed [m/s]
};

/// Wraps the ClosedLoop's inputs: call apply() from ClosedLoop::before_step and tick() from
/// ClosedLoop::on_robot_step (it moves the body at 1 kHz so the contact model sees no jumps).
/// Add every episode before the run reaches it.
class FaultInjector {
 public:
  FaultSettings settings;
  MovableBody* body = nullptr;                          ///< needed for kBodyAway
  Eigen::Vector3d away_direction = -Eigen::Vector3d::UnitZ();  ///< unit, base frame: away from the probe

  explicit FaultInjector(std::uint64_t seed = 1) : rng_(seed) {}

  void add(const FaultEpisode& e) { episodes_.push_back(e); }
  const std::vector<FaultEpisode>& episodes() const { return episodes_; }
  /// Episodes that have started by time t [s].
  int started(double t) const {
    int n = 0;
    for (const FaultEpisode& e : episodes_) n += e.start <= t;
    return n;
  }
  /// True while any episode is active at t [s] (kBodyAway: until the body is back).
  bool active(double t) const {
    for (const FaultEpisode& e : episodes_)
      if (t >= e.start && t < clear_time(e)) return true;
    return false;
  }
  /// When the episode's effect is over [s] (kBodyAway: the body is back where it was).
  double clear_time(const FaultEpisode& e) const {
    // kBodyAway: allows for 1 cm of advance of the probe while the body was away.
    return e.kind == FaultKind::kBodyAway ? e.end() + (settings.return_gap + 0.01) / settings.return_speed : e.end();
  }

  /// Alters one frame's clouds and inputs (t: the simulation time [s] of processing).
  void apply(double t, OrganizedCloud& cam1, OrganizedCloud& cam2, FrameInput& in) {
    const double true_force = in.force_z, true_force_stamp = in.force_stamp;
    bool froze = false, stale = false;
    for (const FaultEpisode& e : episodes_) {
      if (!(t >= e.start && t < e.end())) continue;
      switch (e.kind) {
        case FaultKind::kCam1Dropout: drop(cam1, in.cam1_stamp); break;
        case FaultKind::kCam2Dropout: drop(cam2, in.cam2_stamp); break;
        case FaultKind::kBothCameras:
          drop(cam1, in.cam1_stamp);
          drop(cam2, in.cam2_stamp);
          break;
        case FaultKind::kNanBurst:
          spoil(cam1);
          spoil(cam2);
          break;
        case FaultKind::kBodyAway: break;  // tick() moves the body
        case FaultKind::kForceSpike:
          if (uni_(rng_) < settings.spike_probability)
            in.force_z = (uni_(rng_) < 0.8 ? 1.0 : -1.0) * settings.spike_force * (0.5 + uni_(rng_));
          break;
        case FaultKind::kForceFrozen: froze = true; break;
        case FaultKind::kForceStale: stale = true; break;
        case FaultKind::kStampsBackward: {
          const double back = (t - e.start) * (1.0 + settings.stamp_offset);
          in.cam1_stamp = e.start - back;
          in.cam2_stamp = e.start - back;
          break;
        }
        case FaultKind::kStampsFuture:
          in.cam1_stamp += settings.stamp_offset;
          in.cam2_stamp += settings.stamp_offset;
          break;
        case FaultKind::kClockJump:
          // The host clock jumps forward by clock_jump for the first half of the episode, then
          // steps back to the truth: every stamp is on that clock.
          if (t < e.start + 0.5 * e.duration) {
            in.now += settings.clock_jump;
            in.cam1_stamp += settings.clock_jump;
            in.cam2_stamp += settings.clock_jump;
            in.force_stamp += settings.clock_jump;
          }
          break;
        case FaultKind::kJoystickNoise: noise(in.joystick); break;
        case FaultKind::kCount: break;
      }
    }
    if (stale) {
      in.force_z = held_force_;
      in.force_stamp = held_stamp_;
    } else if (froze) {
      in.force_z = held_force_;
    } else {
      held_force_ = true_force;
      held_stamp_ = true_force_stamp;
    }
  }

  /// Per robot period: moves the body for kBodyAway episodes (t: simulation time [s]; tip:
  /// the probe tip in the base frame [m]). The body comes back return_gap beyond the tip's
  /// current position (the probe may have advanced while it was away: a body teleported into
  /// the probe is not a command's fault), then closes that gap at return_speed.
  void tick(double t, const Eigen::Vector3d& tip) {
    if (!body) return;
    double off = 0.0;
    for (std::size_t i = 0; i < episodes_.size(); ++i) {
      const FaultEpisode& e = episodes_[i];
      if (e.kind != FaultKind::kBodyAway || t < e.start) continue;
      if (returns_.size() < episodes_.size()) returns_.resize(episodes_.size(), Return{});
      Return& r = returns_[i];
      if (!r.started) {
        r.started = true;
        r.tip0 = tip.dot(away_direction);
      }
      if (t < e.end()) {
        off = std::max(off, settings.away_distance);  // gone: nothing in range
        continue;
      }
      if (!r.returned) {
        r.returned = true;
        r.offset = settings.return_gap + std::max(0.0, tip.dot(away_direction) - r.tip0);
      }
      off = std::max(off, r.offset - settings.return_speed * (t - e.end()));
    }
    body->offset = std::max(0.0, off) * away_direction;
  }

 private:
  // A dropped camera: half the time no cloud at all (and no stamp), else a blank frame.
  void drop(OrganizedCloud& c, double& stamp) {
    if (uni_(rng_) < 0.5) {
      c.resize(0, 0);
      stamp = std::numeric_limits<double>::quiet_NaN();
    } else {
      for (auto& p : c.points) p.setConstant(std::numeric_limits<float>::quiet_NaN());
    }
  }

  void spoil(OrganizedCloud& c) {
    const double f = settings.nan_fraction_min + (1.0 - settings.nan_fraction_min) * uni_(rng_);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (auto& p : c.points) {
      if (uni_(rng_) >= f) continue;
      const double r = uni_(rng_);
      if (r < 0.6) p.setConstant(nan);
      else if (r < 0.8) p(static_cast<int>(3.0 * uni_(rng_)) % 3) = nan;  // one coordinate only
      else p(static_cast<int>(3.0 * uni_(rng_)) % 3) = r < 0.9 ? inf : -inf;
    }
  }

  void noise(JoystickAxes<double>& j) {
    for (double* a : {&j.x, &j.y, &j.twist}) {
      const double r = uni_(rng_);
      if (r < 0.05) *a = std::numeric_limits<double>::quiet_NaN();
      else if (r < 0.08) *a = r < 0.065 ? std::numeric_limits<double>::infinity() : 7.0 * (uni_(rng_) - 0.5) * 4.0;
      else *a += settings.joystick_sigma * gauss_(rng_);
    }
  }

  std::vector<FaultEpisode> episodes_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  std::normal_distribution<double> gauss_{0.0, 1.0};
  struct Return {
    bool started = false, returned = false;
    double tip0 = 0.0, offset = 0.0;  ///< [m]
  };
  std::vector<Return> returns_;
  double held_force_ = 0.0, held_stamp_ = 0.0;
};

}  // namespace asee::app
