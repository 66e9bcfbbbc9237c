#pragma once
/// \file default_robots.hpp
/// A natural Robot2D for each planar system of Chapter 13 that has a shape, sized from the
/// system's own parameters. Kept apart from robot2d.hpp so that the collision headers do not pull
/// in the system models.
///
/// The shapes are conventions of this library (the book gives none), chosen to be recognisable
/// and to put each body's frame origin where the system's kinematics place it:
///
/// | system             | robot                                                                |
/// |--------------------|----------------------------------------------------------------------|
/// | Unicycle           | disc of radius 0.25 (the model has no length; a unit-scale robot)    |
/// | SimpleCar          | box from the rear axle forward: x in [0, 1.5 L], y in [-0.4 L, 0.4 L] |
/// | SecondOrderCar     | the car box as for SimpleCar                                          |
/// | DifferentialDrive  | disc of radius 1.2 * axle_length / 2 (wheels inside the body)         |
/// | TrailerCar         | the car box as for SimpleCar; trailer i a box centred on its axle,    |
/// |                    | 0.6 d_i long and 0.8 L wide                                           |
/// | TwoLinkArm         | thin rectangles along the links: link 1 of length d1, link 2 of       |
/// |                    | length 2 l2 (its centre of mass in the middle; d1 if l2 = 0)          |
/// | PlanarArm          | thin rectangles along the links, link i of length a_i                 |
///
/// Arm rectangles span x in [0, a_i] of the link frame (joint i to joint i + 1) and are
/// w = 0.1 max_i a_i wide (one thickness for the whole arm), y in [-w/2, w/2]. Trailer boxes
/// extend 0.3 d_i ahead of the axle, so the hitch bar (0.7 d_i) stays clear of the body in front
/// at zero hitch angle. L = wheelbase, d_i = hitch_lengths. Arms have their base at the origin
/// and measure theta_1 from the +x axis, as the models do.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "kinoplan/collision/robot2d.hpp"
#include "kinoplan/collision/shapes.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/systems/lagrangian.hpp"
#include "kinoplan/systems/phase_space.hpp"
#include "kinoplan/systems/unicycle.hpp"
#include "kinoplan/systems/wheeled.hpp"

namespace kinoplan::collision {

namespace default_robot_detail {

/// The car body: x in [0, 1.5 L] (rear axle forward), y in [-0.4 L, 0.4 L].
inline Footprint car_body(double wheelbase) {
  return Footprint(OrientedBox(Eigen::Vector2d(0.75 * wheelbase, 0.0), Eigen::Vector2d(1.5 * wheelbase, 0.8 * wheelbase)));
}

/// Thin rectangles x in [0, a_i], |y| <= w / 2 with w = 0.1 max a_i.
inline std::vector<Footprint> arm_links(const std::vector<double>& lengths) {
  const double width = 0.1 * *std::max_element(lengths.begin(), lengths.end());
  std::vector<Footprint> links;
  links.reserve(lengths.size());
  for (const double a : lengths)
    links.emplace_back(OrientedBox(Eigen::Vector2d(0.5 * a, 0.0), Eigen::Vector2d(a, width)));
  return links;
}

}  // namespace default_robot_detail

/// A disc of radius 0.25 (see the file comment).
inline Robot2D default_robot(const systems::Unicycle&) { return Robot2D::rigid(Footprint::circle(0.25)); }

/// The box x in [0, 1.5 L], |y| <= 0.4 L in the car frame (origin at the rear axle centre).
inline Robot2D default_robot(const systems::SimpleCar& car) {
  return Robot2D::rigid(default_robot_detail::car_body(car.parameters().wheelbase));
}

/// The car box of SimpleCar (the second-order car is the simple car with integrators).
inline Robot2D default_robot(const systems::SecondOrderCar& car) {
  return Robot2D::rigid(default_robot_detail::car_body(car.parameters().wheelbase));
}

/// A disc of radius 0.6 axle_length centred on the axle centre.
inline Robot2D default_robot(const systems::DifferentialDrive& drive) {
  return Robot2D::rigid(Footprint::circle(0.6 * drive.parameters().axle_length));
}

/// The car box of SimpleCar, and for trailer i a box 0.6 d_i long, 0.8 L wide, centred on its
/// axle (see the file comment). Works for every BasicTrailerCar<K>.
template <int Trailers>
Robot2D default_robot(const systems::BasicTrailerCar<Trailers>& car) {
  const systems::TrailerCarParameters& p = car.parameters();
  std::vector<Footprint> trailers;
  trailers.reserve(p.hitch_lengths.size());
  for (const double d : p.hitch_lengths) trailers.push_back(Footprint::box(Eigen::Vector2d(0.6 * d, 0.8 * p.wheelbase)));
  return Robot2D::trailer_chain(default_robot_detail::car_body(p.wheelbase), std::move(trailers), p.hitch_lengths);
}

/// The same for systems::TrailerCar (a non-template overload, so its address can be taken).
inline Robot2D default_robot(const systems::TrailerCar& car) { return default_robot<Eigen::Dynamic>(car); }

/// Rectangles along link 1 (length d1) and link 2 (length 2 l2, or d1 when l2 = 0).
inline Robot2D default_robot(const systems::TwoLinkArm& arm) {
  const systems::TwoLinkArmParameters& p = arm.parameters();
  const std::vector<double> lengths{p.d1, p.l2 > 0.0 ? 2.0 * p.l2 : p.d1};
  return Robot2D::planar_arm(default_robot_detail::arm_links(lengths), lengths);
}

/// Rectangles along the links, link i of length a_i = link_lengths[i].
inline Robot2D default_robot(const systems::PlanarArm& arm) {
  const std::vector<double>& lengths = arm.parameters().link_lengths;
  return Robot2D::planar_arm(default_robot_detail::arm_links(lengths), lengths);
}

}  // namespace kinoplan::collision
