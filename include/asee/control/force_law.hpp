// SPDX-License-Identifier: MIT
// Two-stage contact force law of A-SEE 2.0 (paper eqs. (3)-(4)): velocity of the probe along
// its own z axis, landing on the skin, then holding a reference contact force.
#pragma once

#include <cmath>
#include <cstdint>

#include "asee/core/status.hpp"

namespace asee {

/// Stage of the two-stage law, eq. (4).
enum class ContactStage : std::uint8_t {
  kLanding = 0,  ///< min(d_z) >= d~: the skin is beyond the probe tip; approach on distance
  kScanning,     ///< min(d_z) <  d~: in contact; regulate the force
};

/// Settings of ForceLaw.
/// z direction: probe z, along the probe axis INTO the body. v_z > 0 moves the probe toward
/// the body. F_z > 0 is the contact force pressing the probe into the body.
struct ForceLawSettings {
  /// d~ [m]: stage threshold, camera lens to probe tip. Paper eq. (4): 150 mm.
  double d_threshold = 0.150;
  /// F~ [N]: reference contact force. Paper Sec. III-C: 3.5 N.
  double force_ref = 3.5;
  /// K_p1 [1/s]: landing gain (distance error [m] -> [m/s]). Library choice.
  double kp_landing = 0.5;
  /// K_p2 [m/(N s)]: scanning gain (force error [N] -> [m/s]). Library choice, stable for
  /// skin stiffness up to 5 N/mm at a 30 Hz control rate.
  double kp_scanning = 0.0015;
  /// w [-] in (0, 1): smoothing weight of eq. (3). Library choice.
  double smoothing = 0.5;
  /// Hysteresis of the stage switch [m]: scanning returns to landing only when
  /// min(d_z) >= d~ + hysteresis. Library choice (the paper switches at d~ both ways).
  double stage_hysteresis = 0.005;
  /// Contact force that also ends landing [N] (Sec. II-E: the probe is lowered "until it
  /// reaches the reference contact force"), so a min(d_z) that stays >= d~ while touching (a
  /// calibration error) cannot keep pushing on distance. Library choice.
  double contact_force = 1.0;
  /// Saturation of |v| before smoothing [m/s]. Library choice.
  double max_speed = 0.05;
};

/// Two-stage law, eqs. (3)-(4), with this library's sign convention (v > 0 toward the body):
///   landing  (min d_z >= d~):  v = K_p1 (min d_z - d~) + K_p2 F~
///   scanning (min d_z <  d~):  v = K_p2 (F~ - F_z)
///   v_fz(t) = w v + (1 - w) v_fz(t-1)                                  (eq. (3))
/// The paper writes K_p1 (d~ - min d_z) for its own z sign; here the sign makes the probe
/// approach. The constant K_p2 F~ in landing is this library's addition: without it the
/// landing speed would vanish at d~ (the paper's P term approaches d~ only asymptotically and
/// never switches), and with it v is continuous at the switch, where F_z = 0 (first touch).
/// Landing also ends when F_z >= contact_force; scanning returns to landing only when
/// near_dz >= d~ + stage_hysteresis and F_z < contact_force.
/// |v| is saturated at max_speed. A non-finite near_dz keeps the current stage (in scanning
/// the force alone drives the law; in landing there is no valid distance: v = 0).
template <class Scalar>
class ForceLaw {
 public:
  explicit ForceLaw(ForceLawSettings s = {}) : settings_(s) {}

  /// Back to landing with a zero smoothing state.
  void reset() {
    stage_ = ContactStage::kLanding;
    v_prev_ = 0;
  }

  /// Overrides the smoothing state v_fz(t-1) [m/s], e.g. with what safety actually commanded,
  /// so the next output continues from it. Non-finite values set it to 0.
  void set_previous(Scalar v) {
    using std::isfinite;
    v_prev_ = isfinite(v) ? v : Scalar(0);
  }

  /// One control step. near_dz [m] (may be NaN: no distance), force_z [N] (F_z, > 0 pressing).
  /// Writes v_fz [m/s] along probe z. On invalid input: v_fz = 0, smoothing state 0, and
  /// kNonFiniteInput (force NaN while scanning, or near_dz NaN while landing) or
  /// kInvalidArgument (settings out of domain).
  Status update(Scalar near_dz, Scalar force_z, Scalar& v_fz) {
    using std::isfinite;
    v_fz = 0;
    const Scalar d = Scalar(settings_.d_threshold), fref = Scalar(settings_.force_ref);
    const Scalar k1 = Scalar(settings_.kp_landing), k2 = Scalar(settings_.kp_scanning);
    const Scalar w = Scalar(settings_.smoothing), vmax = Scalar(settings_.max_speed);
    const Scalar hyst = Scalar(settings_.stage_hysteresis);
    if (!(isfinite(d) && isfinite(fref) && isfinite(k1) && isfinite(k2) && isfinite(vmax) && isfinite(hyst)) ||
        !(w > 0 && w < 1) || k1 < 0 || k2 < 0 || vmax < 0 || hyst < 0) {
      v_prev_ = 0;
      return Status::kInvalidArgument;
    }
    const Scalar fc = Scalar(settings_.contact_force);
    const bool touching = isfinite(force_z) && isfinite(fc) && force_z >= fc;
    if (stage_ == ContactStage::kLanding) {  // eq. (4) stage test (+ contact force)
      if ((isfinite(near_dz) && near_dz < d) || touching) stage_ = ContactStage::kScanning;
    } else if (isfinite(near_dz) && near_dz >= d + hyst && !touching) {  // back, with hysteresis
      stage_ = ContactStage::kLanding;
    }
    Scalar v = 0;
    if (stage_ == ContactStage::kLanding) {
      if (!isfinite(near_dz)) {
        v_prev_ = 0;
        return Status::kNonFiniteInput;
      }
      v = k1 * (near_dz - d) + k2 * fref;  // eq. (4), landing
    } else {
      if (!isfinite(force_z)) {
        v_prev_ = 0;
        return Status::kNonFiniteInput;
      }
      v = k2 * (fref - force_z);  // eq. (4), scanning
    }
    if (v > vmax) v = vmax;
    if (v < -vmax) v = -vmax;
    v_prev_ = w * v + (Scalar(1) - w) * v_prev_;  // eq. (3)
    v_fz = v_prev_;
    return Status::kOk;
  }

  ContactStage stage() const { return stage_; }
  const ForceLawSettings& settings() const { return settings_; }
  ForceLawSettings& settings() { return settings_; }

 private:
  ForceLawSettings settings_;
  ContactStage stage_ = ContactStage::kLanding;
  Scalar v_prev_ = 0;
};

}  // namespace asee
