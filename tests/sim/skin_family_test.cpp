// SPDX-License-Identifier: MIT
// The pipeline's default tip estimator over a family of skins that give and of D405 frames as
// they come (sim/skin_family.hpp): every frame draws its dimple (depth, extent, drag), its motion,
// camera 2's delay, the breath, the gel and the calibration error from its seed. One row per
// target, profile and axis; each row must meet its target's goal over the frames it answers kOk:
// plane <= 0.5 / 0.8 deg mean / max, torso <= 1.2 / 2.5, forearm (0-15 mm off the ridge) <= 1.5 /
// 3.0, declining at most 5 % of its frames. Over the whole family the stated uncertainty must be
// calibrated (the true error within 3 sigma in >= 99 % of the kOk frames) and no kOk frame may be
// more than 5 deg off. ASEE_FAMILY_CSV=<file> writes every frame (docs/perception.md's figures);
// ASEE_FAMILY_ONLY=<target> runs that target's rows only.
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/skin_family.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace asee;

namespace skin_family {  // file-local (the tests build as one unit)

constexpr int kFramesPerMember = 24;

enum class Target { kPlane, kTorso, kForearm };

const char* name(Target t) { return t == Target::kPlane ? "plane" : t == Target::kTorso ? "torso" : "forearm"; }

struct Goal {
  double mean_deg, max_deg;
};
Goal goal(Target t) { return t == Target::kPlane ? Goal{0.5, 0.8} : t == Target::kTorso ? Goal{1.2, 2.5} : Goal{1.5, 3.0}; }

// The plane's 4 poses (normal tilted about probe x, y and between) and the torso's 3 (azimuth,
// elevation [rad]; the probe 0.15 rad off the normal).
const Eigen::Vector3d kPlaneNormals[] = {
    Eigen::Vector3d::UnitZ(), Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ(),
    Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ(),
    Eigen::AngleAxisd(0.52, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d::UnitZ()};
const double kTorsoPoses[][2] = {{0.0, 0.15}, {0.7, -0.15}, {1.25, 0.45}};

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad<double>;
}

struct Row {
  double sum = 0.0, max = 0.0, worst_depth = 0.0;
  int ok = 0, declined = 0, frames = 0, worst_frame = -1;
  double mean() const { return ok ? sum / ok : 0.0; }
};

struct Family {
  int ok_frames = 0, within_3_sigma = 0, ok_over_5 = 0;
  double worst_ok = 0.0;
  std::FILE* csv = nullptr;
};

Row run_member(Target target, sim::DimpleProfile profile, sim::DimpleAxis axis, std::uint64_t seed0, Family& fam) {
  const sim::SkinFamilySettings fs;
  sim::PressRig rig;
  PerceptionPipeline<> p;
  Row row;
  for (int k = 0; k < kFramesPerMember; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull);
    const sim::SkinDraw d = sim::draw_skin(profile, axis, target == Target::kTorso, fs, rng);
    const int pose = static_cast<int>(rng() % (target == Target::kPlane ? 4 : 3));
    const double offset = std::uniform_real_distribution<double>(0.0, 0.015)(rng);
    auto build = [&](sim::Scene& sc, const Eigen::Isometry3d& T) -> Eigen::Vector3d {
      switch (target) {
        case Target::kPlane: return sim::add_tilted_plane(sc, T, kPlaneNormals[pose]);
        case Target::kTorso: return sim::add_torso(sc, T, kTorsoPoses[pose][0], kTorsoPoses[pose][1], 0.15);
        case Target::kForearm: return sim::add_forearm(sc, T, offset);
      }
      return Eigen::Vector3d::UnitZ();
    };
    sim::PressedFrame f;
    sim::render_family_frame(build, d, rig, fs, seed, f);
    EXPECT_EQ(p.set_rig(f.calibrated.cam1_T_cam2.cast<float>(), f.calibrated.cam1_T_probe.cast<float>()), Status::kOk);
    const NormalEstimate e = p.process(f.cam1, f.cam2).estimate;
    ++row.frames;
    const double err = e.normal_probe.allFinite() && e.normal_probe.norm() > 0.5
                           ? angle_deg(e.normal_probe.cast<double>(), f.truth_probe)
                           : 180.0;
    if (fam.csv)
      std::fprintf(fam.csv, "%s,%s,%s,%llu,%.5f,%.4f,%.3f,%d,%.3f,%.3f,%.4f,%.2f,%s,%.4f\n", name(target),
                   sim::to_string(profile), sim::to_string(axis), static_cast<unsigned long long>(seed), d.depth,
                   d.extent, d.axis_share, d.moving ? 1 : 0, d.camera_offset, d.gel_share, d.drag, err,
                   to_string(e.status), e.sigma_deg);
    if (!e.valid()) {
      ++row.declined;
      std::printf("    declined: %s seed %llu (%s)\n", name(target), static_cast<unsigned long long>(seed),
                  to_string(e.status));
      continue;
    }
    ++row.ok;
    row.sum += err;
    if (err > row.max) {
      row.max = err;
      row.worst_frame = k;
      row.worst_depth = d.depth;
    }
    ++fam.ok_frames;
    if (err <= 3.0 * e.sigma_deg) ++fam.within_3_sigma;
    fam.worst_ok = std::max(fam.worst_ok, err);
    if (err > 5.0) ++fam.ok_over_5;
  }
  return row;
}

}  // namespace skin_family

