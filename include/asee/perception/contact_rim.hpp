// SPDX-License-Identifier: MIT
// Beyond the paper: a contact signal from the depth around the probe face. The paper lands and
// holds the probe by force alone (eqs. 3-4), and the force along the axis stays up while one end
// of the face has already left the skin: a probe rolling onto one edge still presses with that
// edge. This stage looks at a ring of sectors in a band just outside the face's rectangle, in the
// probe frame (z = 0 at the tip face, z into the body), and calls a sector in contact when the
// median depth of its skin points lies within gap_threshold of the face plane. It reports the
// share of the judged sectors in contact, each sector's gap, and the largest gap with its side,
// so lift-off along one edge, or an air gap all round, shows before the force goes to zero.
// Input: the pipeline's filtered cloud in cam1 and cam1_T_probe (as the estimator takes them).
// The band must lie outside the probe exclusion box (stage e removes it): the default box has a
// 5 mm margin round the face, so the band starts 6 mm out.
#pragma once

#include "asee/core/constants.hpp"
#include "asee/core/setting.hpp"
#include "asee/core/status.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace asee {

/// The most sectors a ring may have: the outputs are fixed-size arrays of this length.
inline constexpr int kMaxContactSectors = 16;

/// What ContactRim::apply measured. Arrays beyond `sectors` are zero; nothing is NaN.
struct ContactRimResult {
  Status status = Status::kNotInitialized;  ///< kOk, or why share and gaps must not be used
  int sectors = 0;     ///< sectors in the ring [sectors]
  int judged = 0;      ///< sectors with at least min_points points [sectors]
  int in_contact = 0;  ///< judged sectors whose gap is within gap_threshold [sectors]
  float share = 0.0f;  ///< in_contact / judged [1], 0 when not kOk
  /// Per sector (sector i is centred on the angle i * 2 pi / sectors about probe z, from +x
  /// towards +y): the points in it [points], its gap, the median z of those points [m] (> 0:
  /// air between skin and face plane; < 0: skin pressed above it; 0 when count < min_points),
  /// and whether it is judged in contact.
  std::array<std::uint32_t, kMaxContactSectors> count{};
  std::array<float, kMaxContactSectors> gap{};
  std::array<bool, kMaxContactSectors> contact{};
  float max_gap = 0.0f;        ///< the largest judged gap [m] (0 when none is judged)
  int max_gap_sector = -1;     ///< its sector (-1 when none is judged)
  float max_gap_angle = 0.0f;  ///< its sector's centre angle about probe z, in (-pi, pi] [rad]
  std::size_t points_in = 0;   ///< points offered [points]
  std::size_t points_in_band = 0;  ///< finite points that fell in the band [points]
};

class ContactRim {
 public:
  struct Settings {
    /// Half extents of the probe face in the probe frame's x (array) and y [m]: the simulated
    /// C1-6-like head (sim::ProbeBody), 6 x 2 cm.
    Eigen::Vector2f face_half_extent = Eigen::Vector2f(0.030f, 0.010f);
    float band_inner = 0.006f;  ///< band start, outward from the face's edge [m] (the exclusion box's 5 mm + 1)
    float band_outer = 0.015f;  ///< band end, outward from the face's edge [m]
    /// A sector whose median z is at most this is in contact [m]: half of the 3 mm of a probe
    /// just off the skin. The face plane the pipeline believes in is off by up to ~1.2 mm at the
    /// rim (the simulated rig's 0.5 mm probe length, 0.5 mm and 0.3 deg of cam1_T_probe); the
    /// D405's 0.34 mm depth RMS at 18 cm is mostly averaged away by the sector's median.
    float gap_threshold = 0.0015f;
    int sectors = 8;               ///< sectors in the ring [sectors]
    std::size_t min_points = 3;    ///< a sector with fewer points is not judged [points]
    int min_judged = 4;            ///< fewer judged sectors give kTooFewPoints [sectors]
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    auto& s = self.settings;
    f(SettingInfo{"contact/face_half_extent", "contact-face", "m",
                  "contact rim: half extents of the probe face in probe x and y (a C1-6-like 6 x 2 cm head)",
                  Range::above(0, 0.5)},
      s.face_half_extent);
    f(SettingInfo{"contact/band_inner", "contact-band-inner", "m",
                  "contact rim: band start outward from the face's edge (outside the probe exclusion box)",
                  Range::closed(0, 0.1)},
      s.band_inner);
    f(SettingInfo{"contact/band_outer", "contact-band-outer", "m", "contact rim: band end outward from the face's edge",
                  Range::above(0, 0.1)},
      s.band_outer);
    f(SettingInfo{"contact/gap_threshold", "contact-gap", "m",
                  "contact rim: a sector whose median depth beyond the face plane is at most this is in contact",
                  Range::above(0, 0.02)},
      s.gap_threshold);
    f(SettingInfo{"contact/sectors", "contact-sectors", "sectors", "contact rim: sectors in the ring round the face",
                  Range::closed(4, kMaxContactSectors)},
      s.sectors);
    f(SettingInfo{"contact/min_points", "contact-min-points", "points",
                  "contact rim: a sector with fewer points is not judged", Range::closed(1, kMaxSettingCount)},
      s.min_points);
    f(SettingInfo{"contact/min_judged", "contact-min-judged", "sectors",
                  "contact rim: fewer judged sectors give kTooFewPoints", Range::closed(1, kMaxContactSectors)},
      s.min_judged);
  }
  /// The rules between its settings: "" when they hold.
  std::string check_settings() const {
    if (!(settings.band_inner < settings.band_outer)) return "contact/band_inner must be below contact/band_outer";
    if (settings.min_judged > settings.sectors) return "contact/min_judged must not exceed contact/sectors";
    return {};
  }

