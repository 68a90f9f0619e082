#include "fcl_body.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/detail/gjk_solver_libccd.h>

#include <cmath>
#include <type_traits>

namespace csqmi::planning::collision_detail {

static_assert(std::is_same_v<fcl::Transform3d, Eigen::Isometry3d>,
              "FclBody stores FCL's transform type as Eigen::Isometry3d");

namespace {

const fcl::detail::GJKSolver_libccd<double>& fclSolver() {
  static const fcl::detail::GJKSolver_libccd<double> solver;
  return solver;
}

}  // namespace

FclBody::FclBody(const Shape& s) : kind_(s.kind) {
  // The shape's lengths as fcl::Sphere / Cylinder / Box / Capsule take them, shrunk by the contact
  // slack (touching is free).
  switch (kind_) {
    case Kind::kSphere:
      radius_m_ = s.r - kContactSlack_m;
      length_m_ = 0.0;
      break;
    case Kind::kCylinder:
      radius_m_ = s.r - kContactSlack_m;
      length_m_ = 2.0 * (s.hz - kContactSlack_m);
      break;
    case Kind::kBox:
      radius_m_ = length_m_ = 0.0;
      break;
    case Kind::kCapsule:
      radius_m_ = s.r - kContactSlack_m;
      length_m_ = 2.0 * std::sqrt(s.ax * s.ax + s.ay * s.ay + s.az * s.az);
      break;
  }
  side_m_ = Eigen::Vector3d(2.0 * (s.hx - kContactSlack_m), 2.0 * (s.hy - kContactSlack_m),
                            2.0 * (s.hz - kContactSlack_m));
  tf_.setIdentity();
  tf_.translation() = Eigen::Vector3d(s.cx, s.cy, s.cz);
  if (kind_ == Kind::kBox) {
    tf_.linear() << s.cos_yaw, -s.sin_yaw, 0.0, s.sin_yaw, s.cos_yaw, 0.0, 0.0, 0.0, 1.0;
  } else if (kind_ == Kind::kCapsule) {
    // FCL's capsule lies along its local z.
    tf_.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                      Eigen::Vector3d(s.ax, s.ay, s.az))
                       .toRotationMatrix();
  }
}

bool FclBody::intersects(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  const fcl::Boxd cell(hi - lo);
  fcl::Transform3d tf_cell = fcl::Transform3d::Identity();
  tf_cell.translation() = 0.5 * (lo + hi);
  const auto& solver = fclSolver();
  // The FCL shapes hold a few lengths each and construct for free.
  switch (kind_) {
    case Kind::kSphere:
      return solver.shapeIntersect(fcl::Sphered(radius_m_), tf_, cell, tf_cell, nullptr);
    case Kind::kCylinder:
      return solver.shapeIntersect(fcl::Cylinderd(radius_m_, length_m_), tf_, cell, tf_cell,
                                   nullptr);
    case Kind::kBox:
      return solver.shapeIntersect(fcl::Boxd(side_m_), tf_, cell, tf_cell, nullptr);
    case Kind::kCapsule:
      return solver.shapeIntersect(fcl::Capsuled(radius_m_, length_m_), tf_, cell, tf_cell,
                                   nullptr);
  }
  return true;
}

}  // namespace csqmi::planning::collision_detail
