// SPDX-License-Identifier: MIT
// Beyond the paper: the normal of the skin where the probe axis meets it, for narrow and curved
// anatomy. The paper's 10 x 10 cm average (roi_normal.hpp) is biased where the body is narrower
// than the ROI (a forearm: the table shows through) or strongly curved (off the arm's ridge).
// This estimator
//   1. seeds on the surface the probe touches: the point nearest the probe along +z (smallest
//      z_probe) among those within seed_radius of the probe axis, or, when none is (flat on
//      the skin, the probe's own footprint hides and the probe exclusion removes what lies
//      under it, and a sparse frame may leave nothing in the thin strip beside it), among
//      those within seed_fallback_radius,
//   2. grows the connected surface from the seed (neighbours within connect_radius, so a depth
//      step such as arm -> table ends the region), restricted to the ROI and the disc of
//      fit_radius about the axis,
//   3. fits z = a + b x + c y + d x^2 + e x y + f y^2 in the probe frame by weighted least
//      squares (Gaussian weights of width fit_sigma, points within fit_radius of the axis),
//   4. evaluates the normal at the tip's x-y: n = normalize(-b, -c, 1), so z >= 0 as eq. (1),
//   5. also fits an implicit quadric (Taubin), exact for planes, cylinders and ellipsoids, and
//      keeps its normal where the probe axis meets it when it fits the points better,
//   6. states how sure it is (sigma_deg, the RMS angle): a leave-one-sector-out jackknife of the
//      chosen fit (normal_uncertainty.hpp) with the rig's calibration accuracy, which no frame
//      shows; above max_sigma the frame gives kUncertain and no normal.
// Given each voxel's cameras (the voxel grid's), step 3 then measures camera 2's displacement
// against camera 1 in the voxels that hold both cameras' points, takes it out of each point in
// proportion to its share of camera 2, and fits again: a cam1_T_cam2 error of 0.5 mm and 0.3 deg
// moves camera 2's points ~1 mm against camera 1's near the tip, a step the fit otherwise takes
// for a slope (each camera sees its own side best). The displacement is measured, not fitted as
// a term of the height field: that trades off against the surface's shape where the cameras'
// sides differ.
// Steps 3 and 5 fit the undeformed skin, not the points as they are: a pressing probe moves the
// skin around it into the body, so both fits are made to the near envelope of the points
// (skin_envelope.hpp), and the fit radius reaches past the ROI to the skin beyond the dimple.
// The height field falls back to a plane (a + b x + c y) when it is ill-conditioned.
// Steps 1 and the ROI live here; step 2 is region_growing.hpp, steps 3-5 surface_fits.hpp.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/perception/normal_estimate.hpp"
#include "asee/perception/normal_uncertainty.hpp"
#include "asee/perception/region_growing.hpp"
#include "asee/perception/roi_normal.hpp"
#include "asee/perception/skin_envelope.hpp"
#include "asee/perception/surface_fits.hpp"
#include "asee/points/fused_cloud.hpp"
#include "asee/search/grid_index.hpp"

#include <limits>
#include <string>

