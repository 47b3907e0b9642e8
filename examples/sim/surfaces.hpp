// SPDX-License-Identifier: MIT
// Analytic surfaces for the simulated A-SEE 2.0 rig: each gives the first ray hit and the exact
// outward normal there, in the world frame [m]. Example-side code, not part of the library.
#pragma once

#include "sim/skin.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace asee::sim {

struct Hit {
  double t = std::numeric_limits<double>::infinity();  ///< ray parameter [m] (unit direction)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< outward unit normal, world frame
  int surface = -1;                                    ///< index in the Scene, -1 = miss
};

class Surface {
 public:
  virtual ~Surface() = default;
  /// First hit with t > t_min along origin + t * dir (dir unit); false on a miss.
  virtual bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, Hit& hit) const = 0;
};

/// Infinite plane through `point` with outward `normal`, optionally bounded to a disc.
class Plane final : public Surface {
 public:
  Plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double radius = 0.0)
      : p_(point), n_(normal.normalized()), radius_(radius) {}
  void set(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
    p_ = point;
    n_ = normal.normalized();
  }
  const Eigen::Vector3d& normal() const { return n_; }
  const Eigen::Vector3d& point() const { return p_; }
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, Hit& hit) const override {
    const double den = n_.dot(d);
    if (std::fabs(den) < 1e-12) return false;
    const double t = n_.dot(p_ - o) / den;
    if (!(t > t_min) || t >= hit.t) return false;
    if (radius_ > 0.0 && (o + t * d - p_).squaredNorm() > radius_ * radius_) return false;
    hit.t = t;
    hit.normal = n_;
    return true;
  }

 private:
  Eigen::Vector3d p_, n_;
  double radius_;
};

/// Axis-aligned ellipsoid (centre c, semi-axes r) under a rigid pose; superquadric-free torso model.
class Ellipsoid final : public Surface {
 public:
  Ellipsoid(const Eigen::Isometry3d& world_T_body, const Eigen::Vector3d& semi_axes)
      : T_(world_T_body), Tinv_(world_T_body.inverse()), r_(semi_axes) {}
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, Hit& hit) const override {
    const Eigen::Vector3d ob = (Tinv_ * o).cwiseQuotient(r_), db = (Tinv_.linear() * d).cwiseQuotient(r_);
    const double a = db.squaredNorm(), b = 2.0 * ob.dot(db), c = ob.squaredNorm() - 1.0;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    double t = (-b - sq) / (2.0 * a);
    if (!(t > t_min)) t = (-b + sq) / (2.0 * a);
    if (!(t > t_min) || t >= hit.t) return false;
    const Eigen::Vector3d pb = Tinv_ * (o + t * d);
    hit.t = t;
    hit.normal = (T_.linear() * pb.cwiseQuotient(r_.cwiseProduct(r_))).normalized();
    return true;
  }
  /// Outward normal at the surface point nearest to the ray from the centre through p [world].
  Eigen::Vector3d normal_at(const Eigen::Vector3d& p_world) const {
    const Eigen::Vector3d pb = Tinv_ * p_world;
    return (T_.linear() * pb.cwiseQuotient(r_.cwiseProduct(r_))).normalized();
  }
  const Eigen::Isometry3d& pose() const { return T_; }
  const Eigen::Vector3d& semi_axes() const { return r_; }

 private:
  Eigen::Isometry3d T_, Tinv_;
  Eigen::Vector3d r_;
};

/// Elliptic cylinder along body x (semi-axes ry, rz across it), length `length`, e.g. a forearm.
class EllipticCylinder final : public Surface {
 public:
  EllipticCylinder(const Eigen::Isometry3d& world_T_body, double ry, double rz, double length)
      : T_(world_T_body), Tinv_(world_T_body.inverse()), ry_(ry), rz_(rz), half_len_(0.5 * length) {}
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, Hit& hit) const override {
    const Eigen::Vector3d ob = Tinv_ * o, db = Tinv_.linear() * d;
    const double oy = ob.y() / ry_, oz = ob.z() / rz_, dy = db.y() / ry_, dz = db.z() / rz_;
    const double a = dy * dy + dz * dz, b = 2.0 * (oy * dy + oz * dz), c = oy * oy + oz * oz - 1.0;
    if (a < 1e-15) return false;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    for (double t : {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)}) {
      if (!(t > t_min) || t >= hit.t) continue;
      const Eigen::Vector3d pb = ob + t * db;
      if (std::fabs(pb.x()) > half_len_) continue;
      hit.t = t;
      hit.normal = (T_.linear() * Eigen::Vector3d(0.0, pb.y() / (ry_ * ry_), pb.z() / (rz_ * rz_))).normalized();
      return true;
    }
    return false;
  }
  /// Outward normal at the surface point above body-frame x-y location of p (top half).
  Eigen::Vector3d normal_at(const Eigen::Vector3d& p_world) const {
    const Eigen::Vector3d pb = Tinv_ * p_world;
    return (T_.linear() * Eigen::Vector3d(0.0, pb.y() / (ry_ * ry_), pb.z() / (rz_ * rz_))).normalized();
  }
  const Eigen::Isometry3d& pose() const { return T_; }
  double ry() const { return ry_; }
  double rz() const { return rz_; }

 private:
  Eigen::Isometry3d T_, Tinv_;
  double ry_, rz_, half_len_;
};

