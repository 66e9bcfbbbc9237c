// planners::plan for the scenario systems of KINOPLAN_PLAN_PAIRS_INTEGRATORS (see planners/plan.hpp):
// compiled here once instead of in every program that plans a scenario.
#include "kinoplan/planners/plan.hpp"

KINOPLAN_PLAN_PAIRS_INTEGRATORS(KINOPLAN_PLAN_INSTANTIATION)
