#pragma once
// The OMPL side of `kinoplan-bench plan`: ompl::control planners on exactly the problem our
// planners see (same dynamics, same integrator and step, same collision geometry, same goal
// region), so that the comparison measures the planners and not the problem.
//
// - State space: built from our Topology. Consecutive real coordinates of equal weight form one
//   RealVectorStateSpace bounded by the scenario bounds, each angle an SO2StateSpace, each
//   quaternion block an SO3StateSpace; all inside a CompoundStateSpace with the topology's
//   weights. OMPL's SO3 distance is half the rotation angle, so its weight is doubled to measure
//   the rotation angle as ours. The metric: OMPL's compound distance is the weighted sum of the
//   subspace distances, ours by default the weighted Euclidean norm of all coordinate
//   differences; the two shape the trees differently (docs/planners.md, "The metric's
//   combination"), so either side can take the other's: `--ompl-metric ours` (TopologyMetricSpace)
//   and our PlannerOptions::block_sum_metric (= OMPL's compound distance, tests/cpp/test_nn.cpp).
// - Control space: a RealVectorControlSpace with the box of our action set; its sampler draws
//   what our "rrt-random" LPM draws (planners::detail::random_control): an element of U_d when U
//   is finite, the allowed values of a restricted coordinate (Reeds-Shepp / Dubins speeds), else
//   uniformly in the box.
// - Propagator: our system integrated by our RK4 (14.18) at our step h (OMPL calls propagate
//   once per propagation step, with duration = h); angles and quaternions normalised as ours.
// - Validity: our checker.is_valid at every propagation step (OMPL checks states, not the motion
//   between them; the independent re-check of every solution uses checker.trajectory_valid,
//   which does check the motion in between, and counts the plans that fail it).
// - Goal: a GoalSampleableRegion whose isSatisfied is our Goal::contains, distanceGoal our
//   Goal::distance, and sampleGoal the goal sampler of our RDT (planners::detail::sample_goal).

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/base/spaces/SO3StateSpace.h>
#include <ompl/control/ControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <kinoplan/collision/segment.hpp>
#include <kinoplan/core/concepts.hpp>
#include <kinoplan/core/errors.hpp>
#include <kinoplan/core/goal.hpp>
#include <kinoplan/core/sampler.hpp>
#include <kinoplan/core/topology.hpp>
#include <kinoplan/planners/rdt.hpp>
#include <kinoplan/sim/integrators.hpp>

namespace kinoplan::bench::ompl_control {

namespace ob = ompl::base;
namespace oc = ompl::control;

/// The compound space measured by our Topology::distance, the L2 combination of the weighted
/// coordinates, instead of OMPL's weighted sum of its subspaces' distances (`--ompl-metric ours`):
/// sqrt(sum_k (w_k d_k)^2) over the subspaces' own distances d_k. That is Topology::distance
/// because a RealVector subspace holds coordinates of one weight (its L2 distance squared is
/// their weighted sum of squares), an SO2 subspace one angle, and an SO3 subspace (weight twice
/// ours) one rotation. OMPL's own subspace code measures, at the cost of its compound distance.
class TopologyMetricSpace : public ob::CompoundStateSpace {
public:
  double distance(const ob::State* a, const ob::State* b) const override {
    const auto* ca = a->as<ob::CompoundState>();
    const auto* cb = b->as<ob::CompoundState>();
    double sum = 0.0;
    for (unsigned i = 0; i < componentCount_; ++i) {
      const double d = weights_[i] * components_[i]->distance(ca->components[i], cb->components[i]);
      sum += d * d;
    }
    return std::sqrt(sum);
  }
};

/// Which distance OMPL's planners use: its compound one (the default an OMPL user gets) or ours.
enum class OmplMetric { compound, ours };

/// How our state vector maps onto the subspaces of the compound OMPL space.
class StateLayout {
public:
  enum class Kind { real, angle, quaternion };
  struct Block {
    Kind kind;
    int first;  // first coordinate of our state
    int size;   // coordinates (1 for an angle, 4 for a quaternion)
  };

