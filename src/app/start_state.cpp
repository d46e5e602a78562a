#include "app/start_state.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <cstring>
#include <fstream>

#include "io/checkpoint.h"
#include "pipeline/live_source.h"
#include "pipeline/pipeline.h"
#include "io/trajectory.h"
#include "sim/serialize.h"
#include "sim/simulation.h"

namespace floc {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

AgentState from_checkpoint(const std::string& path, double& box) {
  const CheckpointSections sections = read_checkpoint(path);
  const auto source = sections.find("source");
  if (source == sections.end() || sections.find("job") == sections.end())
    throw SceneError("start.from = \"" + path + "\": the checkpoint holds no simulation state");
  ByteReader r(source->second);
  r.get<std::int64_t>();
  const AgentState agents = Simulation::agents_of_state(r.get_string());
  box = parse_scene(read_job_record(sections, path).scene_toml, path).sim.model.box;
  return agents;
}

AgentState from_trajectory(const std::string& path, double time, double& box, double& at) {
  auto reader = open_trajectory(path);
  box = reader->header().box;
  TrajectoryFrame frame, chosen;
  bool found = false;
  while (reader->next(frame)) {
    if (time >= 0 && frame.time > time) break;
    chosen = std::move(frame);
    found = true;
  }
  if (!found)
    throw SceneError("start.from_time = " + number(time) + " is before the first state of " + path);
  at = chosen.time;
  AgentState s;
  s.position = std::move(chosen.position);
  s.velocity = std::move(chosen.velocity);
  const int n = s.position.size();
  s.heading.resize(n);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const double vx = s.velocity.x[i], vy = s.velocity.y[i], vz = s.velocity.z[i];
    const double v = std::sqrt(vx * vx + vy * vy + vz * vz);
    if (v > 0) {
      s.heading.x[i] = vx / v;
      s.heading.y[i] = vy / v;
      s.heading.z[i] = vz / v;
    } else {
      s.heading.x[i] = 1;
    }
  }
  return s;
}

}  // namespace

std::string job_record_section(const std::string& command, const Scene& scene) {
  ByteWriter w;
  w.put_string(command);
  w.put_string(resolved_toml(scene));
  w.put_string(scene.name);
  w.put_string(scene.file);
  return w.take();
}

JobRecord read_job_record(const CheckpointSections& sections, const std::string& path) {
  JobRecord record;
  try {
    std::string job;
    std::tie(record.status, job) = read_job_checkpoint_section(sections.at("job"));
    ByteReader j(job);
    record.command = j.get_string();
    record.scene_toml = j.get_string();
    record.name = j.get_string();
    record.file = j.get_string();
  } catch (const std::exception&) {
    throw CheckpointError(path + ": checkpoint is damaged (no job section)");
  }
  return record;
}

void write_complete_run_checkpoint(const std::string& path, const Scene& scene,
                                   const Simulation& sim, std::size_t events_applied) {
  CheckpointSections sections;
  sections["job"] = job_checkpoint_section("complete", job_record_section("run", scene));
  sections["source"] = LiveSource::write_section(
      {std::max<std::int64_t>(0, sim.step()), sim.save_state(), events_applied});
  write_checkpoint(path, sections);
}

AgentState load_start_state(const Scene& scene) {
  const std::string& path = scene.start_from.path;
  char head[32] = {};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw SceneError("start.from = \"" + path + "\": cannot read it: " + std::strerror(errno));
    in.read(head, sizeof head - 1);
  }
  double box = 0, at = 0;
  AgentState s;
  try {
    s = std::strncmp(head, "FLOC checkpoint", 15) == 0
            ? from_checkpoint(path, box)
            : from_trajectory(path, scene.start_from.time, box, at);
  } catch (const TrajectoryError& e) {
    throw SceneError(std::string("start.from: ") + e.what());
  } catch (const CheckpointError& e) {
    throw SceneError(std::string("start.from: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw SceneError("start.from = \"" + path + "\": " + e.what());
  }
  const ModelParams& m = scene.sim.model;
  if (s.position.size() != m.agents || box != m.box)
    throw SceneError("start.from = \"" + path + "\" holds " + std::to_string(s.position.size()) +
                     " agents in a box of " + number(box) +
                     " m, the scene has model.agents = " + std::to_string(m.agents) +
                     " and model.box = " + number(m.box) + " (they must agree)");
  return s;
}

std::unique_ptr<Simulation> start_simulation(const Scene& scene, bool load_from) {
  SimConfig config = scene.sim;
  if (!scene.start_from.path.empty()) config.start.equilibration = 0;
  auto sim = std::make_unique<Simulation>(config);
  if (!scene.start_from.path.empty() && load_from) sim->set_state(load_start_state(scene));
  return sim;
}

}  // namespace floc