  /// Measures the ring on cloud_cam1 [m]; cam1_T_probe maps points from the probe (tip) frame
  /// into cam1 (the rig's). Non-finite points are skipped. kInvalidArgument for settings outside
  /// their ranges or a non-finite transform, kEmptyInput when no point is finite, kTooFewPoints
  /// when fewer than min_judged sectors hold min_points each. Reuses its buffers: nothing is
  /// allocated once the band has held its largest count.
  const ContactRimResult& apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe) {
    ContactRimResult& r = result_;
    r = ContactRimResult{};
    r.points_in = cloud_cam1.size();
    if (!valid_settings() || !cam1_T_probe.matrix().allFinite()) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const int n = settings.sectors;
    r.sectors = n;
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    const Eigen::Array2f in = settings.face_half_extent.array() + settings.band_inner;
    const Eigen::Array2f out = settings.face_half_extent.array() + settings.band_outer;
    const float width = 2.0f * kPi<float> / static_cast<float>(n);
    // Pass 1: each band point's sector and z, counted per sector.
    band_.clear();
    std::size_t finite = 0;
    for (const Eigen::Vector3f& p : cloud_cam1) {
      if (!p.allFinite()) continue;
      ++finite;
      const Eigen::Vector3f q = probe_T_cam1 * p;
      const Eigen::Array2f a = q.head<2>().array().abs();
      if ((a > out).any() || (a <= in).all()) continue;  // outside the band's outer or inside its inner rectangle
      int s = static_cast<int>(std::floor(std::atan2(q.y(), q.x()) / width + 0.5f));
      s = ((s % n) + n) % n;
      band_.push_back({s, q.z()});
      ++r.count[static_cast<std::size_t>(s)];
    }
    r.points_in_band = band_.size();
    if (finite == 0) {
      r.status = Status::kEmptyInput;
      return r;
    }
    // Pass 2: counting sort into per-sector runs, then each run's median.
    std::array<std::size_t, kMaxContactSectors + 1> start{};
    for (int s = 0; s < n; ++s) start[s + 1] = start[s] + r.count[s];
    std::array<std::size_t, kMaxContactSectors> fill{};
    z_.resize(band_.size());
    for (const BandPoint& b : band_) z_[start[b.sector] + fill[b.sector]++] = b.z;
    for (int s = 0; s < n; ++s) {
      if (r.count[s] < settings.min_points) continue;
      const auto first = z_.begin() + static_cast<std::ptrdiff_t>(start[s]);
      const auto mid = first + static_cast<std::ptrdiff_t>((r.count[s] - 1) / 2);
      std::nth_element(first, mid, first + static_cast<std::ptrdiff_t>(r.count[s]));
      r.gap[s] = *mid;
      r.contact[s] = *mid <= settings.gap_threshold;
      ++r.judged;
      r.in_contact += r.contact[s] ? 1 : 0;
      if (r.max_gap_sector < 0 || *mid > r.max_gap) {
        r.max_gap = *mid;
        r.max_gap_sector = s;
      }
    }
    if (r.judged < settings.min_judged) {
      const std::array<std::uint32_t, kMaxContactSectors> count = r.count;
      r = ContactRimResult{};
      r.sectors = n;
      r.count = count;  // what was seen, to say why
      r.points_in = cloud_cam1.size();
      r.points_in_band = band_.size();
      r.status = Status::kTooFewPoints;
      return r;
    }
    r.share = static_cast<float>(r.in_contact) / static_cast<float>(r.judged);
    r.max_gap_angle = sector_angle(r.max_gap_sector);
    r.status = Status::kOk;
    return r;
  }

  /// Centre angle of sector i about probe z, from +x towards +y, in (-pi, pi] [rad].
  float sector_angle(int i) const {
    const int n = std::clamp(settings.sectors, 1, kMaxContactSectors);
    float a = 2.0f * kPi<float> * static_cast<float>(i) / static_cast<float>(n);
    if (a > kPi<float>) a -= 2.0f * kPi<float>;
    return a;
  }

  const ContactRimResult& last() const { return result_; }

 private:
  struct BandPoint {
    int sector;
    float z;
  };

  bool valid_settings() const {
    return first_out_of_range([this](auto&& f) { visit_settings(*this, f); }).empty() && check_settings().empty();
  }

  ContactRimResult result_;
  std::vector<BandPoint> band_;
  std::vector<float> z_;
};

}  // namespace asee
