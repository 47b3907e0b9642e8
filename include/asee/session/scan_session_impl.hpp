// SPDX-License-Identifier: MIT
// ScanSession's member functions (scan_session.hpp says what each does). Included by
// scan_session.hpp where the bodies are compiled: header-only, and asee::instances
// (core/instances.hpp), whose consumers see only the class.
#pragma once

#include "asee/session/scan_session.hpp"

#if ASEE_INSTANCE_BODIES
namespace asee {

ASEE_INSTANCE_INLINE Status ScanSession::configure(const ProbeControllerSettings<double>& c, const SessionSettings& s) {
  if (!validate_session(s, c).empty()) return Status::kInvalidArgument;
  SessionSettings ss = s;
  ss.shaper.guard = c.joint_guard;
  ProbeControllerSettings<double> cc = c;
  cc.path = s.path;  // the controller bounds the twist for the path the shaper streams
  if (ctrl_.configure(cc) != Status::kOk) return Status::kInvalidArgument;
  if (shaper_.configure(cc, ss.shaper) != Status::kOk) return Status::kInvalidArgument;
  MovingAverageSettings avg = c.moving_average;
  if (average_.configure(avg) != Status::kOk) return Status::kInvalidArgument;
  settings_ = ss;
  reset();
  return Status::kOk;
}

ASEE_INSTANCE_INLINE void ScanSession::reset() {
  ctrl_.reset();
  shaper_.reset();
  average_.reset();
  history_.clear();
  control_ = ControlOutput<double>{};
  state_ = SessionState::kHome;
  fault_ = FaultCause::kNone;
  fault_motion_ = FaultMotion::kNone;
  last_control_ = last_normal_stamp_ = force_missing_since_ = nan();
  normal_sigma_ = 0;
  frame_near_dz_ = nan();
  frame_pending_ = cap_latched_ = false;
  force_rate_.clear();
  have_prev_q_ = false;
  frozen_travel_ = 0;
  stall_since_ = nan();
  touched_ = false;
  refusal_[0] = '\0';
}

ASEE_INSTANCE_INLINE Status ScanSession::tick(const SessionInput& in, SessionOutput& out) {
  out = SessionOutput{};
  const double now = in.now;
  const bool q_ok = in.q.allFinite() && std::isfinite(now);
  const bool q_fresh = q_ok && is_fresh(in.q_stamp, now + 1e-9, settings_.q_timeout + 1e-9);

  // --- the robot's state: finite, fresh, moving when the stream moves it -----------------
  if (q_ok) {
    const bool same = have_prev_q_ && (in.q.array() == prev_q_.array()).all();
    frozen_travel_ = same ? frozen_travel_ + shaper_.velocity().cwiseAbs().maxCoeff() * settings_.shaper.period : 0.0;
    prev_q_ = in.q;
    have_prev_q_ = true;
    ctrl_.kinematics().forward(in.q, T_);
    history_.push(std::isfinite(in.q_stamp) ? in.q_stamp : now, T_.linear());
  }
  if (active()) {
    if (!q_ok) {
      enter_fault(FaultCause::kInvalidRobotState);
    } else if (!q_fresh) {
      enter_fault(FaultCause::kRobotStateStale);
    } else if (frozen_travel_ > settings_.q_frozen_motion) {
      enter_fault(FaultCause::kRobotStateFrozen);
    }
  } else if (state_ == SessionState::kFault && !q_ok) {
    fault_motion_ = FaultMotion::kBrake;  // nothing to steer by
  }

  // --- perception: the newest frame's normal into the base frame at its capture time ------
  if (mailbox_.read(snapshot_)) {
    out.flags.new_frame = true;
    out.flags.frame_rejected = !take_frame(now);
  }

  // --- force: fresh, tared, judged along the normal (as the controller's cap) -------------
  const bool force_fresh = std::isfinite(in.force_z) && is_fresh(in.force_stamp, now, settings_.force_timeout);
  if (force_fresh) {
    force_missing_since_ = nan();
  } else if (!std::isfinite(force_missing_since_)) {
    force_missing_since_ = now;
  }
  Vector3 n_probe = Vector3::UnitZ();
  const bool have_normal = q_ok && normal_in_probe(n_probe);
  const double F = force_fresh ? contact_force_along_normal(in.force_z - control_.force_offset,
                                                            have_normal ? n_probe.z() : 1.0)
                               : nan();
  out.force_normal = F;
  out.flags.force_stale = !force_fresh;
  // The cap acts on the force kCapLead ahead at its rising rate: the stream needs tens of ms to
  // reverse, and skin rising into the probe must not reach the cap meanwhile.
  if (force_fresh) {
    force_rate_.push(in.force_stamp, F);
  } else {
    force_rate_.clear();
  }
  const double lead = force_fresh ? kCapLead * std::max(0.0, force_rate_.rate()) : 0.0;
  if (have_normal) out.tilt_error = std::atan2(n_probe.head<2>().norm(), n_probe.z());
  const SafetySettings& sf = ctrl_.settings().safety;
  const bool above_cap = force_fresh && F + lead > sf.force_cap;
  const double contact = ctrl_.settings().force.contact_force;
  // On the skin: kTouchTicks fresh readings in a row at or above the contact force, so that a
  // noisy reading in the air neither holds a retraction on nor counts as touching again (a
  // stale tick neither adds nor clears).
  if (force_fresh) touch_ticks_ = F >= contact ? std::min(touch_ticks_ + 1, kTouchTicks) : 0;
  const bool touching = touch_ticks_ >= kTouchTicks;
  if (touching && state_ != SessionState::kHome) touched_ = true;

  // --- requests ---------------------------------------------------------------------------
  if (in.request.stop && state_ != SessionState::kFault) enter_fault(FaultCause::kStopRequested);
  switch (state_) {
    case SessionState::kHome:
      if (in.request.start) try_start(in, q_fresh, out);
      break;
    case SessionState::kLanding:
    case SessionState::kScanning:
      if (in.request.finish) begin_leaving();
      break;
    case SessionState::kFault:
      if (in.request.reset_fault && fault_motion_done() && q_fresh && shaper_.velocity().isZero(0.0)) {
        reset_to_home();
      }
      break;
    default: break;
  }

  // --- supervisor: the checks of every moving state ---------------------------------------
  if (active()) {
    if (!force_fresh && now - force_missing_since_ > settings_.force_lost) {
      enter_fault(FaultCause::kForceLost);
    } else if (force_fresh && F > settings_.hard_cap_factor * sf.force_cap) {
      enter_fault(FaultCause::kForceHardLimit);
    } else if ((T_.translation() - start_tip_).cwiseAbs().maxCoeff() > settings_.travel_box) {
      enter_fault(FaultCause::kTravelLimit);
    }
  }
  if (in_task()) {
    out.normal_age = now - (std::isfinite(last_normal_stamp_) ? std::max(last_normal_stamp_, start_time_) : start_time_);
    if (out.normal_age > settings_.perception_lost) enter_fault(FaultCause::kPerceptionLost);
  }

  // --- the laws: once per frame, or every stale_after without one --------------------------
  if (in_task() && (frame_pending_ || !(now - last_control_ < settings_.stale_after))) {
    control_step(in, n_probe, have_normal, lead);
    out.flags.control_step = true;
  }

  // --- this tick's target -----------------------------------------------------------------
  shaper_.clear_nullspace_center();  // mid-range, but on the return (return_step)
  const double v_retract = retract_speed(above_cap);
  switch (state_) {
    case SessionState::kLanding:
    case SessionState::kScanning: {
      Vector6 b = control_.twist_body;
      if (out.normal_age > settings_.perception_hold) {
        b(0) = b(1) = 0;
        b.tail<3>().setZero();
        out.flags.perception_hold = true;
      } else if (have_normal) {
        out.flags.tilt_limited = limit_tilt(n_probe, b);
        slide_along_skin(n_probe, b);
      } else {
        b(3) = b(4) = 0;
      }
      if (!force_fresh) b(0) = b(1) = b(2) = b(5) = 0;
      // Above the cap (with its lead) the retraction holds until the laws see the force back at F~.
      if (above_cap) cap_latched_ = true;
      if (cap_latched_) {
        // Off the skin as the finish leaves it (retract): where a joint's bound blocks -z, a
        // free direction or no motion, never the push the blocked -z would leave.
        out.flags.force_cap = true;
        retract(in.q, retract_speed(true), true);
        break;
      }
      set_body_target(b);
      break;
    }
    case SessionState::kLeaving:
      if (above_cap) out.flags.force_cap = true;
      if (left_skin(touching, settings_.leave_clearance)) {
        state_ = SessionState::kReturning;
        return_step(in.q);
      } else if (retracted_too_far()) {
        enter_fault(FaultCause::kContactPersists);
        brake();
      } else {
        retract(in.q, v_retract, touching);
      }
      break;
    case SessionState::kReturning:
      if (touching) {  // touching again: off the skin first
        // The return's way home keeps meeting the skin: no progress (kStalled) after 3 times.
        if (++touches_ > 3) {
          enter_fault(FaultCause::kStalled);
          brake();
          break;
        }
        state_ = SessionState::kLeaving;
        begin_retraction();
        retract(in.q, v_retract, touching);
      } else if (return_step(in.q)) {
        reset_to_home();
        brake();
      }
      break;
    case SessionState::kFault:
      if (fault_motion_ == FaultMotion::kRetract && q_ok) {
        const double need = force_fresh ? settings_.leave_clearance : 2.0 * settings_.leave_clearance;
        if (left_skin(touching, need) || retracted_too_far()) {
          fault_motion_ = FaultMotion::kDone;
          brake();
        } else {
          retract(in.q, v_retract, false);
        }
      } else if (fault_ == FaultCause::kStalled && q_ok && above_cap) {
        // Stalled on the skin: the cap stays live (the guard still stops a push or a joint
        // toward its limit).
        out.flags.force_cap = true;
        retract(in.q, v_retract, false);
      } else {
        brake();
      }
      break;
    case SessionState::kHome: brake(); break;
  }

  // --- the 1 kHz stream ---------------------------------------------------------------------
  JointShaperOutput so;
  const Status sst = shaper_.step(in.q, so);
  // Leaving or returning without progress over stall_time: a fault that says so (the guard's
  // stop stays: the arm brakes to rest).
  if (state_ == SessionState::kLeaving || state_ == SessionState::kReturning) {
    double e = progress_measure();
    if (!(now - stall_since_ < settings_.stall_time)) {  // a new window (or the first)
      if (std::isfinite(stall_since_) && stall_state_ == state_ && stalled(e)) {
        if (state_ == SessionState::kLeaving && !touched_) {
          // Not on the skin since the start: nothing to leave, home from here (a landing the
          // guard held short of the skin near a singularity, whose retraction ran into it:
          // session sweep, Panda Cartesian run 50).
          state_ = SessionState::kReturning;
          e = progress_measure();
        } else {
          enter_fault(FaultCause::kStalled);
        }
      }
      stall_since_ = now;
      stall_ref_ = e;
      stall_tip_ = T_.translation();
      stall_state_ = state_;
    } else if (stall_state_ != state_) {
      stall_since_ = now;
      stall_ref_ = e;
      stall_tip_ = T_.translation();
      stall_state_ = state_;
    }
  } else {
    stall_since_ = nan();
  }
  out.qdot = so.qdot;
  out.tip_twist_base = so.tip_twist_base;
  out.guard = so.guard;
  out.state = state_;
  out.fault = fault_;
  out.status = summarize(out, sst);
  return out.status;
}

ASEE_INSTANCE_INLINE void ScanSession::enter_fault(FaultCause c) {
  if (state_ == SessionState::kFault) return;
  const bool moving = active();
  state_ = SessionState::kFault;
  fault_ = c;
  // Off the skin where the arm can still be steered; braking where it cannot (no usable q) or
  // was told to stop.
  const bool steerable = c != FaultCause::kInvalidRobotState && c != FaultCause::kRobotStateStale &&
                         c != FaultCause::kRobotStateFrozen && c != FaultCause::kStopRequested &&
                         c != FaultCause::kKinematics && c != FaultCause::kStalled &&
                         c != FaultCause::kContactPersists;
  fault_motion_ = moving && steerable ? FaultMotion::kRetract : FaultMotion::kBrake;
  begin_retraction();
  ctrl_.reset();
}

ASEE_INSTANCE_INLINE void ScanSession::reset_to_home() {
  state_ = SessionState::kHome;
  fault_ = FaultCause::kNone;
  fault_motion_ = FaultMotion::kNone;
  ctrl_.reset();
  control_ = ControlOutput<double>{};
}

ASEE_INSTANCE_INLINE void ScanSession::try_start(const SessionInput& in, bool q_fresh, SessionOutput& out) {
  refusal_[0] = '\0';
  if (!q_fresh) {
    std::snprintf(refusal_.data(), refusal_.size(), "start refused: the joint positions are stale or not finite");
    out.flags.start_refused = true;
    return;
  }
  const RobotModel& m = ctrl_.settings().robot;
  const double margin = ctrl_.settings().joint_guard.limit_margin;
  for (int i = 0; i < 7; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double hi = m.q_max[j] - margin, lo = m.q_min[j] + margin;
    if (in.q(i) > hi || in.q(i) < lo) {
      const bool upper = in.q(i) > hi;
      std::snprintf(refusal_.data(), refusal_.size(),
                    "start refused: joint %d at %.4f rad is inside its %s soft band (limit %.4f rad, band %.3f rad); "
                    "move it out first",
                    i + 1, in.q(i), upper ? "upper" : "lower", upper ? m.q_max[j] : m.q_min[j], margin);
      out.flags.start_refused = true;
      return;
    }
  }
  // Near a singularity the guard slows the whole command toward zero: the scan would crawl.
  Eigen::Matrix<double, 6, 7> J;
  Eigen::Isometry3d T;
  ctrl_.kinematics().jacobian(in.q, J, T);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(J * J.transpose());  // as the guard
  const double sigma = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
  const double threshold = ctrl_.settings().joint_guard.singular_threshold;
  if (!(sigma >= threshold)) {
    std::snprintf(refusal_.data(), refusal_.size(),
                  "start refused: the arm is near a singularity (sigma_min %.4f m/rad, below %.3f m/rad); "
                  "move it away first",
                  sigma, threshold);
    out.flags.start_refused = true;
    return;
  }
  ctrl_.reset();
  shaper_.reset();
  average_.reset();
  control_ = ControlOutput<double>{};
  last_normal_stamp_ = last_control_ = nan();
  normal_sigma_ = 0;
  frame_pending_ = cap_latched_ = false;
  touched_ = false;
  start_time_ = in.now;
  start_T_ = T_;
  start_q_ = in.q;
  start_tip_ = T_.translation();
  state_ = SessionState::kLanding;
}

ASEE_INSTANCE_INLINE void ScanSession::begin_leaving() {
  state_ = SessionState::kLeaving;
  touches_ = 0;
  begin_retraction();
  ctrl_.reset();
}

ASEE_INSTANCE_INLINE bool ScanSession::take_frame(double now) {
  const PerceptionResult& pr = snapshot_.result;
  const bool ok1 = pr.counts.cam1_in > 0 && std::isfinite(snapshot_.cam1_stamp);
  const bool ok2 = pr.counts.cam2_in > 0 && std::isfinite(snapshot_.cam2_stamp);
  const double t = ok1 && ok2 ? std::max(snapshot_.cam1_stamp, snapshot_.cam2_stamp)
                   : ok1      ? snapshot_.cam1_stamp
                   : ok2      ? snapshot_.cam2_stamp
                              : nan();
  Eigen::Matrix3d R;
  if (!(std::isfinite(t) && now - t <= settings_.frame_max_age && history_.lookup(t, R))) return false;
  frame_pending_ = true;
  frame_near_dz_ = double(pr.near_dz);
  if (pr.estimate.valid()) {
    const Vector3 n = R * pr.estimate.normal_probe.cast<double>();
    Vector3 mean;
    const Status s = average_.push(n, mean);
    if ((s == Status::kOk || s == Status::kDegenerate) && !(t <= last_normal_stamp_)) {
      last_normal_stamp_ = t;
      normal_sigma_ = double(pr.estimate.sigma_deg) * kRadPerDeg<double>;  // the newest normal's
    }
  }
  return true;
}

ASEE_INSTANCE_INLINE bool ScanSession::normal_in_probe(Vector3& n_probe) const {
  Vector3 mean;
  if (average_.value(mean) != Status::kOk) return false;
  const double len = mean.norm();
  if (!(len > 1e-9)) return false;
  n_probe = T_.linear().transpose() * (mean / len);
  return n_probe.allFinite();
}

ASEE_INSTANCE_INLINE void ScanSession::control_step(const SessionInput& in, const Vector3& n_probe, bool have_normal,
                                                    double lead) {
  ControlInput<double> ci;
  ci.normal_smoothed = true;
  ci.normal_valid = have_normal;
  ci.normal_probe = n_probe;
  ci.normal_time = last_normal_stamp_;
  ci.normal_sigma = normal_sigma_;
  ci.force_z = in.force_z;
  ci.force_time = in.force_stamp;
  ci.near_dz = frame_pending_ ? frame_near_dz_ : nan();
  ci.joystick = in.joystick;
  ci.now = in.now;
  ci.dt = std::isfinite(last_control_) && in.now > last_control_ ? in.now - last_control_ : 1.0 / 30.0;
  ci.q = in.q;
  control_status_ = ctrl_.update(ci, control_);
  last_control_ = in.now;
  // Latched, the cap's retraction holds until the laws see the force (with its lead) back at the
  // reference F~ of eq. (4): released at the cap, the stream turned back toward the skin each
  // frame and the force climbed a newton a frame over a body rising into the probe (session
  // sweep, Panda Cartesian run 48: 10.9 N).
  if (std::isfinite(control_.force_normal)) {
    const double F_lead = control_.force_normal + lead;
    cap_latched_ = F_lead > (cap_latched_ ? ctrl_.settings().force.force_ref : ctrl_.settings().safety.force_cap);
  }
  frame_pending_ = false;
  if (control_status_ == Status::kDegenerate) {
    enter_fault(FaultCause::kKinematics);
  } else if (state_ == SessionState::kLanding && control_.stage == ContactStage::kScanning) {
    state_ = SessionState::kScanning;
  }
}

ASEE_INSTANCE_INLINE void ScanSession::slide_along_skin(const Vector3& n_probe, Vector6& b) {
  const Vector3 slide(b(0), b(1), 0.0);
  const double into = slide.dot(n_probe);
  if (into > 0.0) b.head<3>() -= into * n_probe;
}

ASEE_INSTANCE_INLINE bool ScanSession::limit_tilt(const Vector3& n_probe, Vector6& b) const {
  const Eigen::Vector2d a(-n_probe.y(), n_probe.x());  // z x n: the axis that turns z onto n
  const Eigen::Vector2d w(b(3), b(4));
  const double s = a.norm();
  Eigen::Vector2d limited = Eigen::Vector2d::Zero();
  if (s > 1e-12) {
    const Eigen::Vector2d u = a / s;
    const double e = std::atan2(s, n_probe.z());
    const double c = std::clamp(w.dot(u), 0.0, ctrl_.settings().orientation.kp * e);
    limited = c * u;
  }
  b(3) = limited.x();
  b(4) = limited.y();
  return (limited - w).norm() > 1e-9;
}

ASEE_INSTANCE_INLINE double ScanSession::retract_speed(bool above_cap) const {
  const SafetySettings& sf = ctrl_.settings().safety;
  const double v = above_cap ? settings_.cap_retract_speed : std::max(sf.retract_speed, settings_.retract_floor);
  return std::min(v, sf.max_linear_speed);
}

ASEE_INSTANCE_INLINE bool ScanSession::left_skin(bool touching, double need) {
  if (touching) {
    anchor_ = T_.translation();
    return false;
  }
  // Only distance counts: a tip behind its start pose is not off the skin once the scan has
  // slid it along a tilted skin (session sweep, Panda run 94: the return began at 0.66 N and
  // dragged the tip 5.4 mm along the skin).
  return (T_.translation() - anchor_).norm() >= need;
}

ASEE_INSTANCE_INLINE void ScanSession::retract(const Vector7& q, double v, bool touching) {
  Vector3 n = Vector3::UnitZ();
  if (!normal_in_probe(n) || !(n.z() > 0.5)) n = Vector3::UnitZ();  // within 60 deg of the axis
  const Vector3 d0 = -n;
  Eigen::Matrix<double, 6, 7> J;
  Eigen::Isometry3d T;
  ctrl_.kinematics().jacobian(q, J, T);
  const bool nullspace = settings_.path == CommandPath::kJointVelocity;
  const RobotModel& m = ctrl_.settings().robot;
  const JointGuardSettings& g = ctrl_.settings().joint_guard;
  Vector7 lo, hi;
  joint_velocity_bounds(m, g, q, lo, hi);
  // The robot's own undamped inverse J^+ = J^T (J J^T)^-1 (eq. (5)): each joint's share of a twist.
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(J * J.transpose());
  const bool invertible = ldlt.info() == Eigen::Success;
  const double w_max = ctrl_.settings().safety.max_angular_speed;
  // The speed kept along d0 (share of v) for the base-frame twist V, as the path's guard bounds it.
  const auto kept_by = [&](const Vector6& V, const Vector3& d_probe) {
    Vector7 qd;
    Vector6 V_out;
    JointGuardReport rep;
    const Status st = guard_tip_twist(m, g, J, q, V, nullspace, qd, V_out, rep);
    if (st == Status::kNonFiniteInput) return 0.0;
    return rep.scale * d_probe.dot(d0) * (V.head<3>().norm() / v);
  };
  // The turn bounded: |w| <= max_angular_speed (the whole twist scaled, a freed joint's share
  // stays 0), and no corner of the probe face into the body.
  const auto bound_turn = [&](Vector6& V) {
    const double wn = V.tail<3>().norm();
    if (!std::isfinite(wn)) return false;
    if (wn > w_max) V *= w_max / wn;
    // No corner of the probe face may move into the body: in the probe frame a corner r of
    // the face moves along the axis by v_z + (w x r)_z = v_z + w_x r_y - w_y r_x, so the turn
    // is cut to |w_x| h_y + |w_y| h_x <= -v_z (the lift keeps every corner off the skin).
    const Vector3 vp = T_.linear().transpose() * V.head<3>(), wp = T_.linear().transpose() * V.tail<3>();
    const double edge = std::fabs(wp.x()) * settings_.face_half_y + std::fabs(wp.y()) * settings_.face_half_x;
    if (edge > 0.0 && vp.z() + edge > 0.0) {
      const double keep = std::max(0.0, -vp.z()) / edge;
      V.tail<3>() *= keep;
    }
    return true;
  };
  // The linear part v R d plus the rotation about the tip that frees the blocked joints
  // (turn_to_free), bounded.
  const auto with_turn = [&](const Vector3& d_probe, Vector6& V) {
    V << v * (T_.linear() * d_probe), Vector3::Zero();
    return invertible && turn_to_free(J, ldlt, lo, hi, V) && bound_turn(V);
  };
  // Near a singularity, where the lift alone lowers sigma_min (the guard slows it toward
  // zero), the least turn about the tip that makes sigma_min rise instead: its rate is
  // grad(sigma_min) . J^+ [v; w] (detail::sigma_gradient), linear in w (Panda Cartesian run
  // 58: a landing near the wrist singularity crept off the skin at 0.04 % of its speed).
  const auto with_escape = [&](const Vector3& d_probe, Vector6& V) {
    V << v * (T_.linear() * d_probe), Vector3::Zero();
    if (!invertible) return false;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(J * J.transpose());
    if (es.info() != Eigen::Success || !(es.eigenvalues()(0) < g.singular_threshold * g.singular_threshold))
      return false;
    const Vector6 c = ldlt.solve(J * detail::sigma_gradient(J, es));  // (J^+)^T grad
    const double rate = c.dot(V), cw = c.tail<3>().squaredNorm();
    if (!(rate < 0.0) || !(cw > 0.0)) return false;
    V.tail<3>() = (-1.1 * rate / cw) * c.tail<3>();  // rises at a tenth of the fall it replaces
    return bound_turn(V);
  };
  Vector6 best;
  best << v * (T_.linear() * d0), Vector3::Zero();
  double kept = kept_by(best, d0);
  const auto consider = [&](const Vector6& V, const Vector3& d) {  // keep V when it keeps more
    const double k = kept_by(V, d);
    if (k > kept + 1e-6) {
      kept = k;
      best = V;
    }
  };
  Vector6 V;
  if (kept < 0.5 && with_turn(d0, V)) consider(V, d0);
  if (kept < 0.5 && with_escape(d0, V)) consider(V, d0);
  // The least tilt that keeps half the speed: the tip slides along the skin by tan(tilt) of
  // what it rises while still in contact.
  if (kept < 0.5) {
    const Vector3 e1 = d0.unitOrthogonal(), e2 = d0.cross(e1);
    constexpr double kTilt = 0.2618;  // 15 deg
    const double c = std::cos(kTilt), s = std::sin(kTilt);
    const Vector3 tilted[4] = {c * d0 + s * e1, c * d0 - s * e1, c * d0 + s * e2, c * d0 - s * e2};
    for (const Vector3& d : tilted) {
      V << v * (T_.linear() * d), Vector3::Zero();
      consider(V, d);
      if (with_turn(d, V)) consider(V, d);
    }
  }
  // After the finish, nothing free on the skin (`touching`): stand still (kStalled follows)
  // rather than let the joint path's null-space terms (centering, the way out of a
  // singularity) move the arm while the probe is on the skin; their tip motion is zero only
  // to first order (FR3 joint run 8: 1.5 mm along the skin at 3 N). A fault's retraction
  // keeps them: off the skin is its goal (FR3 joint outage run 8 got off only through them).
  if (kept < 0.05 && touching) {
    brake();
    return;
  }
  shaper_.set_target_tip_twist(best);
}

ASEE_INSTANCE_INLINE bool ScanSession::turn_to_free(const Eigen::Matrix<double, 6, 7>& J,
                                                  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>>& ldlt,
                                                  const Vector7& lo, const Vector7& hi, Vector6& V) {
  const Vector3 w0 = V.tail<3>();
  Eigen::Matrix3d Rw = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  bool taken[7] = {false, false, false, false, false, false, false};
  int k = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const Vector7 share = J.transpose() * ldlt.solve(V);
    for (int i = 0; i < 7 && k < 3; ++i) {
      if (taken[i] || !(share(i) > hi(i) + 1e-12 || share(i) < lo(i) - 1e-12)) continue;
      taken[i] = true;
      // Row i of J^+ = J^T (J J^T)^-1: (J J^T)^-1 J e_i, symmetric.
      const Vector6 row = ldlt.solve(J.col(i));
      Rw.row(k) = row.tail<3>().transpose();
      const double bound = share(i) > hi(i) ? hi(i) : lo(i), out = share(i) > hi(i) ? 1.0 : -1.0;
      const double target = out * bound > 0 ? 0.5 * bound : -out * std::min(1e-3, 0.5 * std::fabs(out > 0 ? lo(i) : hi(i)));
      b(k) = row.head<3>().dot(V.head<3>()) + row.tail<3>().dot(w0) - target;
      ++k;
    }
    if (k == 0) return false;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rw, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (!(sv(0) > 0)) return false;
    // Least-norm change dw with Rw dw = -b, blocked rows only (the rest of Rw is zero).
    Eigen::Vector3d dw = Eigen::Vector3d::Zero();
    const Eigen::Vector3d ub = svd.matrixU().transpose() * (-b);
    for (int c = 0; c < 3; ++c)
      if (sv(c) > 1e-6 * sv(0)) dw += (ub(c) / sv(c)) * svd.matrixV().col(c);
    if ((Rw * dw + b).norm() > 1e-9 * std::max(1.0, b.norm())) return false;  // not freed
    V.tail<3>() = w0 + dw;
  }
  return V.allFinite();
}

