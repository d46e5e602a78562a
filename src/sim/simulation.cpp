#include "sim/simulation.h"

#include "sim/kernels.h"
#include "sim/simd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <omp.h>

#include "sim/forces.h"
#include "sim/parallel.h"
#include "sim/random.h"
#include "sim/serialize.h"

namespace floc {

Vec3Array place_agents(int agents, double box, double min_distance, std::uint64_t seed) {
  Vec3Array p;
  p.resize(agents);
  if (min_distance <= 0) {  // no constraint: one draw per agent
    for (int i = 0; i < agents; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      const auto a = uniform2(seed, 0, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
      const auto b = uniform2(seed, 0, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
      p.x[idx] = a[0] * box;
      p.y[idx] = a[1] * box;
      p.z[idx] = b[0] * box;
    }
    return p;
  }
  const double half = box / 2, d2 = min_distance * min_distance;
  // A grid of cells of side >= min_distance: a candidate is checked against 27 cells only.
  // (box / min_distance may not fit an int, may even be inf: clamped before the conversion.)
  const int max_side = std::max(1, 2 * static_cast<int>(std::cbrt(agents)) + 2);
  const double fit = min_distance > 0 ? std::floor(box / min_distance) : 1;
  const int side = fit < max_side ? std::max(1, static_cast<int>(fit)) : max_side;
  const double scale = side / box;
  const auto sides = static_cast<std::size_t>(side);
  std::vector<std::vector<int>> cells(sides * sides * sides);
  auto cell_index = [&](int cx, int cy, int cz) {
    return (static_cast<std::size_t>((cz + side) % side) * static_cast<std::size_t>(side) +
            static_cast<std::size_t>((cy + side) % side)) *
               static_cast<std::size_t>(side) +
           static_cast<std::size_t>((cx + side) % side);
  };
  constexpr std::int64_t kMaxAttemptsPerAgent = 200000;
  std::int64_t attempt = 0;
  std::vector<std::size_t> visited;
  for (int i = 0; i < agents; ++i) {
    for (std::int64_t tries = 0;; ++tries, ++attempt) {
      if (tries == kMaxAttemptsPerAgent) {
        std::ostringstream msg;
        msg << "cannot place agent " << i + 1 << " of " << agents << " at least " << min_distance
            << " m from the others in a box of side " << box << " m after " << kMaxAttemptsPerAgent
            << " tries: lower start.min_distance, model.agents, or "
            << "raise model.box";
        throw PlacementError(msg.str());
      }
      const auto a =
          uniform2(seed, attempt, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
      const auto b =
          uniform2(seed, attempt, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
      const double x = a[0] * box, y = a[1] * box, z = b[0] * box;
      const int cx = std::min(side - 1, static_cast<int>(x * scale));
      const int cy = std::min(side - 1, static_cast<int>(y * scale));
      const int cz = std::min(side - 1, static_cast<int>(z * scale));
      bool clear = true;
      visited.clear();
      for (int dz = -1; dz <= 1 && clear; ++dz)
        for (int dy = -1; dy <= 1 && clear; ++dy)
          for (int dx = -1; dx <= 1 && clear; ++dx) {
            const std::size_t c = cell_index(cx + dx, cy + dy, cz + dz);
            if (std::find(visited.begin(), visited.end(), c) != visited.end()) continue;
            visited.push_back(c);
            for (int j : cells[c]) {
              const auto jdx = static_cast<std::size_t>(j);
              const double ex = minimum_image(x - p.x[jdx], box, half);
              const double ey = minimum_image(y - p.y[jdx], box, half);
              const double ez = minimum_image(z - p.z[jdx], box, half);
              if (ex * ex + ey * ey + ez * ez < d2) {
                clear = false;
                break;
              }
            }
          }
      if (!clear) continue;
      const auto idx = static_cast<std::size_t>(i);
      p.x[idx] = x;
      p.y[idx] = y;
      p.z[idx] = z;
      cells[cell_index(cx, cy, cz)].push_back(i);
      ++attempt;
      break;
    }
  }
  return p;
}

std::string StepStatus::message() const {
  std::ostringstream msg;
  if (stopped) {
    msg << "stopped at t = " << time << " s (step " << step << ")";
    return msg.str();
  }
  msg << "non-finite state at t = " << time << " s (step " << step << "): agent"
      << (bad_agents.size() == 1 ? " " : "s ");
  const std::size_t shown = std::min<std::size_t>(bad_agents.size(), 10);
  for (std::size_t k = 0; k < shown; ++k) msg << (k ? ", " : "") << bad_agents[k];
  if (bad_agents.size() > shown) msg << " and " << bad_agents.size() - shown << " more";
  msg << "; a smaller integrator.dt or a larger start.min_distance may help";
  return msg.str();
}

Simulation::Simulation(const SimConfig& config) : config_(config) {
  validate(config_);
  simd_target();  // the kernels (FLOC_SIMD), chosen before any parallel region
  const ModelParams& m = config_.model;
  const int n = m.agents;
  const StartParams& start = config_.start;
  if (start.positions.empty()) {
    const double min_distance = start.min_distance * m.box * std::cbrt(1.0 / n);
    state_.position = place_agents(n, m.box, min_distance, start.seed);
  } else {
    state_.position.resize(n);
    for (std::size_t i = 0; i < start.positions.size(); ++i) {
      state_.position.x[i] = wrap(start.positions[i][0], m.box);
      state_.position.y[i] = wrap(start.positions[i][1], m.box);
      state_.position.z[i] = wrap(start.positions[i][2], m.box);
    }
  }
  state_.velocity.resize(n);
  state_.heading.resize(n);
  const bool ordered = start.state == StartState::kOrdered;
  double vmax2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    std::array<double, 3> u = unit_vector(
        start.seed, 0, ordered ? 0u : static_cast<std::uint32_t>(i), RandomPurpose::kHeading);
    std::array<double, 3> v{m.speed * u[0], m.speed * u[1], m.speed * u[2]};
    if (!start.velocities.empty()) {
      v = start.velocities[idx];
      const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (speed > 0) u = {v[0] / speed, v[1] / speed, v[2] / speed};
    }
    state_.heading.x[idx] = u[0];
    state_.heading.y[idx] = u[1];
    state_.heading.z[idx] = u[2];
    state_.velocity.x[idx] = v[0];
    state_.velocity.y[idx] = v[1];
    state_.velocity.z[idx] = v[2];
    vmax2 = std::max(vmax2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  max_speed_ = start.velocities.empty() ? m.speed : std::sqrt(vmax2);
  use_list_ = m.cutoff > 0;
  if (use_list_) {
    list_.configure(n, m.box, m.cutoff, list_skin(m.cutoff));
  }
  displacement_bound_ = std::numeric_limits<double>::infinity();
  const int k = delay_steps(config_);
  history_start_.reset(k, n);
  if (config_.integrator.method == Method::kMidpoint) history_mid_.reset(k, n);
  mid_position_.resize(n);
  mid_velocity_.resize(n);
}

const AgentState& Simulation::state() const {
  if (id_.empty()) return state_;
  if (!agent_order_valid_) {
    const int n = state_.position.size();
    agent_order_.position.resize_keep(n);
    agent_order_.velocity.resize_keep(n);
    agent_order_.heading.resize_keep(n);
    auto scatter = [&](const Vec3Array& from, Vec3Array& to) {
      for (std::size_t s = 0; s < from.x.size(); ++s) {
        const auto a = static_cast<std::size_t>(id_[s]);
        to.x[a] = from.x[s];
        to.y[a] = from.y[s];
        to.z[a] = from.z[s];
      }
    };
    scatter(state_.position, agent_order_.position);
    scatter(state_.velocity, agent_order_.velocity);
    scatter(state_.heading, agent_order_.heading);
    agent_order_valid_ = true;
  }
  return agent_order_;
}

void Simulation::set_state(const AgentState& state) {
  state_ = state;
  id_.clear();  // given in agent order; sorted again at the next list build
  agent_order_valid_ = false;
  const double box = config_.model.box;
  double vmax2 = 0;
  for (std::size_t i = 0; i < state_.position.x.size(); ++i) {
    state_.position.x[i] = wrap(state_.position.x[i], box);
    state_.position.y[i] = wrap(state_.position.y[i], box);
    state_.position.z[i] = wrap(state_.position.z[i], box);
    const double vx = state_.velocity.x[i], vy = state_.velocity.y[i], vz = state_.velocity.z[i];
    vmax2 = std::max(vmax2, vx * vx + vy * vy + vz * vz);
  }
  max_speed_ = std::sqrt(vmax2);
  displacement_bound_ = std::numeric_limits<double>::infinity();
}

void Simulation::set_model(const ModelParams& model) {
  if (model.agents != config_.model.agents || model.box != config_.model.box)
    throw std::invalid_argument(
        "model.agents and model.box cannot change during a run (start a new one)");
  SimConfig next = config_;
  next.model = model;
  validate(next);
  const int old_delay = delay_steps(config_), new_delay = delay_steps(next);
  const bool new_cutoff = model.cutoff != config_.model.cutoff;
  config_ = next;
  if (new_delay != old_delay) {
    history_start_.resize(new_delay, evaluations_);
    if (config_.integrator.method == Method::kMidpoint)
      history_mid_.resize(new_delay, evaluations_);
  }
  if (new_cutoff) {
    // A new reach: the list is built again at the next step (the agents keep their storage
    // order until then). Without a cutoff every pair interacts and no list is kept.
    use_list_ = model.cutoff > 0;
    if (use_list_) list_.configure(model.agents, model.box, model.cutoff, list_skin(model.cutoff));
    displacement_bound_ = std::numeric_limits<double>::infinity();
    list_position_.x.clear();
    list_position_.y.clear();
    list_position_.z.clear();
  }
}

void Simulation::ensure_list(double reach_needed) {
  if (displacement_bound_ + reach_needed <= list_.skin() / 2) return;
  const bool large = config_.model.agents >= kParallelAgents;
  list_.build(state_.position, large);
  displacement_bound_ = 0;
  if (large) sort_agents_by_cell();
  list_position_ = state_.position;  // for checkpoints: the list is rebuilt from these
}

namespace {

constexpr std::uint64_t kStateMagic = 0x31544154534d4953ull;  // "SIMSTAT1"

void put_vec3(ByteWriter& w, const Vec3Array& v) {
  w.put_vector(v.x);
  w.put_vector(v.y);
  w.put_vector(v.z);
}

AlignedDoubles get_doubles(ByteReader& r) {
  return r.get_vector<double, AlignedDoubles::allocator_type>();
}

Vec3Array get_vec3(ByteReader& r, std::size_t n) {
  Vec3Array v;
  v.x = get_doubles(r);
  v.y = get_doubles(r);
  v.z = get_doubles(r);
  if (v.x.size() != n || v.y.size() != n || v.z.size() != n)
    throw std::invalid_argument("checkpoint holds another number of agents than the scene");
  return v;
}

}  // namespace

std::string Simulation::save_state() const {
  ByteWriter w;
  w.put(kStateMagic);
  w.put<std::int64_t>(config_.model.agents);
  w.put<std::int64_t>(delay_steps(config_));
  w.put<std::int32_t>(config_.integrator.method == Method::kMidpoint ? 1 : 0);
  w.put<std::int64_t>(step_);
  w.put<std::int64_t>(evaluations_);
  w.put(max_speed_);
  w.put(displacement_bound_);
  put_vec3(w, state_.position);
  put_vec3(w, state_.velocity);
  put_vec3(w, state_.heading);
  w.put_vector(id_);
  put_vec3(w, list_position_);
  for (const DelayHistory* h : {&history_start_, &history_mid_}) {
    w.put<std::uint64_t>(h->slots().size());
    for (const Vec3Array& slot : h->slots()) put_vec3(w, slot);
    w.put<std::uint8_t>(h->filled() ? 1 : 0);
  }
  return w.take();
}

AgentState Simulation::agents_of_state(const std::string& bytes, std::int64_t* step) {
  ByteReader r(bytes);
  if (r.get<std::uint64_t>() != kStateMagic)
    throw std::invalid_argument("not a floc simulation state");
  const auto n = static_cast<std::size_t>(r.get<std::int64_t>());
  r.get<std::int64_t>();
  r.get<std::int32_t>();
  const auto saved_step = r.get<std::int64_t>();
  if (step) *step = saved_step;
  r.get<std::int64_t>();
  r.get<double>();
  r.get<double>();
  AgentState stored;
  stored.position = get_vec3(r, n);
  stored.velocity = get_vec3(r, n);
  stored.heading = get_vec3(r, n);
  const std::vector<int> id = r.get_vector<int>();
  if (id.empty()) return stored;
  if (id.size() != n) throw std::invalid_argument("checkpoint is damaged");
  AgentState out = stored;
  for (std::size_t s = 0; s < n; ++s) {
    const auto a = static_cast<std::size_t>(id[s]);
    if (a >= n) throw std::invalid_argument("checkpoint is damaged");
    for (auto [from, to] :
         {std::pair{&stored.position, &out.position}, std::pair{&stored.velocity, &out.velocity},
          std::pair{&stored.heading, &out.heading}}) {
      to->x[a] = from->x[s];
      to->y[a] = from->y[s];
      to->z[a] = from->z[s];
    }
  }
  return out;
}

void Simulation::restore_state(const std::string& bytes) {
  ByteReader r(bytes);
  if (r.get<std::uint64_t>() != kStateMagic)
    throw std::invalid_argument("not a floc simulation state");
  const auto n = static_cast<std::size_t>(config_.model.agents);
  if (r.get<std::int64_t>() != config_.model.agents ||
      r.get<std::int64_t>() != delay_steps(config_) ||
      r.get<std::int32_t>() != (config_.integrator.method == Method::kMidpoint ? 1 : 0))
    throw std::invalid_argument(
        "checkpoint was saved with another model.agents, model.delay or "
        "integrator.method than the scene");
  step_ = r.get<std::int64_t>();
  evaluations_ = static_cast<long>(r.get<std::int64_t>());
  max_speed_ = r.get<double>();
  const double bound = r.get<double>();
  state_.position = get_vec3(r, n);
  state_.velocity = get_vec3(r, n);
  state_.heading = get_vec3(r, n);
  id_ = r.get_vector<int>();
  if (!id_.empty() && id_.size() != n) throw std::invalid_argument("checkpoint is damaged");
  Vec3Array list_position;
  list_position.x = get_doubles(r);
  list_position.y = get_doubles(r);
  list_position.z = get_doubles(r);
  if (!list_position.x.empty() && list_position.x.size() != n)
    throw std::invalid_argument("checkpoint is damaged");
  for (DelayHistory* h : {&history_start_, &history_mid_}) {
    const auto slots = r.get<std::uint64_t>();
    if (slots != h->slots().size()) throw std::invalid_argument("checkpoint is damaged");
    std::vector<Vec3Array> v;
    for (std::uint64_t k = 0; k < slots; ++k) v.push_back(get_vec3(r, n));
    h->restore(std::move(v), r.get<std::uint8_t>() != 0);
  }
  if (!r.done()) throw std::invalid_argument("checkpoint is damaged");
  agent_order_valid_ = false;
  bad_ = false;
  // The list as it was: built again from the same positions. In storage order they are
  // already sorted by cell (the build sorted them), so the rebuilt order is the identity.
  list_position_ = list_position;
  displacement_bound_ = std::numeric_limits<double>::infinity();
  if (use_list_ && !list_position_.x.empty()) {
    const bool large = config_.model.agents >= kParallelAgents;
    list_.build(list_position_, large);
    if (large) {
      const int* order = list_.order();
      for (int s = 0; s < config_.model.agents; ++s)
        if (order[s] != s) throw std::invalid_argument("checkpoint is damaged (list order)");
      list_.relabel_agents_as_slots();
    }
    displacement_bound_ = bound;
  }
}

void Simulation::sort_agents_by_cell() {
  // The list numbered its slots in cell order; store the agents that way too, so neighbours
  // in space are neighbours in memory for every pass, and the force loop needs no gather.
  const int n = config_.model.agents;
  const int* order = list_.order();
  if (id_.empty()) {
    id_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) id_[static_cast<std::size_t>(i)] = i;
  }
  std::vector<int> ids(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s)
    ids[static_cast<std::size_t>(s)] = id_[static_cast<std::size_t>(order[s])];
  id_.swap(ids);
  state_.position.gather(order, sort_scratch_);
  state_.velocity.gather(order, sort_scratch_);
  state_.heading.gather(order, sort_scratch_);
  history_start_.gather(order, sort_scratch_);
  if (config_.integrator.method == Method::kMidpoint) history_mid_.gather(order, sort_scratch_);
  list_.relabel_agents_as_slots();
  agent_order_valid_ = false;
}

StepStatus Simulation::advance(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) {
    step_once(true);
    if (bad_) return check_finite();
  }
  return {};
}

StepStatus Simulation::check_finite() const {
  StepStatus s;
  s.step = step_;
  s.time = time();
  const AgentState& st = state_;
  for (std::size_t i = 0; i < st.velocity.x.size(); ++i) {
    const bool finite = std::isfinite(st.velocity.x[i]) && std::isfinite(st.velocity.y[i]) &&
                        std::isfinite(st.velocity.z[i]) && std::isfinite(st.position.x[i]) &&
                        std::isfinite(st.position.y[i]) && std::isfinite(st.position.z[i]);
    if (!finite) s.bad_agents.push_back(id_.empty() ? static_cast<int>(i) : id_[i]);
  }
  std::sort(s.bad_agents.begin(), s.bad_agents.end());
  s.ok = s.bad_agents.empty() && !bad_;
  return s;
}

namespace {

// The update loops of a step over agents [i0, i1) (kernels.h).
double midpoint_state(int i0, int i1, double h, double box, const Vec3Array& pos,
                      const Vec3Array& vel, const Vec3Array& acc, Vec3Array& mid_pos,
                      Vec3Array& mid_vel) {
  return simd_kernels().midpoint_state(i0, i1, h, box, cxyz(pos), cxyz(vel), cxyz(acc),
                                       xyz(mid_pos), xyz(mid_vel));
}

double full_step(int i0, int i1, double dt, double box, const Vec3Array& drive,
                 const Vec3Array& kick, Vec3Array& pos, Vec3Array& vel) {
  return simd_kernels().full_step(i0, i1, dt, box, cxyz(drive), cxyz(kick), xyz(pos), xyz(vel));
}

// The second half of the authors' published midpoint step (integrator.program =
// "fij-floc-2016"): from the midpoint state, x' = x_m + dt v_m with z moved by the midpoint's
// y-velocity, v' = v_m + dt a_m. One scalar loop (compiled once: the same bits on every
// target). Returns the largest |v'|^2, or infinity when an agent is not finite or not back
// in the cube.
double published_full_step(int i0, int i1, double dt, double box, const Vec3Array& xm,
                           const Vec3Array& vm, const Vec3Array& am, Vec3Array& pos,
                           Vec3Array& vel) {
  double m = 0;
  for (int s = i0; s < i1; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const double nx = xm.x[i] + dt * vm.x[i];
    const double ny = xm.y[i] + dt * vm.y[i];
    const double nz = xm.z[i] + dt * vm.y[i];
    const double nvx = vm.x[i] + dt * am.x[i];
    const double nvy = vm.y[i] + dt * am.y[i];
    const double nvz = vm.z[i] + dt * am.z[i];
    pos.x[i] = wrap_step(nx, box);
    pos.y[i] = wrap_step(ny, box);
    pos.z[i] = wrap_step(nz, box);
    vel.x[i] = nvx;
    vel.y[i] = nvy;
    vel.z[i] = nvz;
    const double v2 = nvx * nvx + nvy * nvy + nvz * nvz;
    const bool ok = std::isfinite(v2) && in_box(pos.x[i], box) && in_box(pos.y[i], box) &&
                    in_box(pos.z[i], box);
    m = std::max(m, ok ? v2 : std::numeric_limits<double>::infinity());
  }
  return m;
}

}  // namespace

void Simulation::step_once(bool noise_on) {
  const ModelParams& model = config_.model;
  const int n = model.agents;
  const double dt = config_.integrator.dt, box = model.box;
  const bool midpoint = config_.integrator.method == Method::kMidpoint;
  const bool published = config_.integrator.program == Program::kFijFloc2016;
  const double first_h = midpoint ? dt / 2 : dt;
  const NeighborList* list = use_list_ ? &list_ : nullptr;
  // The first evaluation sees x; the midpoint's second sees x_m = x + dt/2 v.
  if (use_list_) ensure_list(midpoint ? first_h * max_speed_ : 0.0);

  Vec3Array& pos = state_.position;
  Vec3Array& vel = state_.velocity;
  const int* ids = id_.empty() ? nullptr : id_.data();
  NoiseDraw noise{noise_on ? noise_magnitude(model, first_h) : 0.0, config_.start.seed, step_,
                  midpoint ? RandomPurpose::kNoiseHalf : RandomPurpose::kNoiseFull, ids};
  NoiseDraw full{noise_on ? noise_magnitude(model, dt) : 0.0, config_.start.seed, step_,
                 RandomPurpose::kNoiseFull, ids};
  const int threads = omp_get_max_threads();
  double vmax2 = 0;
  if (midpoint && !published && evaluations_ > 0 && n >= kParallelAgents &&
      prepare_thread_accelerations(model, list, n, threads, scratch_)) {
    // Large systems on threads: the whole midpoint step in one parallel region, each thread
    // on its own range of agents throughout (the same operations on the same values as the
    // passes below, so the same bits). Only the second evaluation reads other threads'
    // agents (their midpoint positions), hence the one barrier.
    Vec3Array& start_slot = history_start_.write_slot(evaluations_);
    const Vec3Array& a0 = history_start_.delayed(evaluations_);
    Vec3Array& mid_slot = history_mid_.write_slot(evaluations_);
    const Vec3Array& a_mid = history_mid_.delayed(evaluations_);
    double vmid2 = 0;
#pragma omp parallel num_threads(threads) reduction(max : vmid2, vmax2)
    {
      const int t = omp_get_thread_num();
      const int i0 = scratch_.range[static_cast<std::size_t>(t)];
      const int i1 = scratch_.range[static_cast<std::size_t>(t) + 1];
      thread_accelerations(model, list_, pos, vel, state_.heading, noise, start_slot, scratch_, t);
      vmid2 = midpoint_state(i0, i1, first_h, box, pos, vel, a0, mid_position_, mid_velocity_);
#pragma omp barrier
      thread_accelerations(model, list_, mid_position_, mid_velocity_, state_.heading, full,
                           mid_slot, scratch_, t);
      vmax2 = full_step(i0, i1, dt, box, mid_velocity_, a_mid, pos, vel);
    }
    displacement_bound_ += dt * std::sqrt(vmid2);
    finish_step(vmax2);
    return;
  }
  compute_accelerations(model, list, pos, vel, state_.heading, noise,
                        history_start_.write_slot(evaluations_), scratch_);
  if (evaluations_ == 0) published ? history_start_.mark_filled() : history_start_.fill_from_first();
  const Vec3Array& a0 = history_start_.delayed(evaluations_);

  // The velocity that moves the agents over the whole step (v for Euler, v_m for midpoint).
  const Vec3Array* drive = &vel;
  const Vec3Array* kick = &a0;
  if (midpoint) {
    const double vmid2 = max_over_agent_ranges(n, [&](int i0, int i1) {
      return midpoint_state(i0, i1, first_h, box, pos, vel, a0, mid_position_, mid_velocity_);
    });
    compute_accelerations(model, list, mid_position_, mid_velocity_, state_.heading, full,
                          history_mid_.write_slot(evaluations_), scratch_);
    if (evaluations_ == 0) published ? history_mid_.mark_filled() : history_mid_.fill_from_first();
    kick = &history_mid_.delayed(evaluations_);
    drive = &mid_velocity_;
    if (published) {
      // The agents move dt/2 v and then dt (v_mx, v_my, v_my) from the midpoint.
      displacement_bound_ += first_h * max_speed_ + dt * std::sqrt(2 * vmid2);
      vmax2 = max_over_agent_ranges(n, [&](int i0, int i1) {
        return published_full_step(i0, i1, dt, box, mid_position_, mid_velocity_, *kick, pos, vel);
      });
      finish_step(vmax2);
      return;
    }
    displacement_bound_ += dt * std::sqrt(vmid2);
  } else {
    displacement_bound_ += dt * max_speed_;
  }

  // The largest |v'|^2, or infinity when some agent became non-finite.
  vmax2 = max_over_agent_ranges(
      n, [&](int i0, int i1) { return full_step(i0, i1, dt, box, *drive, *kick, pos, vel); });
  finish_step(vmax2);
}

void Simulation::finish_step(double vmax2) {
  const double box = config_.model.box;
  Vec3Array& pos = state_.position;
  Vec3Array& vel = state_.velocity;
  ++evaluations_;
  ++step_;
  agent_order_valid_ = false;
  if (std::isfinite(vmax2)) {
    max_speed_ = std::sqrt(vmax2);
    return;
  }
  // Rare: an agent moved a box length or more in one step (wrap it the slow way), or the
  // state is no longer finite (check_finite() then names the agents).
  double vmax2_finite = 0;
  for (std::size_t i = 0; i < vel.x.size(); ++i) {
    const double v2 = vel.x[i] * vel.x[i] + vel.y[i] * vel.y[i] + vel.z[i] * vel.z[i];
    if (!std::isfinite(v2) || !std::isfinite(pos.x[i] + pos.y[i] + pos.z[i])) {
      bad_ = true;
      continue;
    }
    pos.x[i] = wrap(pos.x[i], box);
    pos.y[i] = wrap(pos.y[i], box);
    pos.z[i] = wrap(pos.z[i], box);
    vmax2_finite = std::max(vmax2_finite, v2);
  }
  max_speed_ = std::sqrt(vmax2_finite);
}

}  // namespace floc