namespace asee {

class TipSurfaceNormal {
 public:
  struct Settings {
    float seed_radius = 0.02f;        ///< seeds within this distance of the probe axis [m]
    float seed_fallback_radius = 0.03f;  ///< ... or within this one when none is [m]
    float connect_radius = 0.009f;    ///< region-growing neighbour distance [m] (>= 2 voxels)
    /// Points within this distance of the axis are fitted, beyond the ROI where it is wider [m]:
    /// a pressing probe moves the skin within a few cm of its face, and the undeformed skin's
    /// envelope needs the points beyond.
    float fit_radius = 0.065f;
    float fit_sigma = 0.035f;         ///< Gaussian weight width over the distance to the axis [m]
    std::size_t min_fit_points = 30;  ///< fewer fitted points give kTooFewPoints [points]
    /// Voxels holding both cameras' points (at least 2 each) needed to measure the offset
    /// between the cameras; with fewer it is not taken out; 0 never takes it out [voxels].
    std::size_t min_shared_voxels = 6;
    /// The rig's calibration accuracy, which no frame shows: cam1_T_probe's rotation [deg] and
    /// offset [m] (hand-eye calibration, docs/calibration.md); added to the stated uncertainty.
    float calibration_rotation_deg = 0.3f;
    float calibration_offset = 0.0005f;
    /// A larger uncertainty gives kUncertain, no normal: 3 sigma stays within 5 deg [deg].
    float max_sigma_deg = 1.65f;
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field). The
  /// ROI is the caller's (NormalEstimator describes it).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    auto& s = self.settings;
    f(SettingInfo{"tip/seed_radius", "seed-radius", "m", "tip estimator: seeds within this distance of the probe axis",
                  Range::above(0, 1)},
      s.seed_radius);
    f(SettingInfo{"tip/seed_fallback_radius", "seed-fallback-radius", "m",
                  "tip estimator: ... or within this one when none is (0: no fallback)", Range::closed(0, 1)},
      s.seed_fallback_radius);
    f(SettingInfo{"tip/connect_radius", "connect-radius", "m",
                  "tip estimator: region-growing neighbour distance (at least 2 voxel edges)", Range::above(0, 1)},
      s.connect_radius);
    f(SettingInfo{"tip/fit_radius", "fit-radius", "m", "tip estimator: points within this distance of the axis are fitted",
                  Range::above(0, 1)},
      s.fit_radius);
    f(SettingInfo{"tip/fit_sigma", "fit-sigma", "m", "tip estimator: Gaussian weight width over the distance to the axis",
                  Range::above(0, 1)},
      s.fit_sigma);
    f(SettingInfo{"tip/min_fit_points", "min-fit-points", "points",
                  "tip estimator: fewer fitted points give kTooFewPoints (a plane needs 3)",
                  Range::closed(3, kMaxSettingCount)},
      s.min_fit_points);
    f(SettingInfo{"tip/min_shared_voxels", "min-shared-voxels", "voxels",
                  "tip estimator: voxels with both cameras' points needed to take out camera 2's offset (0: never)",
                  Range::closed(0, kMaxSettingCount)},
      s.min_shared_voxels);
    f(SettingInfo{"tip/calibration_rotation", "calibration-rotation", "deg",
                  "tip estimator: cam1_T_probe's rotation accuracy, added to the stated uncertainty", Range::closed(0, 5)},
      s.calibration_rotation_deg);
    f(SettingInfo{"tip/calibration_offset", "calibration-offset", "m",
                  "tip estimator: cam1_T_probe's offset accuracy, turned by the skin's curvature into the uncertainty",
                  Range::closed(0, 0.01)},
      s.calibration_offset);
    f(SettingInfo{"tip/max_sigma", "max-sigma", "deg",
                  "tip estimator: a larger stated uncertainty (1 sigma) gives kUncertain, no normal", Range::above(0, 30)},
      s.max_sigma_deg);
  }
  /// The rule between its settings: "" when it holds. (Its reach against the voxel edge is a
  /// rule between two stages: validate_perception.)
  std::string check_settings() const {
    return settings.seed_fallback_radius == 0.0f || settings.seed_fallback_radius >= settings.seed_radius
               ? std::string()
               : "tip/seed_fallback_radius must be 0 or at least tip/seed_radius";
  }

