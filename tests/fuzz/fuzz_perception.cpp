// SPDX-License-Identifier: MIT
// libFuzzer target: the perception chain on hostile clouds. The bytes are a small header
// (settings flags, per camera: layout, point count, width/height, a quadric surface under the
// probe tip) followed by point overrides (raw floats, NaN/Inf/huge/denormal values, duplicates,
// offsets). Runs PerceptionPipeline<>::process (both estimator methods, two frames), each
// estimator on its own, OrganizedRoiNormal, and Pipeline::step, and checks the output contract.
#include "fuzz_util.hpp"

#include "asee/perception/organized_normal.hpp"
#include "asee/pipeline/pipeline.hpp"
#include "asee/points/point_view.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using asee::NormalEstimate;
using asee::Status;
using asee_fuzz::ByteReader;

constexpr std::size_t kMaxPoints = 1500;  // per camera: keeps one input at a few ms

struct CloudSpec {
  std::uint8_t layout = 0;  // 0 empty, 1 unorganized, 2 organized, 3 organized with raw (wrong) dims
  std::size_t count = 0;
  std::size_t width = 0, height = 0;
  double a = 0.01, b = 0, c = 0, d = 0, e = 0, f = 0;  // z_probe = a + b x + c y + d x^2 + e x y + f y^2
  double noise = 0, span = 0.1;
  std::size_t stride = 3;
};

CloudSpec read_spec(ByteReader& in, bool padded) {
  CloudSpec s;
  s.layout = in.u8() % 4;
  s.count = s.layout == 0 ? 0 : in.u16() % (kMaxPoints + 1);
  if (s.layout == 2) {
    s.width = 1 + in.u8() % 120;
    s.height = (s.count + s.width - 1) / s.width;  // width * height may exceed count
    if (in.u8() & 1) s.count = s.width * s.height > kMaxPoints ? s.count : s.width * s.height;
  } else if (s.layout == 3) {
    s.width = static_cast<std::size_t>(in.u64());
    s.height = static_cast<std::size_t>(in.u64());
  }
  s.a = 0.002 + 0.03 * (in.u8() / 255.0);
  s.b = in.i8() / 128.0;
  s.c = in.i8() / 128.0;
  s.d = in.i8() / 6.0;
  s.e = in.i8() / 6.0;
  s.f = in.i8() / 6.0;
  s.noise = 0.002 * (in.u8() / 255.0);
  s.span = 0.005 + 0.15 * (in.u8() / 255.0);
  s.stride = padded ? 4 : 3;
  return s;
}

// Deterministic noise in [-1, 1] from an index.
double hash_noise(std::uint64_t i) {
  asee::SplitMix64 g(i * 0x9e3779b97f4a7c15ull + 1);
  return 2.0 * g.uniform() - 1.0;
}

// Surface points on a grid in the probe frame, mapped into the camera's own frame.
void generate(const CloudSpec& s, const Eigen::Isometry3f& cam_T_probe, std::uint64_t salt, std::vector<float>& buf) {
  buf.assign(s.count * s.stride, 0.0f);
  const std::size_t side = s.width > 0 && s.layout == 2
                               ? s.width
                               : static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(s.count)))) + 1;
  for (std::size_t i = 0; i < s.count; ++i) {
    const double x = (static_cast<double>(i % side) / static_cast<double>(side) - 0.5) * s.span;
    const double y = (static_cast<double>(i / side) / static_cast<double>(side) - 0.5) * s.span;
    const double z = s.a + s.b * x + s.c * y + s.d * x * x + s.e * x * y + s.f * y * y +
                     s.noise * hash_noise(salt * 7919 + i);
    const Eigen::Vector3f p = cam_T_probe * Eigen::Vector3f(float(x), float(y), float(z));
    for (int k = 0; k < 3; ++k) buf[i * s.stride + static_cast<std::size_t>(k)] = p[k];
    if (s.stride > 3) buf[i * s.stride + 3] = std::numeric_limits<float>::quiet_NaN();  // padding is never read
  }
}

