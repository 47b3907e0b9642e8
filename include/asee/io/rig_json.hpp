// SPDX-License-Identifier: MIT
// RigConfig and its JSON reader: the A-SEE rig's transforms (a_T_b maps points from frame b into
// frame a) [m], as in MXHsj/asee2 and /work/shared/data/asee2/rig.json:
//   "cam1_T_cam2", "cam1_T_probe" (required), "flange_T_probe" (optional): 4x4 row-major nested
//   lists; last row 0 0 0 1; rotation orthonormal within 1e-4 with det +1 (re-orthonormalized).
//   "probe_box_min", "probe_box_max" (optional, both or neither): 3-vectors [m], min <= max.
//   "load" (optional): the mount's mass for the robot's model (franka::Robot::setLoad), an
//   object {"mass" [kg] in (0, kMaxLoadMass], "center_of_mass" [m] in the flange frame, within
//   0.5 m, "inertia" [kg m^2] about the centre of mass, a 3x3 nested list, symmetric, positive
//   semidefinite}.
// Other keys are ignored. The text is parsed by nlohmann_json (strict RFC 8259: no comments, no
// NaN, UTF-8 strings); on top of it a key given twice in one object and nesting deeper than
// kRigJsonMaxDepth are refused, so a rig file never means two things. Needs asee::io, and
// nlohmann_json 3.7 or newer (Ubuntu 20.04's, ROS Noetic's): it uses only the parser-callback
// parse, get_ref, find and the exception types, which 3.7 has; docs/io.md says what needs which.
#pragma once