  /// cloud_cam1: the filtered, fused cloud in cam1 [m]; cam1_T_probe maps points from the probe
  /// (tip) frame into cam1 [m] (the rig's); roi: the search region around the probe axis;
  /// cameras: optional, parallel to the cloud, each point's voxel cameras (VoxelGrid::cameras()).
  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe,
                       const RoiSettings& roi = RoiSettings{}, const std::vector<VoxelCameras>* cameras = nullptr) {
    NormalEstimate est;
    const Settings& s = settings;
    if (!roi.valid() || !cam1_T_probe.matrix().allFinite() || !(s.connect_radius > 0.0f) ||
        !(s.fit_radius > 0.0f) || !(s.fit_sigma > 0.0f) || !(s.seed_radius > 0.0f) ||
        !(s.seed_fallback_radius >= 0.0f)) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    if (cloud_cam1.empty()) {
      est.status = Status::kEmptyInput;
      return est;
    }
    if (cameras != nullptr && cameras->size() != cloud_cam1.size()) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    const float fit_r2 = s.fit_radius * s.fit_radius;
    // The ROI's points in the probe frame: the region grows inside the ROI only, so the search
    // grid holds just these (a tenth of the cloud), not the whole cloud.
    roi_pts_.clear();
    roi_idx_.clear();
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::size_t seed = kNone, wide_seed = kNone;  // indices into roi_pts_
    float seed_z = std::numeric_limits<float>::infinity(), wide_z = seed_z;
    const float wide_radius = std::max(s.seed_radius, s.seed_fallback_radius);
    for (std::size_t i = 0; i < cloud_cam1.size(); ++i) {
      if (!cloud_cam1[i].allFinite()) {
        est.status = Status::kNonFiniteInput;
        return est;
      }
      const Eigen::Vector3f q = probe_T_cam1 * cloud_cam1[i];
      const float r2 = q.head<2>().squaredNorm();
      if (!roi.contains(q) && !(r2 <= fit_r2)) continue;  // the ROI and the fitted disc
      if (r2 <= s.seed_radius * s.seed_radius && q.z() < seed_z) {
        seed_z = q.z();
        seed = roi_pts_.size();
      }
      if (r2 <= wide_radius * wide_radius && q.z() < wide_z) {
        wide_z = q.z();
        wide_seed = roi_pts_.size();
      }
      roi_pts_.push_back(q);
      roi_idx_.push_back(static_cast<std::uint32_t>(i));
    }
    est.points_in_roi = roi_pts_.size();
    if (est.points_in_roi == 0) {
      est.status = Status::kEmptyRoi;
      return est;
    }
    if (seed == kNone) seed = wide_seed;
    if (seed == kNone) {
      est.status = Status::kTooFewPoints;  // nothing near the probe axis
      return est;
    }
    // Region growing over the connected surface (breadth first, each point visited once).
    const Status gs = grid_.build(roi_pts_, s.connect_radius);
    if (gs != Status::kOk) {
      est.status = gs;
      return est;
    }
    region_growing_.grow(roi_pts_, grid_, static_cast<std::uint32_t>(seed), s.connect_radius, local_);
    queue_.clear();
    for (std::uint32_t j : local_) queue_.push_back(roi_idx_[j]);
    // The region's points near the axis, with their Gaussian weights: every fit below uses them.
    const double r2max = static_cast<double>(s.fit_radius) * s.fit_radius;
    const double inv2s2 = 1.0 / (2.0 * static_cast<double>(s.fit_sigma) * s.fit_sigma);
    fit_.clear();
    fit_idx_.clear();
    for (std::uint32_t j : local_) {
      const Eigen::Vector3d q = roi_pts_[j].cast<double>();
      const double r2 = q.x() * q.x() + q.y() * q.y();
      if (r2 > r2max) continue;
      fit_.push_back(Eigen::Vector4d(q.x(), q.y(), q.z(), std::exp(-r2 * inv2s2)));
      fit_idx_.push_back(roi_idx_[j]);
    }
    est.points_used = fit_.size();
    if (fit_.size() < s.min_fit_points) {
      est.status = Status::kTooFewPoints;
      return est;
    }
    surface_fit::HeightField coef;
    if (!surface_fit::fit_height_field(fit_, coef)) {
      est.status = Status::kDegenerate;
      return est;
    }
    if (cameras != nullptr && s.min_shared_voxels > 0) {
      const Eigen::Vector3d D = surface_fit::camera_displacement(fit_, fit_idx_, *cameras, probe_T_cam1.linear(), coef,
                                                                 s.min_shared_voxels);
      if (!D.isZero(0.0)) {
        for (std::size_t k = 0; k < fit_.size(); ++k)
          fit_[k].head<3>() -= static_cast<double>((*cameras)[fit_idx_[k]].camera2_share()) * D;
        if (!surface_fit::fit_height_field(fit_, coef)) {
          est.status = Status::kDegenerate;
          return est;
        }
      }
    }
    // The undeformed skin: the envelope of the points on the probe's side (skin_envelope.hpp),
    // once as the height field and once as an implicit quadric (Taubin), exact for planes,
    // cylinders and ellipsoids, where the height field is not (a forearm's flanks are steep).
    fit_q_ = fit_;
    HeightFieldModel hf;
    hf.c = coef;
    if (!envelope_.apply(fit_, hf)) {
      est.status = Status::kDegenerate;
      return est;
    }
    coef = hf.c;
    const double sigma_hf = envelope_.sigma() > 0.0 ? envelope_.sigma() : surface_fit::height_field_rms(fit_, coef);
    Eigen::Vector3d n = hf.normal();  // the height field at the tip; eq. (1)
    // Take the quadric when its envelope is the tighter (its noise scale the smaller); on a plane
    // it is degenerate (no unique quadric) and the height field stays.
    QuadricModel qm;
    qm.r2max = r2max;
    qm.z_guess = coef(0);
    double kappa = 0.0;
    Eigen::Vector3d without[kJackknifeSectors];  // the normal without each sector (step 6)
    if (qm.refit(fit_q_) && envelope_.apply(fit_q_, qm) && envelope_.sigma() > 0.0 && envelope_.sigma() < sigma_hf) {
      n = qm.normal;
      kappa = surface_fit::implicit_curvature(qm.q, Eigen::Vector3d(0.0, 0.0, qm.z_axis));
      leave_one_sector_out(fit_q_, qm, r2max, without, [](const QuadricModel& m) { return m.normal; });
    } else {
      kappa = surface_fit::height_field_curvature(coef);
      leave_one_sector_out(fit_, hf, r2max, without, [](const HeightFieldModel& m) { return m.normal(); });
    }
    const double jack = jackknife_angle_rms(n, without);
    // What no frame shows: the rig's calibration. cam1_T_probe's rotation turns the probe frame;
    // its offset moves the point the normal is taken at, which turns the normal by kappa x offset.
    const double rot = static_cast<double>(s.calibration_rotation_deg) * kRadPerDeg<double>;
    const double shift = kappa * static_cast<double>(s.calibration_offset);
    est.sigma_deg = static_cast<float>(std::sqrt(jack * jack + rot * rot + shift * shift) * kDegPerRad<double>);
    est.spread_deg = surface_fit::height_field_spread_deg(fit_, coef);  // how the surface's normals turn
    if (!n.allFinite()) {
      est.status = Status::kDegenerate;
      return est;
    }
    if (!(est.sigma_deg <= s.max_sigma_deg)) {  // also a jackknife sector that could not be fitted (inf)
      est.status = Status::kUncertain;
      return est;
    }
    est.normal_probe = n.cast<float>();
    est.normal_cam1 = cam1_T_probe.linear() * est.normal_probe;
    est.status = Status::kOk;
    return est;
  }

  // Step 6's fits: each sector's moments once, and the model refitted to the whole's less each
  // sector's (a failed fit gives NaN, which the jackknife reads as no answer).
  template <class Model, class Normal>
  static void leave_one_sector_out(const surface_fit::WeightedPoints& fit, const Model& model, double r2max,
                                   Eigen::Vector3d (&without)[kJackknifeSectors], Normal normal) {
    surface_fit::QuadricMoments sector[kJackknifeSectors], all(std::sqrt(r2max));
    for (surface_fit::QuadricMoments& m : sector) m.clear(all.L());
    for (const Eigen::Vector4d& f : fit)
      if (f.w() > 0.0) sector[jackknife_sector(f.x(), f.y())].add(f.head<3>(), f.w());
    for (const surface_fit::QuadricMoments& m : sector) all += m;
    for (int k = 0; k < kJackknifeSectors; ++k) {
      surface_fit::QuadricMoments rest = all;
      rest -= sector[k];
      Model m = model;
      without[k] = m.refit(rest) ? normal(m) : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
  }

  /// Where it reads, as a rectangle: the ROI, widened to the fit radius.
  RoiSettings reach(const RoiSettings& roi) const {
    RoiSettings r = roi;
    r.half_x = std::max(roi.half_x, settings.fit_radius);
    r.half_y = std::max(roi.half_y, settings.fit_radius);
    return r;
  }

  /// Indices (into the last input) of the grown surface region.
  const std::vector<std::uint32_t>& region() const { return queue_; }

 private:
  // Buffers reused across frames (nothing allocated in steady state); no state passes between
  // the steps through them, each step's inputs and outputs are the arguments above.
  std::vector<Eigen::Vector3f> roi_pts_;  // the ROI's points in the probe frame [m]
  std::vector<std::uint32_t> roi_idx_, local_, queue_;  // ROI -> cloud index; region (ROI, cloud indices)
  surface_fit::WeightedPoints fit_, fit_q_;  // the height field's and the quadric's weights
  std::vector<std::uint32_t> fit_idx_;  // fitted point -> cloud index
  GridIndex grid_;
  RegionGrowing region_growing_;
  SkinEnvelope envelope_;
};

}  // namespace asee
