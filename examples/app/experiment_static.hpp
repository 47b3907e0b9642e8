// SPDX-License-Identifier: MIT
// The static experiments of the reference app, each one frame pair per pose, no robot motion:
//  - A2 (Sec. III-A, Fig. 4(c)): normal estimation at 12 torso targets (anterior, anterior-
//    lateral, lateral, 4 rows each); ground truth: the mean normal of a 3 cm-radius disc.
//  - A3 (Fig. 4(b)): Chamfer distance between the fused cloud and the true surface of a
//    breast-phantom-like dome.
//  - The estimator comparison (beyond the paper): each estimator on the forearm, the probe
//    0-1.5 cm off the ridge, and on the torso targets.
#pragma once

#include "app/closed_loop.hpp"
#include "app/progress.hpp"

#include <asee/metrics/chamfer.hpp>
#include <asee/metrics/stats.hpp>

#include <fstream>

namespace asee::app {

/// A probe pose whose axis meets the surface point p (outward normal n) after `standoff` [m],
/// tilted by `tilt` [rad] about an axis perpendicular to n.
inline Eigen::Isometry3d probe_pose_at(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double tilt,
                                       const Eigen::Vector3d& tilt_axis_hint, double standoff) {
  const Eigen::Vector3d axis = (tilt_axis_hint - tilt_axis_hint.dot(n) * n).normalized();
  const Eigen::Vector3d z = Eigen::AngleAxisd(tilt, axis) * (-n);
  Eigen::Vector3d x = (Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(z) * z);
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = p - standoff * z;
  return T;
}

struct EstimatorErrors {
  std::vector<double> paper, tip;  ///< [deg] per case; NaN-free (invalid estimates are counted)
  int paper_invalid = 0, tip_invalid = 0;
};

/// Runs both estimators on the filtered cloud of one frame pair; returns the true normal's errors.
inline void estimate_both(Pipeline<>& pipe, const OrganizedCloud& c1, const OrganizedCloud& c2,
                          const Eigen::Vector3d& truth_probe, EstimatorErrors& e) {
  pipe.perception.estimator.settings.method = NormalMethod::kPaper;
  const NormalEstimate paper = pipe.perception.process(c1, c2).estimate;
  const PerceptionPipeline<>& pp = pipe.perception;
  const std::vector<VoxelCameras>& cams = pp.filtered_cameras();
  const NormalEstimate tip = pipe.perception.estimator.tip.apply(pp.filtered_cloud(), pp.rig().cam1_T_probe,
                                                                 pp.estimator.settings.roi, cams.empty() ? nullptr : &cams);
  if (paper.valid()) e.paper.push_back(angle_deg(paper.normal_probe.cast<double>(), truth_probe));
  else ++e.paper_invalid;
  if (tip.valid()) e.tip.push_back(angle_deg(tip.normal_probe.cast<double>(), truth_probe));
  else ++e.tip_invalid;
}

struct A2Result {
  EstimatorErrors errors;  ///< per target, both estimators
  MeanStd paper_deg, tip_deg;
  std::vector<std::string> labels;
};

/// Gives the pipeline the rig as calibrated (rs's calibration error), not the simulated truth.
inline void set_calibrated_rig(Pipeline<>& pipe, const sim::RigSettings& rs) {
  const sim::CalibratedRig c = sim::calibrated_rig(rs.cam1_T_cam2, rs.cam1_T_probe, rs.flange_T_probe, rs.calibration);
  pipe.set_rig(c.cam1_T_cam2, c.cam1_T_probe, c.flange_T_probe);
}

inline A2Result run_a2(const sim::RigSettings& rs, const PipelineSetup& setup, const Progress& progress,
                       const std::string& csv_path) {
  sim::SimRig rig(rs);
  const Eigen::Vector3d centre(0.45, 0.0, 0.05);
  const Eigen::Vector3d semi(0.17, 0.13, 0.11);  // left-right, head-foot, front-back [m]
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = centre;
  sim::Ellipsoid& torso = rig.scene.add<sim::Ellipsoid>(body, semi);
  rig.finish_scene();
  Pipeline<> pipe;
  setup(pipe);
  set_calibrated_rig(pipe, rs);
  A2Result r;
  std::ofstream csv(csv_path);
  csv << "target,region,paper_error_deg,tip_error_deg\n";
  const double azimuth[3] = {0.0, 0.7, 1.25};  // anterior, anterior-lateral, lateral [rad]
  const char* region[3] = {"anterior", "anterior-lateral", "lateral"};
  const double elevation[4] = {0.45, 0.15, -0.15, -0.45};
  int target = 0;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 3; ++col) {
      ++target;  // targets 1, 4, 7, 10 anterior; 2, 5, 8, 11 anterior-lateral; 3, 6, 9, 12 lateral
      const double a = azimuth[col], b = elevation[row];
      const Eigen::Vector3d u(std::cos(b) * std::sin(a), std::sin(b), std::cos(b) * std::cos(a));
      const Eigen::Vector3d p = centre + semi.cwiseProduct(u);
      const Eigen::Vector3d n = torso.normal_at(p);
      // Positioned by hand, not normal: 15 deg off, 1 cm above the skin along the axis.
      const Eigen::Isometry3d T = probe_pose_at(p, n, 15.0 * kRadPerDeg<double>,
                                                Eigen::Vector3d(std::cos(target), std::sin(target), 0.3), 0.01);
      OrganizedCloud c1, c2;
      rig.render_at(T, c1, c2);
      const Eigen::Vector3d truth = T.linear().transpose() * -sim::disc_normal(torso, p, 0.03);
      const std::size_t np = r.errors.paper.size(), nt = r.errors.tip.size();
      estimate_both(pipe, c1, c2, truth, r.errors);
      const double ep = r.errors.paper.size() > np ? r.errors.paper.back() : -1.0;
      const double et = r.errors.tip.size() > nt ? r.errors.tip.back() : -1.0;
      csv << target << ',' << region[col] << ',' << ep << ',' << et << '\n';
      r.labels.push_back(region[col]);
      progress.line("A2", "target " + std::to_string(target) + " (" + region[col] + "): paper " + fmt(ep, 2) +
                              " deg, tip " + fmt(et, 2) + " deg");
    }
  }
  r.paper_deg = mean_std(r.errors.paper);
  r.tip_deg = mean_std(r.errors.tip);
  return r;
}

