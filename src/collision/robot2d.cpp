// Construction and validation of Robot2D (robot2d.hpp); the poses and motion bounds are inline.
#include "kinoplan/collision/robot2d.hpp"

#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

namespace {

void check_lengths(const std::vector<double>& lengths, const char* where, const char* name) {
  for (std::size_t i = 0; i < lengths.size(); ++i)
    check::positive(lengths[i], where, std::string(name) + "[" + std::to_string(i) + "]");
}

}  // namespace

Robot2D Robot2D::rigid(Footprint body) {
  Robot2D robot;
  robot.linkage_ = Linkage::rigid;
  robot.bodies_.push_back(std::move(body));
  robot.finish();
  return robot;
}

Robot2D Robot2D::translating(Footprint body) {
  Robot2D robot;
  robot.linkage_ = Linkage::translating;
  robot.bodies_.push_back(std::move(body));
  robot.finish();
  return robot;
}

Robot2D Robot2D::trailer_chain(Footprint car, std::vector<Footprint> trailers, std::vector<double> hitch_lengths) {
  constexpr const char* where = "Robot2D::trailer_chain";
  if (hitch_lengths.size() != trailers.size())
    check::fail(where, "hitch_lengths has " + std::to_string(hitch_lengths.size()) + " entries, expected " +
                           std::to_string(trailers.size()) + " (one per trailer)");
  if (trailers.size() > static_cast<std::size_t>(max_robot_bodies - 1))
    check::fail(where, "trailers must have at most " + std::to_string(max_robot_bodies - 1) + " entries, got " +
                           std::to_string(trailers.size()));
  check_lengths(hitch_lengths, where, "hitch_lengths");
  Robot2D robot;
  robot.linkage_ = Linkage::trailer_chain;
  robot.bodies_.reserve(trailers.size() + 1);
  robot.bodies_.push_back(std::move(car));
  for (Footprint& trailer : trailers) robot.bodies_.push_back(std::move(trailer));
  robot.lengths_ = std::move(hitch_lengths);
  robot.finish();
  return robot;
}

Robot2D Robot2D::planar_arm(std::vector<Footprint> links, std::vector<double> link_lengths, Eigen::Vector2d base,
                            double base_angle) {
  constexpr const char* where = "Robot2D::planar_arm";
  if (links.empty() || links.size() > static_cast<std::size_t>(max_robot_bodies))
    check::fail(where, "links must have between 1 and " + std::to_string(max_robot_bodies) + " entries, got " +
                           std::to_string(links.size()));
  if (link_lengths.size() != links.size())
    check::fail(where, "link_lengths has " + std::to_string(link_lengths.size()) + " entries, expected " +
                           std::to_string(links.size()) + " (one per link)");
  check_lengths(link_lengths, where, "link_lengths");
  check::finite(base, where, "base");
  check::finite(base_angle, where, "base_angle");
  Robot2D robot;
  robot.linkage_ = Linkage::planar_arm;
  robot.bodies_ = std::move(links);
  robot.lengths_ = std::move(link_lengths);
  robot.base_ = base;
  robot.base_angle_ = base_angle;
  robot.finish();
  return robot;
}

void Robot2D::finish() {
  radii_.clear();
  for (const Footprint& body : bodies_) radii_.push_back(body.bounding_radius());
  switch (linkage_) {
    case Linkage::rigid:
      configuration_dim_ = 3;
      break;
    case Linkage::translating:
      configuration_dim_ = 2;
      break;
    case Linkage::trailer_chain:
      configuration_dim_ = 3 + static_cast<int>(lengths_.size());
      break;
    case Linkage::planar_arm:
      configuration_dim_ = static_cast<int>(bodies_.size());
      break;
  }
}

const Footprint& Robot2D::body(std::size_t i) const {
  if (i >= body_count())
    check::fail("Robot2D::body", "index " + std::to_string(i) + " out of range [0, " + std::to_string(body_count()) +
                                     ")");
  return bodies_[i];
}

std::string Robot2D::configuration_names() const {
  switch (linkage_) {
    case Linkage::rigid:
      return "(x, y, theta)";
    case Linkage::translating:
      return "(x, y)";
    case Linkage::trailer_chain: {
      const std::size_t k = lengths_.size();
      if (k == 0) return "(x, y, theta_0)";
      if (k == 1) return "(x, y, theta_0, theta_1)";
      return "(x, y, theta_0, ..., theta_" + std::to_string(k) + ")";
    }
    case Linkage::planar_arm: {
      const std::size_t n = bodies_.size();
      if (n == 1) return "(theta_1)";
      if (n == 2) return "(theta_1, theta_2)";
      return "(theta_1, ..., theta_" + std::to_string(n) + ")";
    }
  }
  return "";
}

void Robot2D::fail_short(Eigen::Index got, const char* where) const {
  check::fail(where, "the configuration has " + std::to_string(got) + " coordinates, expected at least " +
                         std::to_string(configuration_dim_) + " " + configuration_names());
}

}  // namespace kinoplan::collision
