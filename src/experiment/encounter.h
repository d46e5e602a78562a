#pragma once
// The symmetric two-agent encounter (the paper's Fig. 3). Two identical agents move on two
// parallel planes a distance d apart (normal z), their velocities mirror images under the
// half turn about the y axis through their centre of mass, so the motion keeps that
// symmetry. Seen along z they start `start_distance` apart on the x axis with headings at
// angle phi, approaching; the run stops when their in-plane distance reaches
// `stop_distance` after the encounter. Delta I is the change of |total momentum|.

#include <cstdint>
#include <functional>
#include <string>

#include "sim/params.h"

namespace floc {

struct EncounterSetup {
  double d = 1;                  ///< distance of the two planes (m)
  double phi = 90;               ///< angle of the two velocities seen along z (degrees)
  double start_distance = 1000;  ///< in-plane distance at t = 0 (m)
  double stop_distance = 1100;   ///< stop when the departing agents are this far apart (m)
};

/// `base` (model, integrator) with the two agents placed by start.positions and
/// start.velocities about the centre of the cube, at speed model.speed. Needs
/// model.agents = 2 and a cube wider than twice the stop distance (std::invalid_argument).
SimConfig encounter_config(const SimConfig& base, const EncounterSetup& setup);

struct EncounterResult {
  bool ok = false;         ///< false: stopped, or the state became non-finite (error)
  std::string error;       ///< why not ok
  double delta_i = 0;      ///< m (|v1 + v2| at the end - at the start) (kg m/s)
  double final_angle = 0;  ///< angle of the two velocities at the end (degrees)
  double closest = 0;      ///< smallest 3D distance of the two agents (m)
  double t_end = 0;        ///< time of the stop (s)
  std::int64_t steps = 0;
};

/// Integrates `config` (from encounter_config) until the departing agents' in-plane
/// distance reaches `stop_distance`: the first step at which it does. `keep_going` is asked
/// now and then; false stops the run (ok = false, error "stopped"). The cube stands for open
/// space: a pair more than 0.4 model.box apart (deflected out of its planes, it can drift
/// far along z before the in-plane distance is reached) ends with an error, before the
/// periodic image's force could matter.
EncounterResult run_encounter(
    const SimConfig& config, double stop_distance,
    const std::function<bool()>& keep_going = [] { return true; });

}  // namespace floc