// Point overrides over both clouds (index modulo the total).
void apply_overrides(ByteReader& in, std::vector<float>& b1, std::size_t n1, std::size_t st1, std::vector<float>& b2,
                     std::size_t n2, std::size_t st2) {
  const std::size_t total = n1 + n2;
  if (total == 0) return;
  auto at = [&](std::size_t k) -> float* {
    k %= total;
    return k < n1 ? &b1[k * st1] : &b2[(k - n1) * st2];
  };
  while (!in.empty()) {
    float* p = at(in.u16());
    const std::uint8_t tag = in.u8();
    switch (tag % 7) {
      case 0:
        for (int k = 0; k < 3; ++k) p[k] = in.raw_f32();
        break;
      case 1:
        for (int k = 0; k < 3; ++k) {
          const std::uint8_t sel = in.u8();
          if (sel & 0x80) p[k] = asee_fuzz::special<float>(sel);
        }
        break;
      case 2: {
        const float* q = at(in.u16());
        for (int k = 0; k < 3; ++k) p[k] = q[k];
        break;
      }
      case 3: {
        const float scale = std::ldexp(1.0f, in.u8() % 140 - 20);
        for (int k = 0; k < 3; ++k) p[k] *= scale;
        break;
      }
      case 4:
        p[in.u8() % 3] = asee_fuzz::special<float>(static_cast<std::uint8_t>(7 + in.u8() % 3));
        break;
      case 5:
        for (int k = 0; k < 3; ++k) p[k] += 0.001f * static_cast<float>(in.i8());
        break;
      default: {  // a run of duplicates of this point
        const std::size_t run = in.u8() % 64;
        const std::size_t k0 = in.u16();
        for (std::size_t r = 0; r < run; ++r) {
          float* q = at(k0 + r);
          for (int k = 0; k < 3; ++k) q[k] = p[k];
        }
        break;
      }
    }
  }
}

bool is_zero(const Eigen::Vector3f& v) { return v.x() == 0.0f && v.y() == 0.0f && v.z() == 0.0f; }

void check_estimate(const NormalEstimate& e, std::size_t cloud_points) {
  ASEE_FUZZ_CHECK(e.status != Status::kNotInitialized);
  ASEE_FUZZ_CHECK(std::string(asee::to_string(e.status)) != "unknown");
  if (e.status == Status::kOk) {
    ASEE_FUZZ_CHECK(e.normal_probe.allFinite());
    ASEE_FUZZ_CHECK(std::fabs(e.normal_probe.norm() - 1.0f) < 1e-4f);
    ASEE_FUZZ_CHECK(e.normal_probe.z() >= 0.0f);
    ASEE_FUZZ_CHECK(e.normal_cam1.allFinite());
    ASEE_FUZZ_CHECK(std::fabs(e.normal_cam1.norm() - 1.0f) < 1e-4f);
    ASEE_FUZZ_CHECK(std::isfinite(e.spread_deg) && e.spread_deg >= 0.0f && e.spread_deg <= 180.0f);
  } else {
    ASEE_FUZZ_CHECK(is_zero(e.normal_probe));
    ASEE_FUZZ_CHECK(is_zero(e.normal_cam1));
  }
  ASEE_FUZZ_CHECK(e.points_in_roi <= cloud_points);
  ASEE_FUZZ_CHECK(e.points_used <= cloud_points);
}

