// SPDX-License-Identifier: MIT
// A user's own normal estimator for PerceptionPipeline's Estimator slot (asee_custom_stage.cpp):
// the normal of the least-squares plane through the points within `radius` of the probe axis,
// signed as eq. (1) (z >= 0 in the probe frame). Besides the slot's apply
// (pipeline/stage_contract.hpp) it describes its settings (visit_settings) and says which region
// it reads (precrop_half_extent), so the pipeline offers the ROI pre-crop with it.
#pragma once

#include <asee/core/constants.hpp>
#include <asee/core/setting.hpp>
#include <asee/perception/normal_estimate.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <vector>

namespace custom {

class PlaneFitNormal {
 public:
  struct Settings {
    float radius = 0.03f;         ///< points within this distance of the probe axis are fitted [m]
    std::size_t min_points = 20;  ///< fewer give kTooFewPoints [points]
  } settings;

  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(asee::SettingInfo{"plane_fit/radius", "plane-radius", "m",
                        "plane fit: points within this distance of the probe axis are fitted", asee::Range::above(0, 1)},
      self.settings.radius);
    f(asee::SettingInfo{"plane_fit/min_points", "plane-min-points", "points", "plane fit: fewest points for a normal",
                        asee::Range::closed(3, asee::kMaxSettingCount)},
      self.settings.min_points);
  }

  /// The region the fit reads, |x|, |y| <= radius in the probe frame, dilated by margin [m].
  Eigen::Vector2f precrop_half_extent(float margin) const { return Eigen::Vector2f::Constant(settings.radius + margin); }

  /// cloud_cam1 [m]; cam1_T_probe maps points from the probe (tip) frame into cam1 [m].
  asee::NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe) {
    asee::NormalEstimate est;
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    const double r2 = static_cast<double>(settings.radius) * settings.radius;
    for (const Eigen::Vector3f& p : cloud_cam1) {
      if (!p.allFinite()) {
        est.status = asee::Status::kNonFiniteInput;
        return est;
      }
      const Eigen::Vector3d q = (probe_T_cam1 * p).cast<double>();
      if (q.head<2>().squaredNorm() > r2) continue;
      sum += q;
      outer += q * q.transpose();
      ++est.points_in_roi;
    }
    if (est.points_in_roi == 0) {
      est.status = asee::Status::kEmptyRoi;
      return est;
    }
    if (est.points_in_roi < settings.min_points) {
      est.status = asee::Status::kTooFewPoints;
      return est;
    }
    const double n = static_cast<double>(est.points_in_roi);
    const Eigen::Vector3d mean = sum / n;
    const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
    if (!(eig.eigenvalues()(1) > 1e-12)) {  // the points lie on a line (or a point): no plane
      est.status = asee::Status::kDegenerate;
      return est;
    }
    Eigen::Vector3d normal = eig.eigenvectors().col(0);
    if (normal.z() < 0.0) normal = -normal;  // eq. (1): into the body, along probe z
    est.normal_probe = normal.cast<float>();
    est.normal_cam1 = cam1_T_probe.linear() * est.normal_probe;
    est.points_used = est.points_in_roi;
    est.status = asee::Status::kOk;
    return est;
  }
};

}  // namespace custom
