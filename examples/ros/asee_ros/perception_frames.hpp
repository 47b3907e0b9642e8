// SPDX-License-Identifier: MIT
// One perception frame from the perception node's topics, for ScanSession's mailbox. Each frame
// the node publishes asee/diagnostics (status, stage counts, near_dz [m]; always) and, when the
// status is "ok", asee/normal_probe, both stamped with the frame's capture time. The two arrive
// on separate connections, in either order: a frame is posted once its diagnostics and (for an
// "ok" status) its normal of the same stamp are both in. A normal whose diagnostics never came
// is never used; an "ok" frame whose normal never came is posted without one when the next
// frame's diagnostics arrive (its distance still serves the landing).
// The key names are the perception node's (diagnostic_key); nothing here knows ROS.
#pragma once

#include <asee/session/perception_mailbox.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace asee_ros {

/// The asee/diagnostics value key of a stage count ("cam1_in" -> "cam1_in [points]").
inline std::string count_key(const char* count_name) { return std::string(count_name) + " [points]"; }
/// The asee/diagnostics value key of eq. (4)'s min(d_z).
constexpr const char* kNearDzKey = "near_dz [m]";
/// The asee/diagnostics value key of the normal's stated uncertainty (NormalEstimate::sigma_deg).
constexpr const char* kSigmaKey = "sigma_deg [deg]";

/// What the diagnostics of one frame say (capture stamp on the control node's clock [s]).
struct FrameRecord {
  double stamp = std::numeric_limits<double>::quiet_NaN();
  bool normal_ok = false;          ///< the status is "ok": a normal of this stamp follows
  std::size_t cam1_in = 0, cam2_in = 0;  ///< points each camera gave [points]
  float near_dz = std::numeric_limits<float>::quiet_NaN();  ///< [m]
  float sigma_deg = 0.0f;  ///< the normal's stated uncertainty, 1 sigma [deg] (0: none stated)
};

class FrameAssembler {
 public:
  explicit FrameAssembler(asee::PerceptionMailbox& mailbox) : mailbox_(mailbox) {}

  /// The normal (probe frame, unit) of the frame captured at `stamp` [s].
  void on_normal(double stamp, const Eigen::Vector3f& n_probe) {
    if (pending_ && pending_record_.stamp == stamp) {
      post(pending_record_, &n_probe);
      pending_ = false;
      return;
    }
    normal_stamp_ = stamp;
    normal_ = n_probe;
  }

  /// The diagnostics of the frame captured at r.stamp.
  void on_record(const FrameRecord& r) {
    if (pending_) post(pending_record_, nullptr);  // its normal never came
    pending_ = false;
    if (!r.normal_ok) {
      post(r, nullptr);
    } else if (normal_stamp_ == r.stamp) {
      post(r, &normal_);
    } else {
      pending_record_ = r;
      pending_ = true;
    }
  }

  std::uint64_t posted() const { return frame_; }

 private:
  void post(const FrameRecord& r, const Eigen::Vector3f* n) {
    asee::PerceptionSnapshot s;
    s.result.counts.cam1_in = r.cam1_in;
    s.result.counts.cam2_in = r.cam2_in;
    s.result.near_dz = r.near_dz;
    // The stamp is the later cloud's (the perception node's); the session takes the later one.
    s.cam1_stamp = r.cam1_in > 0 ? r.stamp : std::numeric_limits<double>::quiet_NaN();
    s.cam2_stamp = r.cam2_in > 0 ? r.stamp : std::numeric_limits<double>::quiet_NaN();
    if (n && n->allFinite() && std::fabs(n->norm() - 1.0f) < 1e-3f) {
      s.result.estimate.status = asee::Status::kOk;
      s.result.estimate.normal_probe = *n;
      // An uncertainty that cannot be read holds the tilt (the controller takes NaN as unknown).
      s.result.estimate.sigma_deg = std::isfinite(r.sigma_deg) && r.sigma_deg >= 0.0f
                                        ? r.sigma_deg
                                        : std::numeric_limits<float>::quiet_NaN();
    } else {
      s.result.estimate.status = asee::Status::kNotInitialized;  // no normal in this frame
    }
    s.frame = ++frame_;
    mailbox_.publish(s);
  }

  asee::PerceptionMailbox& mailbox_;
  double normal_stamp_ = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3f normal_ = Eigen::Vector3f::Zero();
  FrameRecord pending_record_{};
  bool pending_ = false;
  std::uint64_t frame_ = 0;
};

}  // namespace asee_ros