template <class C1, class C2>
void check_result(const asee::PerceptionResult& r, const asee::PerceptionPipeline<>& p, const C1& c1, const C2& c2) {
  const asee::StageCounts& k = r.counts;
  ASEE_FUZZ_CHECK(k.cam1_in == asee::cloud_size(c1));
  ASEE_FUZZ_CHECK(k.cam2_in == asee::cloud_size(c2));
  ASEE_FUZZ_CHECK(k.cam1_cropped <= k.cam1_in && k.cam2_cropped <= k.cam2_in);
  ASEE_FUZZ_CHECK(k.cam1_sampled <= k.cam1_cropped && k.cam2_sampled <= k.cam2_cropped);
  ASEE_FUZZ_CHECK(k.fused <= k.cam1_sampled + k.cam2_sampled);
  ASEE_FUZZ_CHECK(k.after_probe_exclusion <= k.fused);
  ASEE_FUZZ_CHECK(k.after_voxel_grid <= k.after_probe_exclusion);
  ASEE_FUZZ_CHECK(k.after_outlier_removal <= k.after_voxel_grid);
  ASEE_FUZZ_CHECK(p.filtered_cloud().size() == k.after_outlier_removal);
  check_estimate(r.estimate, k.after_outlier_removal);
  if (r.estimate.status == Status::kOk) ASEE_FUZZ_CHECK(k.after_outlier_removal > 0);
  ASEE_FUZZ_CHECK(std::isnan(r.near_dz) || std::isfinite(r.near_dz));
  if (r.estimate.status == Status::kOk) ASEE_FUZZ_CHECK(std::isfinite(r.near_dz));
  for (const auto& q : p.filtered_cloud()) ASEE_FUZZ_CHECK(q.allFinite());
  static const bool verbose = std::getenv("ASEE_FUZZ_VERBOSE") != nullptr;  // to inspect seeds
  if (verbose)
    std::fprintf(stderr, "perception: %s in %zu+%zu cropped %zu+%zu fused %zu excl %zu voxels %zu kept %zu used %zu\n",
                 asee::to_string(r.estimate.status), k.cam1_in, k.cam2_in, k.cam1_cropped, k.cam2_cropped, k.fused,
                 k.after_probe_exclusion, k.after_voxel_grid, k.after_outlier_removal, r.estimate.points_used);
  const asee::StageTimings& t = r.timings;
  ASEE_FUZZ_CHECK(std::isfinite(t.total) && t.total >= 0.0);
}