#include "asee/core/rigid_motion.hpp"
#include "asee/io/detail/parse_util.hpp"
#include "asee/io/file_bytes.hpp"
#include "asee/io/read_result.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#if NLOHMANN_JSON_VERSION_MAJOR < 3 || (NLOHMANN_JSON_VERSION_MAJOR == 3 && NLOHMANN_JSON_VERSION_MINOR < 7)
#error "asee/io/rig_json.hpp needs nlohmann_json >= 3.7 (Ubuntu 20.04 / ROS Noetic ship 3.7.3)"
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace asee::io {

/// The probe mount (probe, cameras, brackets) as a payload of the arm.
struct RigLoad {
  double mass = 0;                                            ///< [kg]
  Eigen::Vector3d flange_c_load = Eigen::Vector3d::Zero();    ///< centre of mass, flange frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();          ///< about the centre of mass [kg m^2]
};

/// Franka's rated payload (Panda and FR3 data sheets: 3 kg) [kg].
constexpr double kMaxLoadMass = 3.0;

struct RigConfig {
  Eigen::Isometry3f cam1_T_cam2 = Eigen::Isometry3f::Identity();   ///< camera 2 in camera 1 [m]
  Eigen::Isometry3f cam1_T_probe = Eigen::Isometry3f::Identity();  ///< probe tip frame in camera 1 [m]
  std::optional<Eigen::Vector3f> probe_box_min;                    ///< probe box corner, probe frame [m]
  std::optional<Eigen::Vector3f> probe_box_max;                    ///< probe box corner, probe frame [m]
  std::optional<Eigen::Isometry3f> flange_T_probe;                 ///< probe tip frame in the flange [m]
  std::optional<RigLoad> load;                                     ///< the mount as the arm's payload
};

/// Deepest nesting of arrays and objects accepted in a rig file (the top-level object is 1).
constexpr int kRigJsonMaxDepth = 64;

namespace detail {

using Json = nlohmann::json;

inline ReadResult rig_fail(const std::string& msg) { return ReadResult::failure("rig_json: " + msg); }

/// Thrown by the parser callback to stop at the first duplicate key or too deep a nesting.
struct RigJsonRefusal {
  std::string what;
};

/// nlohmann's message without its "[json.exception.parse_error.101] " tag, at most 160
/// printable ASCII characters (it may quote the offending token).
inline std::string json_message(const char* what) {
  std::string_view m(what);
  if (!m.empty() && m.front() == '[') {
    const std::size_t close = m.find("] ");
    if (close != std::string_view::npos) m.remove_prefix(close + 2);
  }
  constexpr std::size_t kMax = 160;
  std::string out;
  for (std::size_t i = 0; i < m.size() && i < kMax; ++i) {
    const unsigned char u = static_cast<unsigned char>(m[i]);
    out += (u < 0x20 || u >= 0x7f) ? '?' : m[i];
  }
  if (m.size() > kMax) out += "...";
  return out;
}

/// Parse `text` into `out`: nlohmann_json, refusing duplicate keys and deep nesting.
inline ReadResult parse_rig_text(std::string_view text, Json& out) {
  std::vector<std::unordered_set<std::string>> keys;  // the keys seen so far, one set per open object
  const Json::parser_callback_t refuse = [&keys](int depth, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        if (depth >= kRigJsonMaxDepth) throw RigJsonRefusal{"nesting deeper than " + std::to_string(kRigJsonMaxDepth)};
        if (event == Json::parse_event_t::object_start) keys.emplace_back();
        break;
      case Json::parse_event_t::key: {
        const std::string& k = parsed.get_ref<const std::string&>();
        if (!keys.back().insert(k).second) throw RigJsonRefusal{"duplicate key " + quote(k)};
        break;
      }
      case Json::parse_event_t::object_end: keys.pop_back(); break;
      default: break;
    }
    return true;  // keep every value
  };
  try {
    // Comments stay refused: 3.9's ignore_comments defaults to false, and 3.7 has no such flag.
    out = Json::parse(text.begin(), text.end(), refuse, /*allow_exceptions=*/true);
  } catch (const RigJsonRefusal& r) {
    return rig_fail(r.what);
  } catch (const Json::exception& e) {
    return rig_fail(json_message(e.what()));
  }
  return ReadResult::success();
}

inline bool json_float(const Json& v, double& d) {
  if (!v.is_number()) return false;
  d = v.get<double>();
  return std::isfinite(d) && std::abs(d) <= static_cast<double>(std::numeric_limits<float>::max());
}

inline ReadResult rig_transform(const Json& v, const char* key, Eigen::Isometry3f& out) {
  const std::string k = std::string("'") + key + "'";
  if (!v.is_array() || v.size() != 4) return rig_fail(k + " must be a 4x4 nested list (4 rows)");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const Json& row = v[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      return rig_fail(k + " row " + std::to_string(r) + " must be a list of 4 numbers");
    for (int c = 0; c < 4; ++c) {
      double d = 0;
      if (!json_float(row[static_cast<std::size_t>(c)], d))
        return rig_fail(k + " entry (" + std::to_string(r) + ", " + std::to_string(c) + ") is not a float number");
      M(r, c) = d;
    }
  }
  if (M(3, 0) != 0.0 || M(3, 1) != 0.0 || M(3, 2) != 0.0 || M(3, 3) != 1.0)
    return rig_fail(k + " last row must be 0 0 0 1");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double dev = orthonormal_deviation(R);
  if (!(dev <= kOrthonormalTolerance))
    return rig_fail(k + " rotation is not orthonormal (|R^T R - I| = " + std::to_string(dev) + ")");
  if (!(R.determinant() > 0.0)) return rig_fail(k + " rotation is a reflection (det < 0)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  out = T.cast<float>();
  return ReadResult::success();
}

inline ReadResult rig_vector(const Json& v, const char* key, Eigen::Vector3f& out) {
  if (!v.is_array() || v.size() != 3) return rig_fail(std::string("'") + key + "' must be a list of 3 numbers [m]");
  for (int i = 0; i < 3; ++i) {
    double d = 0;
    if (!json_float(v[static_cast<std::size_t>(i)], d))
      return rig_fail(std::string("'") + key + "' entry " + std::to_string(i) + " is not a float number");
    out[i] = static_cast<float>(d);
  }
  return ReadResult::success();
}

inline ReadResult rig_load(const Json& v, RigLoad& out) {
  if (!v.is_object()) return rig_fail("'load' must be an object with mass, center_of_mass and inertia");
  for (auto it = v.begin(); it != v.end(); ++it)
    if (it.key() != "mass" && it.key() != "center_of_mass" && it.key() != "inertia")
      return rig_fail("'load' has an unknown key " + quote(it.key()) + " (mass, center_of_mass, inertia)");
  RigLoad l;
  const auto m = v.find("mass");
  if (m == v.end() || !json_float(*m, l.mass) || !(l.mass > 0.0 && l.mass <= kMaxLoadMass))
    return rig_fail("'load' mass must be a number in (0, 3] [kg] (Franka's rated payload)");
  const auto c = v.find("center_of_mass");
  Eigen::Vector3f cf;
  if (c == v.end()) return rig_fail("'load' needs center_of_mass [m], flange frame");
  if (ReadResult r = rig_vector(*c, "center_of_mass", cf); !r.ok) return r;
  l.flange_c_load = cf.cast<double>();
  if (!(l.flange_c_load.norm() <= 0.5)) return rig_fail("'load' center_of_mass is more than 0.5 m from the flange");
  const auto in = v.find("inertia");
  if (in == v.end() || !in->is_array() || in->size() != 3) return rig_fail("'load' inertia must be a 3x3 nested list [kg m^2]");
  for (int r = 0; r < 3; ++r) {
    const Json& row = (*in)[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 3) return rig_fail("'load' inertia row " + std::to_string(r) + " must be 3 numbers");
    for (int k = 0; k < 3; ++k)
      if (!json_float(row[static_cast<std::size_t>(k)], l.inertia(r, k)))
        return rig_fail("'load' inertia entry (" + std::to_string(r) + ", " + std::to_string(k) + ") is not a number");
  }
  const double scale = std::max(1e-12, l.inertia.cwiseAbs().maxCoeff());
  if (!((l.inertia - l.inertia.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale))
    return rig_fail("'load' inertia is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertia);
  if (!(es.eigenvalues()(0) >= -1e-12 * scale)) return rig_fail("'load' inertia is not positive semidefinite");
  out = l;
  return ReadResult::success();
}

inline ReadResult read_rig_json_impl(std::string_view text, RigConfig& cfg) {
  Json root;
  if (ReadResult r = parse_rig_text(text, root); !r.ok) return r;
  if (!root.is_object()) return rig_fail("top level must be an object");
  // The value of `key` in the top-level object, or nullptr.
  auto find = [&root](const char* key) -> const Json* {
    const auto it = root.find(key);
    return it == root.end() ? nullptr : &*it;
  };
  RigConfig c;
  for (const char* key : {"cam1_T_cam2", "cam1_T_probe"}) {
    const Json* v = find(key);
    if (v == nullptr) return rig_fail(std::string("missing required key '") + key + "'");
    if (ReadResult r = rig_transform(*v, key, std::string_view(key) == "cam1_T_cam2" ? c.cam1_T_cam2 : c.cam1_T_probe); !r.ok) return r;
  }
  if (const Json* v = find("flange_T_probe")) {
    Eigen::Isometry3f T;
    if (ReadResult r = rig_transform(*v, "flange_T_probe", T); !r.ok) return r;
    c.flange_T_probe = T;
  }
  const Json* bmin = find("probe_box_min");
  const Json* bmax = find("probe_box_max");
  if ((bmin == nullptr) != (bmax == nullptr)) return rig_fail("probe_box_min and probe_box_max must be given together");
  if (bmin != nullptr) {
    Eigen::Vector3f lo, hi;
    if (ReadResult r = rig_vector(*bmin, "probe_box_min", lo); !r.ok) return r;
    if (ReadResult r = rig_vector(*bmax, "probe_box_max", hi); !r.ok) return r;
    if (!(lo.array() <= hi.array()).all()) return rig_fail("probe_box_min must be <= probe_box_max componentwise");
    c.probe_box_min = lo;
    c.probe_box_max = hi;
  }
  if (const Json* v = find("load")) {
    RigLoad l;
    if (ReadResult r = rig_load(*v, l); !r.ok) return r;
    c.load = l;
  }
  cfg = c;
  return ReadResult::success();
}

}  // namespace detail

/// Parse a rig configuration from JSON text. `cfg` is only written on success. Never throws.
inline ReadResult read_rig_json(const std::string& text, RigConfig& cfg) {
  return detail::guarded("rig_json", [&] { return detail::read_rig_json_impl(text, cfg); });
}

/// Read and parse the rig JSON file at `path`.
inline ReadResult read_rig_json_file(const std::string& path, RigConfig& cfg) {
  return detail::read_file_with(path, cfg, [](const std::uint8_t* d, std::size_t n, RigConfig& c) {
    return read_rig_json(std::string(reinterpret_cast<const char*>(d), n), c);
  });
}

}  // namespace asee::io