using namespace skin_family;

TEST(SkinFamily, TipNormalHoldsOnEveryProfileAndAxis) {
  Family fam;
  if (const char* path = std::getenv("ASEE_FAMILY_CSV")) {
    fam.csv = std::fopen(path, "w");
    ASSERT_NE(fam.csv, nullptr) << "cannot write " << path;
    std::fprintf(fam.csv, "target,profile,axis,seed,depth_m,extent_m,axis_share,moving,camera_offset_s,gel_share,"
                          "drag,error_deg,status,sigma_deg\n");
  }
  const sim::DimpleProfile profiles[] = {sim::DimpleProfile::kQuartic, sim::DimpleProfile::kRaisedCosine,
                                         sim::DimpleProfile::kFlatPunch};
  const sim::DimpleAxis axes[] = {sim::DimpleAxis::kProbe, sim::DimpleAxis::kBetween, sim::DimpleAxis::kNormal};
  std::printf("| target | profile | axis | frames | kOk | declined | mean [deg] | max [deg] | goal |\n");
  std::uint64_t seed = 5000;
  const char* only = std::getenv("ASEE_FAMILY_ONLY");  // one target's rows, e.g. "forearm"
  for (Target t : {Target::kPlane, Target::kTorso, Target::kForearm}) {
    const Goal g = goal(t);
    if (only && std::string(only) != name(t)) {
      seed += 9000;
      continue;
    }
    for (sim::DimpleProfile pr : profiles) {
      for (sim::DimpleAxis ax : axes) {
        const Row r = run_member(t, pr, ax, seed, fam);
        seed += 1000;
        std::printf("| %s | %s | %s | %d | %d | %d | %.2f | %.2f | %.1f / %.1f |\n", name(t), sim::to_string(pr),
                    sim::to_string(ax), r.frames, r.ok, r.declined, r.mean(), r.max, g.mean_deg, g.max_deg);
        std::fflush(stdout);
        EXPECT_LE(r.mean(), g.mean_deg) << name(t) << ", " << sim::to_string(pr) << ", " << sim::to_string(ax);
        EXPECT_LE(r.max, g.max_deg) << name(t) << ", " << sim::to_string(pr) << ", " << sim::to_string(ax)
                                    << ": worst frame " << r.worst_frame << " at depth " << r.worst_depth * 1e3 << " mm";
        EXPECT_LE(r.declined, kFramesPerMember / 20) << "more than 5 % declined";
      }
    }
  }
  if (fam.csv) std::fclose(fam.csv);
  const double covered = fam.ok_frames ? static_cast<double>(fam.within_3_sigma) / fam.ok_frames : 0.0;
  std::printf("family: %d kOk frames, worst %.2f deg, %d above 5 deg; error <= 3 sigma in %d (%.2f %%)\n",
              fam.ok_frames, fam.worst_ok, fam.ok_over_5, fam.within_3_sigma, 100.0 * covered);
  EXPECT_EQ(fam.ok_over_5, 0);
  EXPECT_GE(covered, 0.99) << "the stated uncertainty is not calibrated";
}
