#pragma once
// start.from: the agents of a checkpoint or of a trajectory state, as a run's initial state.

#include "scene/scene.h"
#include "sim/state.h"

namespace floc {

/// The agents scene.start_from names, checked against the scene's model.agents and
/// model.box. Throws SceneError (naming start.from and what does not fit).
AgentState load_start_state(const Scene& scene);

}  // namespace floc
