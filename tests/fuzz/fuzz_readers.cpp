// SPDX-License-Identifier: MIT
// libFuzzer target: the file readers on arbitrary bytes. The first byte picks the reader
// (0 npy, 1 pcd, 2 ply, 3 rig JSON; anything else runs all four on the rest). Checks that no
// reader crashes or throws, that an accepted cloud is consistent (points.size() == width *
// height, organized invalid points all-NaN, an empty one 0 wide and 1 tall), that errors are one
// non-empty line, and that an accepted rig has rigid transforms and an ordered probe box (and a
// refused one is untouched).
#include "fuzz_util.hpp"

#include "asee/io/npy.hpp"
#include "asee/io/pcd.hpp"
#include "asee/io/ply.hpp"
#include "asee/io/rig_json.hpp"

#include <cmath>
#include <string>

namespace {

using asee::io::CloudData;
using asee::io::ReadResult;

void check_error(const ReadResult& r, const char* prefix) {
  if (r.ok) {
    ASEE_FUZZ_CHECK(r.error.empty());
    return;
  }
  ASEE_FUZZ_CHECK(!r.error.empty());
  ASEE_FUZZ_CHECK(r.error.find('\n') == std::string::npos);
  ASEE_FUZZ_CHECK(r.error.rfind(prefix, 0) == 0);
}

void check_cloud(const ReadResult& r, const CloudData& c, bool may_be_organized) {
  if (!r.ok) return;
  ASEE_FUZZ_CHECK(c.points.size() == c.width * c.height);
  ASEE_FUZZ_CHECK(c.width == 0 || c.points.size() / c.width == c.height);  // no wrap-around
  if (!may_be_organized) ASEE_FUZZ_CHECK(c.height == 1);
  if (c.points.empty()) ASEE_FUZZ_CHECK(c.width == 0 && c.height == 1);  // one empty form
  if (c.organized()) {
    for (const Eigen::Vector3f& p : c.points) ASEE_FUZZ_CHECK(p.allFinite() || p.array().isNaN().all());
  }
}

void check_rig(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  asee::io::RigConfig cfg;
  cfg.cam1_T_cam2.translation() = Eigen::Vector3f(7.0f, 8.0f, 9.0f);  // a sentinel
  const ReadResult r = asee::io::read_rig_json(text, cfg);
  check_error(r, "rig_json: ");
  if (!r.ok) {
    ASEE_FUZZ_CHECK(cfg.cam1_T_cam2.translation() == Eigen::Vector3f(7.0f, 8.0f, 9.0f));
    ASEE_FUZZ_CHECK(!cfg.flange_T_probe && !cfg.probe_box_min && !cfg.probe_box_max);
    return;
  }
  auto rigid = [](const Eigen::Isometry3f& T) {
    const Eigen::Matrix3f R = T.linear();
    return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() < 1e-5f &&
           R.determinant() > 0.0f;
  };
  ASEE_FUZZ_CHECK(rigid(cfg.cam1_T_cam2));
  ASEE_FUZZ_CHECK(rigid(cfg.cam1_T_probe));
  if (cfg.flange_T_probe) ASEE_FUZZ_CHECK(rigid(*cfg.flange_T_probe));
  ASEE_FUZZ_CHECK(cfg.probe_box_min.has_value() == cfg.probe_box_max.has_value());
  if (cfg.probe_box_min) {
    ASEE_FUZZ_CHECK(cfg.probe_box_min->allFinite() && cfg.probe_box_max->allFinite());
    ASEE_FUZZ_CHECK((cfg.probe_box_min->array() <= cfg.probe_box_max->array()).all());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t which = data[0];
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  CloudData c;
  if (which == 0 || which > 3) {
    const ReadResult r = asee::io::read_npy(body, n, c);
    check_error(r, "npy: ");
    check_cloud(r, c, true);
  }
  if (which == 1 || which > 3) {
    const ReadResult r = asee::io::read_pcd(body, n, c);
    check_error(r, "pcd: ");
    check_cloud(r, c, true);
  }
  if (which == 2 || which > 3) {
    const ReadResult r = asee::io::read_ply(body, n, c);
    check_error(r, "ply: ");
    check_cloud(r, c, false);
  }
  if (which == 3 || which > 3) check_rig(body, n);
  return 0;
}