void configure(asee::PerceptionPipeline<>& p, std::uint8_t flags, ByteReader& in) {
  if (flags & 0x04) p.downsample.settings.max_points = 1 + in.u16() % 500;
  if (flags & 0x08) p.outlier_removal.settings.k = 1 + in.u8() % 10;
  if (flags & 0x10) {
    const std::size_t m = in.u8();
    p.estimator.settings.roi.min_points = m;
    p.estimator.tip.settings.min_fit_points = m;
  }
  if (flags & 0x40) {  // one setting outside its domain: the chain must say so, not crash
    switch (in.u8() % 6) {
      case 0: p.voxel_grid.settings.leaf = 0.0f; break;
      case 1: p.crop.settings.z_min = 1.0f; break;
      case 2: p.outlier_removal.settings.std_mul = std::numeric_limits<double>::quiet_NaN(); break;
      case 3: p.outlier_removal.settings.k = 0; break;
      case 4: p.downsample.settings.max_points = 0; break;
      default: p.voxel_grid.settings.leaf = 1e-9f; break;  // far too small for the extent
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::uint8_t flags = in.u8();
  const bool padded = flags & 0x20;
  const CloudSpec s1 = read_spec(in, padded), s2 = read_spec(in, padded);
  const Eigen::Isometry3f cam1_T_probe = asee::asee2::cam1_T_probe<float>();
  const Eigen::Isometry3f cam1_T_cam2 = asee::asee2::cam1_T_cam2<float>();
  std::vector<float> b1, b2;
  generate(s1, cam1_T_probe, 1, b1);
  generate(s2, cam1_T_cam2.inverse() * cam1_T_probe, 2, b2);
  asee::PerceptionPipeline<> pipe;
  configure(pipe, flags, in);
  const std::uint8_t frame_bits = in.u8();
  apply_overrides(in, b1, s1.count, s1.stride, b2, s2.count, s2.stride);

  auto view = [](const CloudSpec& s, const std::vector<float>& b) {
    asee::PointView<float> v;
    v.data = b.empty() ? nullptr : b.data();
    v.count = s.count;
    v.stride = s.stride;
    v.width = s.layout >= 2 ? s.width : 0;
    v.height = s.layout >= 2 ? s.height : 0;
    return v;
  };
  const asee::PointView<float> v1 = view(s1, b1), v2 = view(s2, b2);

  // The chain, frame 1 with the flag's method, frame 2 (stateful stages carry over) with the other.
  pipe.estimator.settings.method = (flags & 1) ? asee::NormalMethod::kPaper : asee::NormalMethod::kTipSurface;
  check_result(pipe.process(v1, v2), pipe, v1, v2);
  if (flags & 0x02) {
    pipe.estimator.settings.method = (flags & 1) ? asee::NormalMethod::kTipSurface : asee::NormalMethod::kPaper;
    check_result(pipe.process(v1, v2), pipe, v1, v2);
  }
  // A dropped camera on one side.
  if (frame_bits & 0x01) check_result(pipe.process(v1, asee::PointView<float>{}), pipe, v1, asee::PointView<float>{});

  // Each estimator method on its own: on the filtered cloud and on the raw cam1 points.
  std::vector<Eigen::Vector3f> raw(s1.count);
  for (std::size_t i = 0; i < s1.count; ++i) raw[i] = asee::cloud_point(v1, i);
  for (asee::NormalMethod m : {asee::NormalMethod::kPaper, asee::NormalMethod::kTipSurface}) {
    asee::NormalEstimator est;
    est.settings.method = m;
    if (frame_bits & 0x02) {
      est.settings.roi.min_points = 3;
      est.tip.settings.min_fit_points = 6;
    }
    if (frame_bits & 0x02) {  // the pipeline ran this estimator already with its own settings
      const std::vector<Eigen::Vector3f> filtered = pipe.filtered_cloud();
      check_estimate(est.apply(filtered, cam1_T_probe), filtered.size());
    }
    bool finite = true;
    for (const auto& q : raw) finite = finite && q.allFinite();
    if (!finite || raw.size() <= 400) {  // dense raw clouds are slow to fit and add little
      const NormalEstimate e = est.apply(raw, cam1_T_probe);
      check_estimate(e, raw.size());
      if (!finite) ASEE_FUZZ_CHECK(e.status == Status::kNonFiniteInput);
    }
  }
  // The organized fast path (clouds that are not organized must give kInvalidArgument).
  {
    asee::OrganizedRoiNormal org;
    if (frame_bits & 0x02) org.settings.roi.min_points = 3;
    const NormalEstimate e = org.apply(v1, v2, cam1_T_cam2, cam1_T_probe);
    check_estimate(e, s1.count + s2.count);
    if ((s1.count > 0 && !asee::is_organized(v1)) || (s2.count > 0 && !asee::is_organized(v2)))
      ASEE_FUZZ_CHECK(e.status == Status::kInvalidArgument);
  }
  // The whole frame step: landing/scanning with the fuzzed clouds; the command must be safe.
  if (frame_bits & 0x04) {
    asee::Pipeline<> pl;
    asee::FrameInput fi;
    fi.q = pl.workflow.settings.q_home;
    fi.force_z = (frame_bits & 0x08) ? 3.0 : 0.0;
    fi.request.start = true;
    for (int k = 0; k < 2; ++k) {
      fi.now = 0.04 * (k + 1);
      fi.cam1_stamp = fi.cam2_stamp = fi.force_stamp = fi.now;
      const asee::FrameOutput& o = pl.step(v1, v2, fi);
      ASEE_FUZZ_CHECK(o.perception != nullptr);
      check_estimate(o.perception->estimate, o.perception->counts.after_outlier_removal);
      ASEE_FUZZ_CHECK(o.tip_twist_base.allFinite() && o.qdot.allFinite());
      const asee::SafetySettings& sf = pl.controller.settings().safety;
      ASEE_FUZZ_CHECK(o.control.twist_body.head<3>().norm() <= sf.max_linear_speed * (1 + 1e-9));
      ASEE_FUZZ_CHECK(o.control.twist_body.tail<3>().norm() <= sf.max_angular_speed * (1 + 1e-9));
      fi.request.start = false;
    }
  }
  return 0;
}