struct A3Result {
  ChamferResult chamfer;
  std::size_t fused_points = 0, truth_points = 0;
};

inline A3Result run_a3(const sim::RigSettings& rs, const PipelineSetup& setup, const Progress& progress) {
  sim::SimRig rig(rs);
  Eigen::Isometry3d home;
  Pipeline<> pipe;
  setup(pipe);
  set_calibrated_rig(pipe, rs);
  rig.kinematics().forward(pipe.workflow.settings.q_home, home);
  const Eigen::Vector3d down = home.linear().col(2);
  // A dome (breast phantom: 14 cm across, 5 cm high) on a table, its top 4 cm below the tip.
  const Eigen::Vector3d top = home.translation() + 0.04 * down;
  Eigen::Isometry3d dome = Eigen::Isometry3d::Identity();
  dome.linear() = home.linear();
  dome.translation() = top + 0.05 * down;
  rig.scene.add<sim::Ellipsoid>(dome, Eigen::Vector3d(0.07, 0.07, 0.05));
  rig.scene.add<sim::Plane>(top + 0.05 * down, -down);
  rig.finish_scene();
  OrganizedCloud c1, c2;
  rig.render_at(home, c1, c2);
  pipe.perception.process(c1, c2);
  std::vector<Eigen::Vector3f> truth;
  rig.render_truth(home, truth);
  // Both clouds within the crop range, as the fused cloud is.
  const float zmin = pipe.perception.crop.settings.z_min, zmax = pipe.perception.crop.settings.z_max;
  std::vector<Eigen::Vector3f> truth_in;
  for (const auto& p : truth)
    if (p.z() >= zmin && p.z() <= zmax) truth_in.push_back(p);
  A3Result r;
  r.fused_points = pipe.perception.fused_cloud().size();
  r.truth_points = truth_in.size();
  r.chamfer = chamfer_distance(pipe.perception.fused_cloud().points, truth_in);
  progress.line("A3", "fused " + std::to_string(r.fused_points) + " points vs " + std::to_string(r.truth_points) +
                          " true surface points: Chamfer " + fmt(r.chamfer.distance * 1e3, 3) + " mm");
  return r;
}

struct ForearmComparison {
  std::vector<double> offsets_cm;
  std::vector<double> paper_deg, tip_deg;  ///< per offset (-1 when invalid)
  MeanStd tip_all;
};

inline ForearmComparison run_forearm_estimators(const sim::RigSettings& rs, const PipelineSetup& setup,
                                                const Progress& progress, const std::string& csv_path) {
  ForearmComparison r;
  std::ofstream csv(csv_path);
  csv << "offset_cm,paper_error_deg,tip_error_deg\n";
  Pipeline<> pipe;
  setup(pipe);
  set_calibrated_rig(pipe, rs);
  for (double off : {0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5}) {
    sim::SimRig rig(rs);
    Eigen::Isometry3d T;
    rig.kinematics().forward(pipe.workflow.settings.q_home, T);
    const Eigen::Vector3d truth = sim::add_forearm(rig.scene, T, off * 0.01);
    rig.finish_scene();
    OrganizedCloud c1, c2;
    rig.render_at(T, c1, c2);
    EstimatorErrors e;
    estimate_both(pipe, c1, c2, truth, e);
    r.offsets_cm.push_back(off);
    r.paper_deg.push_back(e.paper.empty() ? -1.0 : e.paper[0]);
    r.tip_deg.push_back(e.tip.empty() ? -1.0 : e.tip[0]);
    csv << off << ',' << r.paper_deg.back() << ',' << r.tip_deg.back() << '\n';
    progress.line("EST", "forearm, probe " + fmt(off, 2) + " cm off the ridge: paper " + fmt(r.paper_deg.back(), 2) +
                             " deg, tip " + fmt(r.tip_deg.back(), 2) + " deg");
  }
  std::vector<double> valid;
  for (double v : r.tip_deg)
    if (v >= 0.0) valid.push_back(v);
  r.tip_all = mean_std(valid);
  return r;
}

}  // namespace asee::app