  /// Throws std::invalid_argument when a real coordinate has no finite bounds.
  StateLayout(const Topology& topology, const collision::StateBounds& bounds, OmplMetric metric = OmplMetric::compound) {
    const std::shared_ptr<ob::CompoundStateSpace> compound =
        metric == OmplMetric::ours ? std::make_shared<TopologyMetricSpace>() : std::make_shared<ob::CompoundStateSpace>();
    const int n = topology.dim();
    for (int i = 0; i < n;) {
      const CoordinateKind kind = topology.kind(i);
      if (kind == CoordinateKind::angle) {
        blocks_.push_back({Kind::angle, i, 1});
        compound->addSubspace(std::make_shared<ob::SO2StateSpace>(), topology.weight(i));
        ++i;
      } else if (kind == CoordinateKind::quaternion) {
        blocks_.push_back({Kind::quaternion, i, 4});
        // OMPL's SO3 distance is acos|<q1, q2>|, half our rotation angle.
        compound->addSubspace(std::make_shared<ob::SO3StateSpace>(), 2.0 * topology.weight(i));
        i += 4;
      } else {
        int j = i;
        while (j < n && topology.kind(j) == CoordinateKind::real && topology.weight(j) == topology.weight(i)) ++j;
        auto reals = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(j - i));
        ob::RealVectorBounds box(static_cast<unsigned>(j - i));
        for (int k = i; k < j; ++k) {
          const double lo = bounds.lower(k), hi = bounds.upper(k);
          if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo <= hi))
            throw std::invalid_argument("OMPL adapter: coordinate " + std::to_string(k) + " needs finite bounds");
          box.setLow(static_cast<unsigned>(k - i), lo);
          box.setHigh(static_cast<unsigned>(k - i), hi);
        }
        reals->setBounds(box);
        blocks_.push_back({Kind::real, i, j - i});
        compound->addSubspace(reals, topology.weight(i));
        i = j;
      }
    }
    compound->lock();
    space_ = compound;
  }

  const ob::StateSpacePtr& space() const { return space_; }
  const std::vector<Block>& blocks() const { return blocks_; }

  template <class State>
  void to_ompl(const State& x, ob::State* state) const {
    auto* c = state->as<ob::CompoundState>();
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Block& block = blocks_[b];
      const auto i = static_cast<unsigned>(b);
      if (block.kind == Kind::real) {
        double* v = c->as<ob::RealVectorStateSpace::StateType>(i)->values;
        for (int k = 0; k < block.size; ++k) v[k] = x(block.first + k);
      } else if (block.kind == Kind::angle) {
        c->as<ob::SO2StateSpace::StateType>(i)->value = x(block.first);
      } else {  // ours (a, b, c, d) with a the scalar part; OMPL's (x, y, z, w)
        auto* q = c->as<ob::SO3StateSpace::StateType>(i);
        q->w = x(block.first);
        q->x = x(block.first + 1);
        q->y = x(block.first + 2);
        q->z = x(block.first + 3);
      }
    }
  }

  template <class State>
  void from_ompl(const ob::State* state, State& x) const {
    const auto* c = state->as<ob::CompoundState>();
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Block& block = blocks_[b];
      const auto i = static_cast<unsigned>(b);
      if (block.kind == Kind::real) {
        const double* v = c->as<ob::RealVectorStateSpace::StateType>(i)->values;
        for (int k = 0; k < block.size; ++k) x(block.first + k) = v[k];
      } else if (block.kind == Kind::angle) {
        x(block.first) = c->as<ob::SO2StateSpace::StateType>(i)->value;
      } else {
        const auto* q = c->as<ob::SO3StateSpace::StateType>(i);
        x(block.first) = q->w;
        x(block.first + 1) = q->x;
        x(block.first + 2) = q->y;
        x(block.first + 3) = q->z;
      }
    }
  }

private:
  std::vector<Block> blocks_;
  ob::StateSpacePtr space_;
};

/// Projection onto the workspace position (the first `dim` real coordinates: x, y for the planar
/// systems here, x, y, z for the rigid body), for the planners that need one (KPIECE1, EST,
/// PDST). Cells are 1/20 of the bounds' extent per axis.
class PositionProjection : public ob::ProjectionEvaluator {
public:
  PositionProjection(const ob::StateSpacePtr& space, const StateLayout& layout, const collision::StateBounds& bounds,
                     unsigned dim)
      : ob::ProjectionEvaluator(space), layout_(layout), dim_(dim) {
    for (const StateLayout::Block& block : layout.blocks())
      if (block.kind == StateLayout::Kind::real)
        for (int k = 0; k < block.size && coordinates_.size() < dim; ++k) {
          coordinates_.push_back({static_cast<unsigned>(&block - layout.blocks().data()), k});
          extent_.push_back(bounds.upper(block.first + k) - bounds.lower(block.first + k));
        }
    if (coordinates_.size() != dim) throw std::invalid_argument("OMPL adapter: too few real coordinates to project");
  }
  unsigned int getDimension() const override { return dim_; }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const auto* c = state->as<ob::CompoundState>();
    for (unsigned d = 0; d < dim_; ++d)
      projection(d) = c->as<ob::RealVectorStateSpace::StateType>(coordinates_[d].block)->values[coordinates_[d].index];
  }
  void defaultCellSizes() override {
    cellSizes_.resize(dim_);
    for (unsigned d = 0; d < dim_; ++d) cellSizes_[d] = std::max(1e-6, extent_[d] / 20.0);
  }

private:
  struct Coordinate {
    unsigned block;
    int index;
  };
  const StateLayout& layout_;
  unsigned dim_;
  std::vector<Coordinate> coordinates_;
  std::vector<double> extent_;
};