/// A sphere; the simplest curved test surface.
class Sphere final : public Surface {
 public:
  Sphere(const Eigen::Vector3d& centre, double radius) : c_(centre), r_(radius) {}
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, Hit& hit) const override {
    const Eigen::Vector3d oc = o - c_;
    const double b = oc.dot(d), c = oc.squaredNorm() - r_ * r_;
    const double disc = b * b - c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    double t = -b - sq;
    if (!(t > t_min)) t = -b + sq;
    if (!(t > t_min) || t >= hit.t) return false;
    hit.t = t;
    hit.normal = (o + t * d - c_) / r_;
    return true;
  }
  const Eigen::Vector3d& centre() const { return c_; }
  double radius() const { return r_; }

 private:
  Eigen::Vector3d c_;
  double r_;
};

/// Oriented box (centre and half extents in its body frame), e.g. the probe body and its mount.
class Box final : public Surface {
 public:
  Box(const Eigen::Isometry3d& world_T_body, const Eigen::Vector3d& half_extents)
      : T_(world_T_body), Tinv_(world_T_body.inverse()), h_(half_extents) {}
  void set_pose(const Eigen::Isometry3d& world_T_body) {
    T_ = world_T_body;
    Tinv_ = world_T_body.inverse();
  }
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, Hit& hit) const override {
    const Eigen::Vector3d ob = Tinv_ * o, db = Tinv_.linear() * d;
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    int axis = -1;
    double sign = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(db[a]) < 1e-15) {
        if (std::fabs(ob[a]) > h_[a]) return false;
        continue;
      }
      double ta = (-h_[a] - ob[a]) / db[a], tb = (h_[a] - ob[a]) / db[a];
      double s = -1.0;
      if (ta > tb) {
        std::swap(ta, tb);
        s = 1.0;
      }
      if (ta > t0) {
        t0 = ta;
        axis = a;
        sign = s;
      }
      t1 = std::min(t1, tb);
    }
    if (t0 > t1 || axis < 0 || !(t0 > t_min) || t0 >= hit.t) return false;
    hit.t = t0;
    hit.normal = T_.linear().col(axis) * sign;
    return true;
  }

 private:
  Eigen::Isometry3d T_, Tinv_;
  Eigen::Vector3d h_;
};

/// A set of surfaces; a ray sees the nearest one.
class Scene {
 public:
  template <class S, class... Args>
  S& add(Args&&... args) {
    surfaces_.push_back(std::make_unique<S>(std::forward<Args>(args)...));
    return static_cast<S&>(*surfaces_.back());
  }
  /// The skin's indentation under the probe (inactive by default: rigid skin).
  Dimple dimple;

