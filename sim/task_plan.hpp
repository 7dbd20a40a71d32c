#pragma once
/// @file task_plan.hpp
/// Chooses the leader and the follower-to-slot mapping for a Scenario:
/// solves problem (15) with the scene's solver and, where the scene pins a
/// mapping, uses the pinned one while still reporting the optimum beside it.
/// The "auto" solver enumerates (exhaustive) up to 40 320 leader/mapping
/// choices (8 UAVs and 7 slots; ExhaustiveAssignmentCases()) and solves
/// polynomially above.

#include <string>

#include "sim/assignment.hpp"
#include "sim/scenario.hpp"

namespace uavform {

struct TaskPlan {
  Assignment used;      ///< the mapping the run flies
  Assignment optimal;   ///< the solver's optimum of (15)
  std::string solver;   ///< "exhaustive" or "polynomial"
  bool pinned = false;  ///< used comes from the scene, not the solver
};

/// Throws std::invalid_argument for a pin that is inconsistent with the scene.
TaskPlan PlanTasks(const Scenario& s);

}  // namespace uavform