ASEE_INSTANCE_INLINE void ScanSession::set_body_target(const Vector6& b) {
  Vector6 V;
  V.head<3>() = T_.linear() * b.head<3>();
  V.tail<3>() = T_.linear() * b.tail<3>();
  shaper_.set_target_tip_twist(V);
}

ASEE_INSTANCE_INLINE bool ScanSession::return_step(const Vector7& q) {
  const SessionSettings& s = settings_;
  const Vector3 ep = start_T_.translation() - T_.translation();
  const Eigen::AngleAxisd aa(start_T_.linear() * T_.linear().transpose());
  const Vector3 er = aa.angle() * aa.axis();
  if (ep.norm() <= s.home_tolerance_pos && aa.angle() <= s.home_tolerance_rot) return true;
  Vector6 V;
  Eigen::Vector3d v = s.return_gain * ep, w = s.return_gain * er;
  saturate_norm(v, s.return_max_speed);
  saturate_norm(w, s.return_max_rot);
  V << v, w;
  // A joint whose bound blocks the way home (at or braking toward its soft limit; on the
  // Cartesian path the robot's own inverse gives it a share): the tip's path stays, the turn
  // about it changes least to free the joint (FR3 Cartesian run 39: joint 7 in its band after
  // the twist, the return stopped 3 mm off the skin). Off the skin, a rotation about the tip
  // leaves the tip where the return puts it. Not on the joint path: there the guard holds a
  // joint at its bound while the other six carry the whole twist, and the turn traded the
  // return's rotation for the held joint's (session sweep, joint path: Panda run 74, iiwa 14
  // runs 24, 46, 81 stalled with it and went home without it).
  // On the joint path the self-motion goes toward the start's joints rather than mid-range:
  // where the return arrives the arm was before, clear of its limits (session sweep, FR3
  // joint run 26: joints 1 and 4 at their soft limits, home only with it).
  if (settings_.path == CommandPath::kJointVelocity) shaper_.set_nullspace_center(start_q_);
  if (settings_.path == CommandPath::kCartesianVelocity) {
    Eigen::Matrix<double, 6, 7> J;
    Eigen::Isometry3d T;
    ctrl_.kinematics().jacobian(q, J, T);
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(J * J.transpose());
    Vector7 lo, hi;
    joint_velocity_bounds(ctrl_.settings().robot, ctrl_.settings().joint_guard, q, lo, hi);
    Vector6 Vf = V;
    if (ldlt.info() == Eigen::Success && turn_to_free(J, ldlt, lo, hi, Vf)) {
      // The turn keeps to the return's own bound (return_max_rot, which keeps the wrist's
      // joints within their accelerations near a singularity): the whole twist is scaled, so
      // each freed joint's share only shrinks and stays inside its bound.
      const double wn = Vf.tail<3>().norm(), w_max = std::min(s.return_max_rot, ctrl_.settings().safety.max_angular_speed);
      if (wn > w_max) Vf *= w_max / wn;
      V = Vf;
    }
  }
  shaper_.set_target_tip_twist(V);
  return false;
}