  /// Nearest hit along o + t d (d unit) with the skin as indented by `dimple`, skipping surface
  /// `ignore` (-1: none). hit.normal stays the undeformed surface's.
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit, double t_min = 1e-6,
                 int ignore = -1) const {
    if (!intersect_rigid(o, d, hit, t_min, ignore)) return false;
    if (!dimple.active() || hit.surface == dimple.probe_surface) return true;
    return indent(DimpleFrame(dimple), o, d, hit, ignore);
  }
  /// The same with the dimple's frame given: DimpleFrame(dimple), made once for many rays.
  bool intersect(const DimpleFrame& frame, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit,
                 double t_min = 1e-6, int ignore = -1) const {
    if (!intersect_rigid(o, d, hit, t_min, ignore)) return false;
    if (!dimple.active() || hit.surface == dimple.probe_surface) return true;
    return indent(frame, o, d, hit, ignore);
  }

  /// Nearest hit with the undeformed surfaces.
  bool intersect_rigid(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit, double t_min = 1e-6,
                       int ignore = -1) const {
    hit = Hit{};
    for (std::size_t i = 0; i < surfaces_.size(); ++i) {
      if (static_cast<int>(i) == ignore) continue;
      if (surfaces_[i]->intersect(o, d, t_min, hit)) hit.surface = static_cast<int>(i);
    }
    return hit.surface >= 0;
  }

  /// Height of the undeformed skin along the dimple's axis at axis-frame (x, y) [m]: the first hit
  /// of the axis-parallel line from z = z_from; false where no skin is.
  bool skin_height(double x, double y, double z_from, double& z, int ignore = -1) const {
    return skin_height(dimple.world_T_axis(), x, y, z_from, z, ignore);
  }
  /// The same along the z axis of world_T_axis, at its (x, y) [m].
  bool skin_height(const Eigen::Isometry3d& world_T_axis, double x, double y, double z_from, double& z,
                   int ignore = -1) const {
    const Eigen::Vector3d a = world_T_axis.linear().col(2);
    Hit h;
    const Eigen::Vector3d from = world_T_axis * Eigen::Vector3d(x, y, z_from);
    if (!rigid_skin_hit(from, a, h, ignore)) return false;
    z = z_from + h.t;
    return true;
  }

  Surface& operator[](std::size_t i) { return *surfaces_[i]; }
  std::size_t size() const { return surfaces_.size(); }
  void clear() { surfaces_.clear(); }

 private:
  bool rigid_skin_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& h, int ignore) const {
    h = Hit{};
    for (std::size_t i = 0; i < surfaces_.size(); ++i) {
      const int k = static_cast<int>(i);
      if (k == ignore || k == dimple.probe_surface) continue;
      if (surfaces_[i]->intersect(o, d, 1e-9, h)) h.surface = k;
    }
    return h.surface >= 0;
  }

  // The indented skin moves along the dimple's axis (into the body), so it lies at or behind the
  // rigid hit: starting there, find where the ray, in the axis frame, meets z = h0(x, y) +
  // dimple(x, y) (h0 the rigid skin's height) by stepping to a bracket and regula falsi; the
  // probe body may still come first. Rays that leave the dimple's cylinder above the skin go on
  // to the rigid scene.
  bool indent(const DimpleFrame& frame, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit,
              int ignore) const {
    const double t0 = hit.t, R = frame.support_radius;
    const Eigen::Isometry3d& world_T_axis = frame.world_T_axis;
    {  // distance of the rigid hit from the axis, in the world frame (most rays stop here)
      const Eigen::Vector3d v = o + t0 * d - world_T_axis.translation();
      const double along = v.dot(world_T_axis.linear().col(2));
      if (v.squaredNorm() - along * along >= R * R) return true;
    }
    const Eigen::Isometry3d& axis_T_world = frame.axis_T_world;
    const Eigen::Vector3d P = axis_T_world * o, D = axis_T_world.linear() * d;
    const Eigen::Vector3d P0 = P + t0 * D;
    if (P0.head<2>().squaredNorm() >= R * R) return true;  // outside the dimple: as rigid
    const double z_from = std::min(P0.z(), 0.0) - 0.1;
    auto f = [&](double t, bool& ok) {  // > 0: beneath the indented skin
      const Eigen::Vector3d q = P + t * D;
      double h0 = 0.0;
      ok = skin_height(world_T_axis, q.x(), q.y(), z_from, h0, ignore);
      return ok ? q.z() - (h0 + dimple.at(q.x(), q.y(), frame.probe_R_axis)) : -1.0;
    };
    // Exit of the ray from the cylinder r < R (the larger root).
    const double a = D.head<2>().squaredNorm(), b = P0.head<2>().dot(D.head<2>());
    const double c = P0.head<2>().squaredNorm() - R * R;
    const double t_exit = a > 1e-12 ? t0 + (-b + std::sqrt(std::max(0.0, b * b - a * c))) / a : t0 + 1.0;
    const double step = std::max(1e-5, 0.25 * dimple.depth / std::max(D.z(), 0.1));
    bool ok = true;
    double lo = t0, hi = t0, f_lo = f(t0, ok), f_hi = 0.0;
    bool found = false;
    while (hi < t_exit) {
      hi = std::min(hi + step, t_exit);
      f_hi = f(hi, ok);
      if (ok && f_hi > 0.0) {
        found = true;
        break;
      }
      lo = hi;
      f_lo = ok ? f_hi : -1e-3;
    }
    if (!found) return intersect_rigid(o, d, hit, t_exit, ignore);  // over the rim: what lies beyond
    // Illinois regula falsi on the bracket [lo, hi] (f_lo <= 0 < f_hi), to 1e-8 m along the ray.
    f_lo = std::min(f_lo, 0.0);
    int side = 0;
    for (int it = 0; it < 60 && hi - lo > 1e-8; ++it) {
      double mid = hi - f_hi * (hi - lo) / (f_hi - f_lo);
      if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
      const double fm = f(mid, ok);
      if (ok && fm > 0.0) {
        hi = mid;
        f_hi = fm;
        if (side == 1) f_lo *= 0.5;
        side = 1;
      } else {
        lo = mid;
        f_lo = ok ? std::min(fm, 0.0) : -1e-3;
        if (side == -1) f_hi *= 0.5;
        side = -1;
      }
      if (std::fabs(fm) < 1e-10) {
        lo = hi = mid;
        break;
      }
    }
    const double t1 = 0.5 * (lo + hi);
    if (dimple.probe_surface >= 0 && dimple.probe_surface != ignore) {
      Hit h;
      h.t = t1;
      if (surfaces_[static_cast<std::size_t>(dimple.probe_surface)]->intersect(o, d, t0, h)) {
        h.surface = dimple.probe_surface;
        hit = h;
        return true;
      }
    }
    hit.t = t1;
    return true;
  }

  std::vector<std::unique_ptr<Surface>> surfaces_;
};

}  // namespace asee::sim