/// Draws what our random LPM draws (see the file comment).
template <System S>
class AllowedControlSampler : public oc::ControlSampler {
public:
  using Action = typename S::Action;
  AllowedControlSampler(const oc::ControlSpace* space, const S& sys) : oc::ControlSampler(space), sys_(sys) {}
  void sample(oc::Control* control) override {
    const Action u = planners::detail::random_control<Action>(sys_.action_set(), [this] { return rng_.uniform01(); });
    double* v = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    for (int i = 0; i < sys_.action_dim(); ++i) v[i] = u(i);
  }

private:
  const S& sys_;
};

/// Our system integrated by our RK4 at our step.
template <System S>
class RK4Propagator : public oc::StatePropagator {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  RK4Propagator(const oc::SpaceInformationPtr& si, const S& sys, const StateLayout& layout, double step)
      : oc::StatePropagator(si), sys_(sys), layout_(layout), step_(step) {}
  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override {
    State x = zero_vector<State>(sys_.state_dim());
    layout_.from_ompl(state, x);
    Action u = zero_vector<Action>(sys_.action_dim());
    const double* v = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    for (int i = 0; i < sys_.action_dim(); ++i) u(i) = v[i];
    const RK4 rk4;
    x = rk4.integrate(sys_, x, u, duration, substeps_for(duration, step_), DiscardOutput{});
    layout_.to_ompl(x, result);
  }

private:
  const S& sys_;
  const StateLayout& layout_;
  double step_;
};

/// checker.is_valid on the state.
template <System S, class Checker>
class CheckerValidity : public ob::StateValidityChecker {
public:
  using State = typename S::State;
  CheckerValidity(const ob::SpaceInformationPtr& si, const S& sys, const Checker& checker, const StateLayout& layout)
      : ob::StateValidityChecker(si), sys_(sys), checker_(checker), layout_(layout) {}
  bool isValid(const ob::State* state) const override {
    State x = zero_vector<State>(sys_.state_dim());
    layout_.from_ompl(state, x);
    return checker_.is_valid(x);
  }

private:
  const S& sys_;
  const Checker& checker_;
  const StateLayout& layout_;
};

/// Our goal region X_G (see the file comment).
template <System S>
class GoalRegionAdapter : public ob::GoalSampleableRegion {
public:
  using State = typename S::State;
  GoalRegionAdapter(const ob::SpaceInformationPtr& si, const S& sys, const kinoplan::Goal& goal, const StateLayout& layout,
                    const collision::StateBounds& sample_bounds, std::uint64_t seed)
      : ob::GoalSampleableRegion(si), sys_(sys), goal_(goal), layout_(layout),
        sampler_(planners::detail::sample_topology(sys.topology(), sample_bounds, "OMPL goal"), seed) {
    setThreshold(0.0);
  }
  bool isSatisfied(const ob::State* state) const override { return goal_.contains(to_ours(state)); }
  bool isSatisfied(const ob::State* state, double* distance) const override {
    const State x = to_ours(state);
    if (distance) *distance = goal_.distance(x);
    return goal_.contains(x);
  }
  double distanceGoal(const ob::State* state) const override { return goal_.distance(to_ours(state)); }
  void sampleGoal(ob::State* state) const override {
    layout_.to_ompl(planners::detail::sample_goal<State>(goal_, sampler_), state);
  }
  unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned int>::max(); }

private:
  State to_ours(const ob::State* state) const {
    State x = zero_vector<State>(sys_.state_dim());
    layout_.from_ompl(state, x);
    return x;
  }
  const S& sys_;
  const kinoplan::Goal& goal_;  // (plain `Goal` would name the base class ompl::base::Goal)
  const StateLayout& layout_;
  mutable RandomSampler<State> sampler_;
};

/// The control space: our action set's box, with AllowedControlSampler.
template <System S>
oc::ControlSpacePtr make_control_space(const ob::StateSpacePtr& space, const S& sys) {
  const int m = sys.action_dim();
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, static_cast<unsigned>(m));
  ob::RealVectorBounds box(static_cast<unsigned>(m));
  for (int i = 0; i < m; ++i) {
    const double lo = sys.action_set().lower()(i), hi = sys.action_set().upper()(i);
    if (!std::isfinite(lo) || !std::isfinite(hi))
      throw std::invalid_argument("OMPL adapter: action coordinate " + std::to_string(i) + " is unbounded");
    box.setLow(static_cast<unsigned>(i), lo);
    box.setHigh(static_cast<unsigned>(i), hi);
  }
  controls->setBounds(box);
  const S* system = &sys;
  controls->setControlSamplerAllocator([system](const oc::ControlSpace* cs) -> oc::ControlSamplerPtr {
    return std::make_shared<AllowedControlSampler<S>>(cs, *system);
  });
  return controls;
}

}  // namespace kinoplan::bench::ompl_control
