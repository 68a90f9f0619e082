#pragma once
// Private: the collision body as a shape of FCL's narrowphase, tested against axis-aligned boxes.
// fcl_body.cpp is the one translation unit of the planning module that includes FCL headers; this
// header exposes no FCL type (fcl::Transform3d is Eigen::Isometry3d).
#include <Eigen/Geometry>

#include "collision_shape.hpp"

namespace csqmi::planning::collision_detail {

/// The body as an FCL shape (shrunk by kContactSlack_m), tested against axis-aligned boxes with the
/// narrowphase solver directly (fcl::detail::GJKSolver_libccd::shapeIntersect): fcl::collide on
/// CollisionObjects costs far more per call (measured).
class FclBody {
 public:
  explicit FclBody(const Shape& s);
  /// True when the (shrunk) body intersects the box [lo, hi].
  [[nodiscard]] bool intersects(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;

 private:
  Kind kind_;
  double radius_m_;         // sphere, cylinder, capsule
  double length_m_;         // cylinder, capsule: along the local z
  Eigen::Vector3d side_m_;  // box: full side lengths
  Eigen::Isometry3d tf_;    // body frame to world
};

}  // namespace csqmi::planning::collision_detail