ASEE_INSTANCE_INLINE double ScanSession::progress_measure() const {
  if (state_ == SessionState::kLeaving) return 0.0;
  const Eigen::AngleAxisd aa(start_T_.linear() * T_.linear().transpose());
  return (start_T_.translation() - T_.translation()).norm() + 0.1 * aa.angle();
}

ASEE_INSTANCE_INLINE bool ScanSession::stalled(double e) const {
  if (state_ == SessionState::kLeaving)
    return (T_.translation() - stall_tip_).norm() < 0.05 * settings_.retract_floor * settings_.stall_time;
  return e > 0.98 * stall_ref_;
}

ASEE_INSTANCE_INLINE Status ScanSession::summarize(const SessionOutput& out, Status shaper_status) const {
  if (state_ == SessionState::kFault) return Status::kFault;
  if (shaper_status == Status::kNonFiniteInput) return Status::kNonFiniteInput;
  if (out.flags.force_cap) return Status::kForceCapExceeded;
  if (out.flags.force_stale && active()) return Status::kForceStale;
  if (shaper_status == Status::kJointLimit || out.flags.start_refused) return Status::kJointLimit;
  if (out.flags.perception_hold) return Status::kWatchdogTimeout;
  if (shaper_status == Status::kNearSingular) return Status::kNearSingular;
  if (in_task()) return control_status_;
  return Status::kOk;
}

}  // namespace asee
#endif  // ASEE_INSTANCE_BODIES
