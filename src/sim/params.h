#pragma once
// Model, integrator and start parameters: constant during a run (like mjModel), with the
// paper's values as defaults. The scene loader fills and validates them.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace floc {

/// How the noise vector's magnitude depends on the step length h of an evaluation.
enum class NoiseConvention {
  kPaper,   ///< force magnitude xi*sqrt(h): a step's velocity kick scales as xi*dt^1.5
  kWiener,  ///< force magnitude xi/sqrt(h): a step's velocity kick is xi*sqrt(dt)
};

enum class Method { kMidpoint, kEuler };
/// Whose update: the model as the paper writes it, or the authors' published program
/// (fij/floc, 2016), which differs in three places: the second half of the midpoint step
/// starts from the midpoint state (x' = x_m + dt v_m, v' = v_m + dt a_m), z advances with the
/// midpoint's y-velocity, and a delay's history before the first step is zero.
enum class Program { kModel, kFijFloc2016 };
enum class StartState { kDisordered, kOrdered };

/// Parameters of the equation of motion (docs/model.md, "Model keys").
struct ModelParams {
  int agents = 200;            ///< N
  double box = 50;             ///< L, side of the periodic cube (m)
  double cutoff = 10;          ///< R, repulsion acts while r < R; 0 = no cutoff (m)
  double speed = 5;            ///< v0, preferred speed (m/s)
  double relaxation_time = 1;  ///< tau (s)
  double repulsion = 1;        ///< c in F = c / r^2 (N m^2)
  double mass = 1;             ///< m (kg)
  double noise = 0;            ///< xi, noise magnitude
  NoiseConvention noise_convention = NoiseConvention::kPaper;
  double delay = 0;  ///< t_d, a whole multiple of dt (s)
};

/// The numerical method.
struct IntegratorParams {
  double dt = 1e-3;  ///< fixed step (s)
  Method method = Method::kMidpoint;
  Program program = Program::kModel;
};

/// The initial state.
struct StartParams {
  StartState state = StartState::kDisordered;
  double equilibration = 1e5;  ///< ordered starts: noise-free run before t = 0 (s)
  std::uint64_t seed = 1;
  double min_distance = 0.6;  ///< placement: no pair closer than this * L * N^(-1/3)
  /// Agents placed by hand (m): empty = random placement, else one per agent (wrapped into
  /// the cube; start.min_distance is not used).
  std::vector<std::array<double, 3>> positions;
  /// Velocities by hand (m/s): empty = speed v0 along start.state's headings, else one per
  /// agent; an agent's heading is its velocity's direction (a random one where v = 0).
  std::vector<std::array<double, 3>> velocities;
};

/// Everything that defines a simulation.
struct SimConfig {
  ModelParams model;
  IntegratorParams integrator;
  StartParams start;
};

/// Number of steps of the delay t_d (t_d / dt, which must be whole).
int delay_steps(const SimConfig& config);

/// Throws std::invalid_argument naming the first parameter out of its allowed range.
void validate(const SimConfig& config);

/// An estimate of the memory a Simulation of `config` takes, by part (bytes), for refusing
/// jobs that cannot fit before they start.
struct MemoryEstimate {
  double agents = 0;     ///< positions, velocities, headings, midpoint state, packed copies
  double history = 0;    ///< the force history of a delay
  double neighbors = 0;  ///< the neighbour list's rows and pairs
  double partners = 0;   ///< neighbours of an agent within the list's reach (0: no cutoff)
  double total() const { return agents + history + neighbors; }
};
MemoryEstimate estimate_memory(const SimConfig& config);

/// The text block's model parameters ("N" = "200", "v0" = "5 m/s", ...).
std::vector<std::pair<std::string, std::string>> parameter_text(const SimConfig& config);

const char* to_string(NoiseConvention c);
const char* to_string(Method m);
const char* to_string(StartState s);

}  // namespace floc
