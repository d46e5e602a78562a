#include "app/experiment_command.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "experiment/encounter.h"
#include "experiment/ensemble.h"
#include "experiment/figures.h"
#include "pipeline/output.h"
#include "pipeline/progress.h"
#include "pipeline/signals.h"
#include "render/data_dir.h"
#include "scene/scene.h"

#include <nlohmann/json.hpp>

namespace floc {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A run is complete when its run.json says so (and its log is there).
bool complete(const fs::path& run) {
  if (!fs::exists(run / "efficiency.tsv")) return false;
  const nlohmann::json j = nlohmann::json::parse(read_text(run / "run.json"), nullptr, false);
  return j.is_object() && j.value("status", "") == "complete";
}

// Starts `args` with stdout and stderr into `log`; returns the child's pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
  }
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

std::string last_line(const fs::path& log) {
  std::istringstream in(read_text(log));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// The figures' style: the command line's size, dpi and title in DejaVu Sans, proportional, as
// a figure in a paper is set (the overlay keeps its monospaced sibling).
FigureStyle figure_style(FigureStyle style) {
  style.font = data_directory("assets", "FLOC_ASSET_DIR", FLOC_ASSET_DIR) + "/DejaVuSans.ttf";
  return style;
}

// Prints the three files of a figure written at BASE.
void print_figure(const fs::path& base) {
  for (const char* ext : {".png", ".svg", ".pdf"}) std::cout << base.string() << ext << "\n";
}

// The first and last seed of a spec's "seeds = K" (1 .. K) or "seeds = A .. B" line, and the
// spec without that line; false if it has none.
bool split_seeds(const std::string& spec, std::uint64_t& first, std::uint64_t& last,
                 std::string& rest) {
  std::istringstream in(spec);
  std::string line;
  bool found = false;
  rest.clear();
  while (std::getline(in, line)) {
    unsigned long long a = 0, b = 0;
    char tail = 0;
    if (!found && std::sscanf(line.c_str(), "seeds = %llu .. %llu%c", &a, &b, &tail) == 2) {
      first = a;
      last = b;
      found = true;
    } else if (!found && std::sscanf(line.c_str(), "seeds = %llu%c", &a, &tail) == 1) {
      first = 1;
      last = a;
      found = true;
    } else {
      rest += line + "\n";
    }
  }
  return found;
}

// True if `wanted` is `stored` with more seeds: the same experiment, its seeds starting at the
// same seed and reaching further (the runs there are runs of the larger experiment).
bool more_seeds_of(const std::string& stored, const std::string& wanted) {
  std::uint64_t a0 = 0, b0 = 0, a1 = 0, b1 = 0;
  std::string rest0, rest1;
  return split_seeds(stored, a0, b0, rest0) && split_seeds(wanted, a1, b1, rest1) &&
         rest0 == rest1 && a0 == a1 && b1 > b0;
}

// The experiment's directory (default out/<scene name>-<kind>), claimed by its spec: the
// same command goes on in it, and so does the same experiment with more seeds (the spec then
// grows); another experiment is refused.
fs::path claim_experiment_dir(const std::string& out_dir, const Scene& scene,
                              const std::string& kind, const std::string& spec) {
  // out/<scene>-<kind>, the kind once: fig3-encounter.toml's is out/fig3-encounter.
  const std::string tail = "-" + kind;
  const bool named = scene.name.size() >= tail.size() &&
                     scene.name.compare(scene.name.size() - tail.size(), tail.size(), tail) == 0;
  const fs::path dir = !out_dir.empty() ? fs::path(out_dir)
                       : named          ? fs::path("out") / scene.name
                                        : fs::path("out") / (scene.name + tail);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir.string() + ": cannot create the directory: " + ec.message());
  const fs::path spec_file = dir / (kind + ".spec");
  // Another kind of experiment's directory (its spec names it): its runs and figures are not
  // this one's.
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const fs::path name = entry.path().filename();
    const std::string other = name.stem().string();
    if (name.extension() == ".spec" && other != kind)
      throw OutputError(
          dir.string() + " holds " + (other.find_first_of("aeiou") == 0 ? "an " : "a ") + other +
          " experiment (" + entry.path().string() + "), not a " + kind +
          " one (allowed: a new or empty -o DIR, or one of this " + kind + " experiment)");
  }
  if (!fs::exists(spec_file)) {
    // Shards and ranks start together: each writes its own temporary file and links it to
    // the spec's name, which only the first link gets; the others compare.
    const fs::path own = dir / (kind + ".spec.part-" + std::to_string(getpid()));
    write_file_atomic(own.string(), spec);
    const int linked = ::link(own.c_str(), spec_file.c_str());
    const int err = errno;
    fs::remove(own, ec);
    if (linked != 0 && err != EEXIST)
      throw OutputError(spec_file.string() + ": cannot write: " + std::strerror(err));
  }
  const std::string stored = read_text(spec_file);
  if (stored != spec && more_seeds_of(stored, spec)) {
    write_file_atomic(spec_file.string(), spec);
    return dir;
  }
  if (stored != spec)
    throw OutputError(dir.string() + " holds another " + kind + " experiment (" +
                      spec_file.string() + "); use another -o DIR");
  return dir;
}

// The start of a spec: the scene, then what varies, then every --set.
std::string spec_text(const std::string& scene_path, const std::string& varies,
                      const std::vector<std::string>& sets) {
  std::ostringstream spec;
  spec << "scene = " << fs::absolute(scene_path).string() << "\n" << varies << "\n";
  for (const std::string& s : sets) spec << "set = " << s << "\n";
  return spec.str();
}

// A list of values as a grid: sorted, each once.
template <class T>
std::vector<T> sorted_unique(std::vector<T> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// " a, b" for a spec file.
std::string names_text(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : " ") + names[i];
  return out;
}

std::string values_text(const std::vector<double>& values) {
  std::string out;
  for (double v : values) {
    out += ' ';
    out += shortest_float_text(v);
  }
  return out;
}

// "key=value" (--set's form) as a change.
std::pair<std::string, std::string> change_of(const std::string& set) {
  const auto eq = set.find('=');
  if (eq == std::string::npos) return {set, ""};
  return {set.substr(0, eq), set.substr(eq + 1)};
}

// The scene with the experiment's --set values, as the base of its runs.
RunSpec base_run(const std::string& scene_path, const std::vector<std::string>& sets) {
  RunSpec r;
  r.scene_path = scene_path;
  for (const std::string& s : sets) r.changes.push_back(change_of(s));
  return r;
}

// E(t) of each run of `specs[first, first + count)`, from RUNS/NAME/efficiency.tsv.
std::vector<EfficiencySeries> series_of(const fs::path& runs, const std::vector<RunSpec>& specs,
                                        std::size_t first, std::size_t count) {
  std::vector<EfficiencySeries> out;
  for (std::size_t k = first; k < first + count; ++k)
    out.push_back(read_efficiency_tsv((runs / specs[k].name / "efficiency.tsv").string()));
  return out;
}

// Runs this process's share of `specs` (all of them for a whole experiment, none with
// --merge) and waits for the other ranks of an MPI job. Returns an exit code; `merge_here`
// tells whether this process goes on to write the tables: then every run is complete.
int run_share(const fs::path& runs, const std::vector<RunSpec>& specs, const Share& share, int jobs,
              bool quiet, const std::string& what, bool& merge_here);

// Holds an exclusive lock on FILE (flock) while it lives: shards of one experiment take turns
// at the step they share (the noise experiment's equilibration).
class FileLock {
 public:
  explicit FileLock(const fs::path& file) : fd_(::open(file.c_str(), O_RDWR | O_CREAT, 0644)) {
    if (fd_ < 0) throw OutputError(file.string() + ": cannot create the lock file");
    while (flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~FileLock() { close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

}  // namespace

RunSpec RunSpec::with(std::string run_name,
                      const std::vector<std::pair<std::string, std::string>>& more) const {
  RunSpec r = *this;
  r.name = std::move(run_name);
  r.changes.insert(r.changes.end(), more.begin(), more.end());
  return r;
}

std::vector<std::string> RunSpec::args() const {
  std::vector<std::string> out{scene_path};
  for (const auto& [key, value] : changes) out.insert(out.end(), {"--set", key + "=" + value});
  return out;
}

int run_pool(const fs::path& runs, const std::vector<RunSpec>& specs, int jobs_wanted, bool quiet,
             const std::string& what) {
  const int jobs = jobs_wanted > 0
                       ? jobs_wanted
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  char exe[4096];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len <= 0) throw std::runtime_error("cannot find the floc executable (/proc/self/exe)");
  exe[len] = '\0';
  std::error_code ec;
  fs::create_directories(runs, ec);
  if (ec) throw OutputError(runs.string() + ": cannot create the directory: " + ec.message());
  install_stop_handlers();
  std::vector<const RunSpec*> todo;
  const int total = static_cast<int>(specs.size());
  int done = 0;
  for (const RunSpec& r : specs) {
    if (complete(runs / r.name))
      ++done;
    else
      todo.push_back(&r);
  }
  const auto begin = std::chrono::steady_clock::now();
  if (!quiet)
    std::cerr << what << ": " << total << " runs (" << done << " done before), " << jobs
              << " at a time\n";
  const int done_before = done;
  std::map<pid_t, const RunSpec*> running;
  auto progress_of = [&](const RunSpec& r) { return runs / (r.name + ".progress"); };
  // The pool's progress: the runs done, and each running run's phase from its progress file
  // (an equilibration counts as not started yet for the fraction and the ETA).
  Progress progress(what, quiet);
  auto last_look = begin - std::chrono::seconds(10);
  auto show_progress = [&] {
    const auto now = std::chrono::steady_clock::now();
    // With -q too: Progress writes the --progress-file whether or not it prints.
    if (now - last_look < std::chrono::seconds(1)) return;
    last_look = now;
    double units = done - done_before;
    std::string running_text;
    int shown = 0;
    for (const auto& [pid, r] : running) {
      const ProgressState s = read_progress_file(progress_of(*r).string());
      if (s.phase == "run") units += std::clamp(s.fraction, 0.0, 1.0);
      if (s.phase.empty()) continue;
      if (shown++ == 3) {
        running_text += ", ...";
        continue;
      }
      if (shown > 4) continue;
      char part[160];
      std::snprintf(part, sizeof part, "%s%s %s %.0f%%", running_text.empty() ? "" : ", ",
                    r->name.c_str(), s.phase.c_str(), 100 * s.fraction);
      running_text += part;
      if (s.eta_s >= 0) running_text += " (ETA " + format_duration(s.eta_s) + ")";
    }
    const double hours = std::chrono::duration<double>(now - begin).count() / 3600;
    const double todo_count = std::max<double>(1, static_cast<double>(todo.size()));
    progress.update(units / todo_count,
                    std::to_string(done) + "/" + std::to_string(total) + " runs done" +
                        (running_text.empty() ? "" : "; " + running_text),
                    units / std::max(hours, 1e-9), "runs/h");
  };
  std::size_t next = 0;
  std::string failure;
  int failure_code = 0;
  bool forwarded = false;
  auto log_of = [&](const RunSpec& r) { return runs / (r.name + ".log"); };
  while ((next < todo.size() && failure.empty() && !stop_requested()) || !running.empty()) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < todo.size() &&
           failure.empty() && !stop_requested()) {
      const RunSpec& r = *todo[next++];
      const fs::path dir = runs / r.name;
      std::vector<std::string> args{exe, "run"};
      if (fs::exists(dir / "checkpoint.floc")) {
        args.insert(args.end(), {"--resume", dir.string()});
      } else {
        fs::remove_all(dir);
        const std::vector<std::string> run_args = r.args();
        args.insert(args.end(), run_args.begin(), run_args.end());
        args.insert(args.end(), {"-o", dir.string(), "--threads", "1"});
      }
      args.insert(args.end(), {"-q", "--progress-file", progress_of(r).string()});
      running[spawn(args, log_of(r))] = &r;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (stop_requested() && !forwarded) {  // pass it on: each run checkpoints and stops
      for (const auto& [p, r] : running) kill(p, SIGINT);
      forwarded = true;
    }
    if (pid == 0) {
      show_progress();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const RunSpec& r = *it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::error_code ignored;
    fs::remove(progress_of(r), ignored);
    if (code == 0) {
      ++done;
      if (!quiet) {
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        const int here = done - done_before;
        const double left = static_cast<double>(total - done) * sec / std::max(here, 1);
        progress.clear();
        std::cerr << what << ": " << done << "/" << total << " runs done (elapsed "
                  << format_duration(sec) << (done < total ? ", ETA " + format_duration(left) : "")
                  << ")\n";
      }
    } else if (code != kExitInterrupted && code != 128 + SIGINT && failure.empty()) {
      failure = r.name + ": " + last_line(log_of(r));
      failure_code = code;
      for (const auto& [p, other] : running) kill(p, SIGINT);
    }
  }
  if (!failure.empty()) {
    std::cerr << "floc: the " << what << " stopped: " << failure << "\n";
    return failure_code == kExitBadInput || failure_code == kExitNonFinite ? failure_code
                                                                           : kExitFailure;
  }
  if (done < total) {
    std::cerr << "floc: the " << what << " stopped with " << done << " of " << total
              << " runs complete; the same command goes on from there\n";
    return kExitInterrupted;
  }
  progress.done();
  return kExitOk;
}

namespace {

int run_share(const fs::path& runs, const std::vector<RunSpec>& specs, const Share& share, int jobs,
              bool quiet, const std::string& what, bool& merge_here) {
  merge_here = false;
  std::vector<RunSpec> mine;
  for (std::size_t k = 0; k < specs.size(); ++k)
    if (share.mine(k)) mine.push_back(specs[k]);
  int code = kExitOk;
  if (!share.merge_only) code = run_pool(runs, mine, jobs, quiet, what + share.label());
  code = all_ranks_done(code);
  if (code != kExitOk) return code;
  if (!share.merges()) {
    if (!quiet && !share.mpi)
      std::cerr << what << share.label() << ": its " << mine.size()
                << " runs are complete; once every shard is: the same command with --merge "
                   "(and without --shard) writes the tables\n";
    return kExitOk;
  }
  std::size_t missing = 0;
  const RunSpec* first = nullptr;
  for (const RunSpec& r : specs)
    if (!complete(runs / r.name)) {
      ++missing;
      if (!first) first = &r;
    }
  if (missing > 0)
    throw OutputError(std::to_string(missing) + " of " + std::to_string(specs.size()) +
                      " runs in " + runs.string() + " are not complete (" + first->name +
                      " first): run every shard (or the whole experiment) before --merge");
  merge_here = true;
  return kExitOk;
}

int jobs_or_default(int jobs) {
  return jobs > 0 ? jobs : default_jobs();
}

}  // namespace

int ensemble_command(const EnsembleOptions& options) {
  std::vector<std::string> sets = options.sets;
  Scene scene = load_scene(options.scene_path, sets);
  if (options.quick && scene.run.duration > 2000) {
    sets.push_back("run.duration=2000.0");
    scene = load_scene(options.scene_path, sets);
  }
  // The system sizes: the scene's own, or each of --agents at the scene's density.
  struct Size {
    int agents;
    std::vector<std::string> sets;
    std::string prefix;  // of the run names and the tables: "" or "N-<n>-"
  };
  std::vector<Size> sizes;
  if (options.agents.empty()) {
    sizes.push_back({scene.sim.model.agents, sets, ""});
  } else {
    for (int n : sorted_unique(options.agents)) {
      std::vector<std::string> with = sets;
      // To 12 digits, so that 50 (25/200)^(1/3) is 25, not cbrt's 24.999999999999996.
      char digits[32];
      std::snprintf(
          digits, sizeof digits, "%.12g",
          scene.sim.model.box * std::cbrt(static_cast<double>(n) / scene.sim.model.agents));
      const double box = std::strtod(digits, nullptr);
      with.insert(with.end(),
                  {"model.agents=" + std::to_string(n), "model.box=" + shortest_float_text(box)});
      check_fits_in_memory(load_scene(options.scene_path, with), false);
      sizes.push_back({n, with, "N-" + std::to_string(n) + "-"});
    }
  }
  check_fits_in_memory(scene, false);
  const int seeds = options.seeds > 0 ? options.seeds : options.quick ? 8 : 30;
  std::string varies = "seeds = " + std::to_string(options.first_seed) + " .. " +
                       std::to_string(options.first_seed + static_cast<std::uint64_t>(seeds) - 1);
  if (!options.agents.empty()) {
    varies += "\nagents =";
    for (const Size& z : sizes) varies += " " + std::to_string(z.agents);
  }
  const fs::path dir = claim_experiment_dir(options.job.out_dir, scene, "ensemble",
                                            spec_text(options.scene_path, varies, sets));
  std::vector<RunSpec> specs;
  for (const Size& z : sizes)
    for (int k = 0; k < seeds; ++k) {
      const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(k);
      specs.push_back(base_run(options.scene_path, z.sets)
                          .with(z.prefix + "seed-" + std::to_string(seed),
                                {{"start.seed", std::to_string(seed)}}));
    }
  const Share share = experiment_share(options.share.shard, options.share.merge);
  bool merge_here = false;
  if (const int code = run_share(dir / "runs", specs, share, jobs_or_default(options.jobs),
                                 options.job.quiet, "ensemble of " + scene.name, merge_here);
      code != kExitOk || !merge_here)
    return code;
  std::vector<EnsembleStats> stats;
  std::vector<EfficiencySeries> runs;  // of the largest N, for Fig. 4
  for (std::size_t z = 0; z < sizes.size(); ++z) {
    runs = series_of(dir / "runs", specs, z * static_cast<std::size_t>(seeds),
                     static_cast<std::size_t>(seeds));
    stats.push_back(ensemble_stats(runs));
    // ensemble.tsv, or ensemble-N-<n>.tsv for each of several sizes.
    const std::string suffix =
        options.agents.empty() ? "" : "-N-" + std::to_string(sizes[z].agents);
    const fs::path table = dir / ("ensemble" + suffix + ".tsv");
    const fs::path histogram = dir / ("histogram" + suffix + ".tsv");
    const fs::path ordering = dir / ("ordering" + suffix + ".tsv");
    std::vector<std::string> names;
    for (int k = 0; k < seeds; ++k)
      names.push_back(
          specs[z * static_cast<std::size_t>(seeds) + static_cast<std::size_t>(k)].name);
    write_file_atomic(table.string(), ensemble_tsv(stats.back(), sizes[z].agents));
    write_file_atomic(histogram.string(), histogram_tsv(stats.back()));
    write_file_atomic(ordering.string(), ordering_tsv(runs, names));
    std::cout << table.string() << "\n" << histogram.string() << "\n" << ordering.string() << "\n";
  }
  std::vector<BinderCurve> binder;
  for (std::size_t z = 0; z < sizes.size(); ++z) binder.push_back({sizes[z].agents, &stats[z]});
  const FigureStyle style = figure_style(options.figure);
  ordering_figure(runs, stats.back(), (dir / "fig4-ordering").string(), style);
  print_figure(dir / "fig4-ordering");
  if (distribution_figure(stats.back(), binder, (dir / "fig5-distribution").string(), style))
    print_figure(dir / "fig5-distribution");
  std::cout << (dir / "runs").string() << "/" << (sizes.size() > 1 ? "N-*-" : "") << "seed-*/\n";
  return kExitOk;
}

namespace {

// `--quick`: each of run.duration and start.equilibration at most `cap` seconds; a smaller
// value the scene or a --set gives stands. Returns the scene with the caps applied.
Scene load_quick(const std::string& scene_path, std::vector<std::string>& sets, bool quick,
                 double duration_cap, double equilibration_cap) {
  Scene scene = load_scene(scene_path, sets);
  if (!quick) return scene;
  const std::size_t given = sets.size();
  if (duration_cap > 0 && scene.run.duration > duration_cap)
    sets.push_back("run.duration=" + shortest_float_text(duration_cap));
  if (equilibration_cap > 0 && scene.sim.start.equilibration > equilibration_cap)
    sets.push_back("start.equilibration=" + shortest_float_text(equilibration_cap));
  return sets.size() == given ? scene : load_scene(scene_path, sets);
}

// One model key swept over values: for each value, `seeds` runs from ordered starts and as
// many from disordered ones, named PREFIX-VALUE-START-K (K = 1 .. seeds).
struct Sweep {
  std::string key;     // "model.noise"
  std::string prefix;  // "xi"
  std::vector<double> values;
  int seeds = 0;
  // What makes the ordered start of seed k: the scene's own equilibration (start.state =
  // "ordered") or an equilibrated state (start.from).
  std::function<std::vector<std::pair<std::string, std::string>>(int seed)> ordered;
  // The disordered starts' values, when they differ from the ordered ones' (`values`).
  std::vector<double> disordered_values = {};
  // The whole sweep once per integrator.program named here (runs PROGRAM-PREFIX-...); empty:
  // once, with the scene's.
  std::vector<std::string> programs = {};
};

std::vector<std::string> programs_of(const Sweep& sweep) {
  return sweep.programs.empty() ? std::vector<std::string>{""} : sweep.programs;
}

const std::vector<double>& start_values(const Sweep& sweep, const std::string& start) {
  return start == "disordered" && !sweep.disordered_values.empty() ? sweep.disordered_values
                                                                   : sweep.values;
}

// Every value either start runs, in order; each value's starts are adjacent in the runs and
// the tables.
std::vector<double> all_values(const Sweep& sweep) {
  std::vector<double> all = sweep.values;
  all.insert(all.end(), sweep.disordered_values.begin(), sweep.disordered_values.end());
  return sorted_unique(all);
}

bool runs_value(const Sweep& sweep, const std::string& start, double v) {
  const std::vector<double>& values = start_values(sweep, start);
  return std::find(values.begin(), values.end(), v) != values.end();
}

constexpr const char* kStarts[] = {"ordered", "disordered"};

std::vector<RunSpec> sweep_runs(const Sweep& sweep, const RunSpec& base) {
  std::vector<RunSpec> specs;
  for (const std::string& program : programs_of(sweep))
    for (double v : all_values(sweep))
      for (const std::string start : kStarts)
        for (int k = 1; runs_value(sweep, start, v) && k <= sweep.seeds; ++k) {
          std::vector<std::pair<std::string, std::string>> changes{
              {sweep.key, shortest_float_text(v)}};
          if (!program.empty()) changes.push_back({"integrator.program", program});
          if (start == "ordered") {
            const auto ordered = sweep.ordered(k);
            changes.insert(changes.end(), ordered.begin(), ordered.end());
          } else {
            changes.push_back({"start.state", "disordered"});
          }
          changes.push_back({"start.seed", std::to_string(k)});
          specs.push_back(base.with((program.empty() ? "" : program + "-") + sweep.prefix + "-" +
                                        shortest_float_text(v) + "-" + start + "-" +
                                        std::to_string(k),
                                    changes));
        }
  return specs;
}

// Runs the sweep (this process's share of it) in DIR/runs; then, where this process writes
// the tables, calls `group(program, value, start, series)` for each program ("" when the
// sweep names none), value and start in sweep order with the E(t) of its runs. Returns an
// exit code.
template <class Group>
int run_sweep(const Sweep& sweep, const RunSpec& base, const fs::path& dir, const Share& share,
              int jobs, bool quiet, const std::string& what, Group group) {
  const std::vector<RunSpec> specs = sweep_runs(sweep, base);
  bool merge_here = false;
  if (const int code = run_share(dir / "runs", specs, share, jobs, quiet, what, merge_here);
      code != kExitOk || !merge_here)
    return code;
  std::size_t at = 0;
  for (const std::string& program : programs_of(sweep))
    for (double v : all_values(sweep))
      for (const char* start : kStarts) {
        if (!runs_value(sweep, start, v)) continue;
        group(program, v, start,
              series_of(dir / "runs", specs, at, static_cast<std::size_t>(sweep.seeds)));
        at += static_cast<std::size_t>(sweep.seeds);
      }
  return kExitOk;
}

// The values of a sweep: sorted, each once; `fallback` when none are given.
std::vector<double> sweep_values(const std::vector<double>& given, std::vector<double> fallback) {
  return given.empty() ? fallback : sorted_unique(given);
}

}  // namespace

int noise_command(const NoiseOptions& options) {
  std::vector<std::string> sets = options.sets;
  const Scene scene = load_quick(options.scene_path, sets, options.quick, 1000, 1000);
  check_fits_in_memory(scene, false);
  Sweep sweep{"model.noise",
              "xi",
              sweep_values(options.noise, {0, 50, 100, 150, 200, 250, 300, 400, 500, 1000}),
              options.seeds > 0 ? options.seeds
              : options.quick   ? 4
                                : 30,
              {}};
  for (double xi : sweep.values)
    if (!(xi >= 0) || !std::isfinite(xi))
      throw SceneError("--noise " + shortest_float_text(xi) + ": each value must be >= 0");
  const fs::path dir = claim_experiment_dir(
      options.job.out_dir, scene, "noise",
      spec_text(options.scene_path,
                "seeds = " + std::to_string(sweep.seeds) + "\nnoise =" + values_text(sweep.values) +
                    (options.shared_equilibration ? "\nequilibration = shared" : ""),
                sets));

  // The ordered flocks, equilibrated without noise (a run of one step after the
  // equilibration): one per seed (seed k's ordered starts begin from equilibrated-k's
  // checkpoint), or one for all with shared_equilibration.
  const RunSpec base = base_run(options.scene_path, sets);
  std::vector<RunSpec> equilibrate;
  const int flocks = options.shared_equilibration ? 1 : sweep.seeds;
  for (int k = 1; k <= flocks; ++k)
    equilibrate.push_back(base.with(
        options.shared_equilibration ? "equilibrated" : "equilibrated-" + std::to_string(k),
        {{"start.state", "ordered"},
         {"model.noise", "0"},
         {"start.seed", std::to_string(k)},
         {"run.duration", shortest_float_text(scene.sim.integrator.dt)}}));
  const Share share = experiment_share(options.share.shard, options.share.merge);
  if (!share.merge_only) {  // one shard equilibrates; the others wait for it, then use it
    const FileLock lock(dir / "equilibrated.lock");
    if (const int code = run_pool(dir, equilibrate, jobs_or_default(options.jobs),
                                  options.job.quiet, "equilibration");
        code != kExitOk)
      return code;
  }
  sweep.ordered = [&](int k) {
    const std::string name =
        options.shared_equilibration ? "equilibrated" : "equilibrated-" + std::to_string(k);
    const std::string from = fs::absolute(dir / name / "checkpoint.floc").string();
    return std::vector<std::pair<std::string, std::string>>{
        {"start.from", nlohmann::json(from).dump()}};
  };

  std::ostringstream table, finals;
  table << "xi\tstart\truns\tmean_E\tstd_E\n";
  finals << "xi\tstart\tseed\tE\n";
  std::vector<LabelledSeries> curves{{"ordered starts", {}, {}, {}, false},
                                     {"disordered starts", {}, {}, {}, true}};
  const int code = run_sweep(
      sweep, base, dir, share, jobs_or_default(options.jobs), options.job.quiet,
      "noise experiment on " + scene.name,
      [&](const std::string&, double xi, const std::string& start,
          const std::vector<EfficiencySeries>& series) {
        // The final E of each run, as one-time series: their statistics at that time.
        std::vector<EfficiencySeries> last;
        for (const EfficiencySeries& e : series) {
          last.push_back({{e.t.empty() ? 0.0 : e.t.back()}, {e.e.empty() ? 0.0 : e.e.back()}});
          finals << shortest_float_text(xi) << '\t' << start << '\t' << last.size() << '\t'
                 << shortest_float_text(last.back().e[0]) << '\n';
        }
        const EnsembleStats s = ensemble_stats(last);
        table << shortest_float_text(xi) << '\t' << start << '\t' << sweep.seeds << '\t'
              << shortest_float_text(s.mean[0]) << '\t' << shortest_float_text(s.stddev[0]) << '\n';
        LabelledSeries& c = curves[start == "ordered" ? 0 : 1];
        c.x.push_back(xi);
        c.y.push_back(s.mean[0]);
        c.spread.push_back(s.stddev[0]);
      });
  if (code != kExitOk || curves[0].x.empty()) return code;  // a shard's part only
  write_file_atomic((dir / "noise.tsv").string(), table.str());
  write_file_atomic((dir / "final.tsv").string(), finals.str());
  noise_figure(curves, (dir / "fig6-noise").string(), figure_style(options.figure));
  std::cout << (dir / "noise.tsv").string() << "\n" << (dir / "final.tsv").string() << "\n";
  print_figure(dir / "fig6-noise");
  return kExitOk;
}

int delay_command(const DelayOptions& options) {
  std::vector<std::string> sets = options.sets;
  const Scene scene = load_quick(options.scene_path, sets, options.quick, 1000, 0);
  // By default the ordered starts at 0, 10, 20 and 50 ms, the disordered ones also at the
  // caption's 1 and 2 ms (the slowing of ordering); --delays gives one list for both.
  const bool own = options.delays.empty();
  const Sweep sweep{
      "model.delay",
      "td",
      sweep_values(options.delays, {0, 0.01, 0.02, 0.05}),
      options.seeds > 0 ? options.seeds
      : options.quick   ? 4
                        : 30,
      [](int) {
        return std::vector<std::pair<std::string, std::string>>{{"start.state", "ordered"}};
      },
      own ? std::vector<double>{0, 0.001, 0.002, 0.01, 0.02, 0.05} : std::vector<double>{},
      sorted_unique(options.programs)};
  for (const std::string& program : programs_of(sweep))
    for (double d : all_values(sweep)) {  // each must make a valid scene (whole steps)
      std::vector<std::string> with = sets;
      with.push_back("model.delay=" + shortest_float_text(d));
      if (!program.empty()) with.push_back("integrator.program=" + program);
      check_fits_in_memory(load_scene(options.scene_path, with), false);
    }
  const fs::path dir = claim_experiment_dir(
      options.job.out_dir, scene, "delay",
      spec_text(options.scene_path,
                "seeds = " + std::to_string(sweep.seeds) +
                    "\ndelays =" + values_text(sweep.values) +
                    (own ? "\ndisordered delays =" + values_text(sweep.disordered_values) : "") +
                    (sweep.programs.empty() ? "" : "\nprograms =" + names_text(sweep.programs)),
                sets));
  // With --programs, a program column first and one figure per program.
  const bool named = !sweep.programs.empty();
  std::ostringstream table;
  table << (named ? "program\t" : "") << "t_d\tstart\tt\truns\tmean_E\tstd_E\n";
  std::map<std::string, std::vector<LabelledSeries>> curves;  // by program
  const int code = run_sweep(
      sweep, base_run(options.scene_path, sets), dir,
      experiment_share(options.share.shard, options.share.merge), jobs_or_default(options.jobs),
      options.job.quiet, "delay experiment on " + scene.name,
      [&](const std::string& program, double d, const std::string& start,
          const std::vector<EfficiencySeries>& series) {
        const EnsembleStats s = ensemble_stats(series);
        for (std::size_t i = 0; i < s.t.size(); ++i)
          table << (named ? program + "\t" : "") << shortest_float_text(d) << '\t' << start << '\t'
                << shortest_float_text(s.t[i]) << '\t' << s.runs << '\t'
                << shortest_float_text(s.mean[i]) << '\t' << shortest_float_text(s.stddev[i])
                << '\n';
        char label[64];
        std::snprintf(label, sizeof label, "t_{d} = %g ms, %s", d * 1000, start.c_str());
        curves[program].push_back({label, s.t, s.mean, s.stddev, start == "disordered"});
      });
  if (code != kExitOk || curves.empty()) return code;  // a shard's part only
  write_file_atomic((dir / "delay.tsv").string(), table.str());
  std::cout << (dir / "delay.tsv").string() << "\n";
  for (const auto& [program, c] : curves) {
    const fs::path base = dir / (named ? "fig7-delay-" + program : std::string("fig7-delay"));
    delay_figure(c, base.string(), figure_style(options.figure));
    print_figure(base);
  }
  return kExitOk;
}

namespace {

struct EncounterPoint {
  double d = 0, phi = 0;
  EncounterResult fine, coarse;  // at dt and at 10 dt
};

// points.tsv: one line per finished point, in the order they finished.
constexpr const char* kPointsHeader =
    "d\tphi\tdelta_I\tdelta_I_10dt\tfinal_angle\tclosest\tt_end\n";

std::string point_line(const EncounterPoint& p) {
  std::string line;
  for (double v : {p.d, p.phi, p.fine.delta_i, p.coarse.delta_i, p.fine.final_angle, p.fine.closest,
                   p.fine.t_end}) {
    if (!line.empty()) line.push_back('\t');
    line += shortest_float_text(v);
  }
  line.push_back('\n');
  return line;
}

// The finished points of an earlier, interrupted run, by "d phi" text.
std::map<std::string, EncounterPoint> read_points(const fs::path& file) {
  std::map<std::string, EncounterPoint> done;
  std::string text = read_text(file);
  text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);  // a cut line
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    EncounterPoint p;
    std::string rest;
    if (!(fields >> p.d >> p.phi >> p.fine.delta_i >> p.coarse.delta_i >> p.fine.final_angle >>
          p.fine.closest >> p.fine.t_end) ||
        (fields >> rest))
      continue;  // the header, or a damaged line
    p.fine.ok = p.coarse.ok = true;
    done[shortest_float_text(p.d) + " " + shortest_float_text(p.phi)] = p;
  }
  return done;
}

// Per d, the angle at which Delta I changes sign from negative to positive (linear between
// grid points); "none" when it does not.
std::string threshold_tsv(const std::vector<double>& ds, const std::vector<double>& phis,
                          const std::vector<EncounterPoint>& grid) {
  std::ostringstream out;
  out << "d\tphi_threshold\n";
  for (std::size_t i = 0; i < ds.size(); ++i) {
    out << shortest_float_text(ds[i]) << '\t';
    std::string found = "none";
    for (std::size_t j = 1; j < phis.size(); ++j) {
      const double a = grid[i * phis.size() + j - 1].fine.delta_i;
      const double b = grid[i * phis.size() + j].fine.delta_i;
      if (a <= 0 && b > 0) {
        const double f = a == b ? 0 : -a / (b - a);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3f", phis[j - 1] + f * (phis[j] - phis[j - 1]));
        found = buf;
        break;
      }
    }
    out << found << '\n';
  }
  return out.str();
}

}  // namespace

namespace {

// Every finished point in DIR's points files (another rank's or shard's are in theirs), by
// "d phi" text.
std::map<std::string, EncounterPoint> finished_points(const fs::path& dir) {
  std::map<std::string, EncounterPoint> done;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("points", 0) == 0 && e.path().extension() == ".tsv")
      for (auto& [key, p] : read_points(e.path())) done.emplace(key, p);
  }
  return done;
}

std::string point_key(double d, double phi) {
  return shortest_float_text(d) + " " + shortest_float_text(phi);
}

// The points to run on this process's threads, each appended to `points_file` once done.
struct EncounterRun {
  SimConfig fine, coarse;  // the scene's integrator.dt, and 10 dt
  EncounterSetup shape;
  std::vector<EncounterPoint>& grid;
  std::vector<std::size_t> todo;  // into grid
  fs::path points_file;
  int jobs = 1;
  bool quiet = false;
  std::string label;  // the share's, for messages
};

// Runs `run.todo`, `run.jobs` points at a time; returns an exit code (130 after a stop, with a
// line saying how many are complete).
int run_encounter_points(EncounterRun& run) {
  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // the points file, the count, the first error
  std::size_t finished = 0;
  std::string error;
  int error_code = kExitNonFinite;
  const auto begin = std::chrono::steady_clock::now();
  auto keep_going = [&] { return !stop_requested(); };
  auto work = [&] {
    for (std::size_t k; (k = next++) < run.todo.size();) {
      EncounterPoint& p = run.grid[run.todo[k]];
      EncounterSetup g = run.shape;
      g.d = p.d;
      g.phi = p.phi;
      p.fine = run_encounter(encounter_config(run.fine, g), g.stop_distance, keep_going);
      if (p.fine.ok)
        p.coarse = run_encounter(encounter_config(run.coarse, g), g.stop_distance, keep_going);
      const std::lock_guard<std::mutex> lock(mutex);
      const EncounterResult& bad = p.fine.ok ? p.coarse : p.fine;
      if (!bad.ok) {
        if (bad.error != "stopped" && error.empty())
          error = "d = " + shortest_float_text(p.d) + " m, phi = " + shortest_float_text(p.phi) +
                  (p.fine.ok ? " at 10 dt: " : ": ") + bad.error;
        return;
      }
      std::ofstream out(run.points_file, std::ios::app);
      out << point_line(p);
      out.flush();
      if (!out) {
        if (error.empty()) {
          error = run.points_file.string() + ": cannot write";
          error_code = kExitFailure;
        }
        return;
      }
      ++finished;
      if (!run.quiet)
        std::cerr
            << "encounter" << run.label << ": " << finished << "/" << run.todo.size() << " points ("
            << static_cast<int>(
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count())
            << " s)\n";
    }
  };
  std::vector<std::thread> workers;
  for (int j = 0; j < std::min<int>(run.jobs, static_cast<int>(run.todo.size())); ++j)
    workers.emplace_back(work);
  for (std::thread& t : workers) t.join();
  if (!error.empty()) {
    std::cerr << "floc: the encounter stopped" << run.label << ": " << error << "\n";
    return error_code;
  }
  if (finished < run.todo.size()) {
    std::cerr << "floc: the encounter stopped" << run.label << " with " << finished << " of "
              << run.todo.size() << " points complete; the same command goes on from there\n";
    return kExitInterrupted;
  }
  return kExitOk;
}

// encounter.tsv, threshold.tsv, encounter.json and the figure of a complete grid.
void write_encounter(const fs::path& dir, const Scene& scene, const std::vector<double>& ds,
                     const std::vector<double>& phis, const std::vector<EncounterPoint>& grid,
                     const FigureStyle& style, bool quiet) {
  std::ostringstream table;
  table << kPointsHeader;
  double worst = -1, worst_d = 0, worst_phi = 0, smallest = HUGE_VAL;
  for (const EncounterPoint& p : grid) {
    table << point_line(p);
    const double diff = std::abs(p.fine.delta_i - p.coarse.delta_i);
    if (diff > worst) {
      worst = diff;
      worst_d = p.d;
      worst_phi = p.phi;
    }
    smallest = std::min(smallest, std::abs(p.fine.delta_i));
  }
  nlohmann::ordered_json summary;
  summary["dt"] = scene.sim.integrator.dt;
  summary["points"] = grid.size();
  summary["max_abs_delta_I_difference_dt_vs_10dt"] = worst;
  summary["at"] = {{"d", worst_d}, {"phi", worst_phi}};
  summary["min_abs_delta_I"] = smallest;
  write_file_atomic((dir / "encounter.tsv").string(), table.str());
  write_file_atomic((dir / "threshold.tsv").string(), threshold_tsv(ds, phis, grid));
  write_file_atomic((dir / "encounter.json").string(), summary.dump(2) + "\n");
  std::vector<double> delta_i;
  for (const EncounterPoint& p : grid) delta_i.push_back(p.fine.delta_i);
  encounter_figure(ds, phis, delta_i, (dir / "fig3-encounter").string(), style);
  std::cout << (dir / "encounter.tsv").string() << "\n"
            << (dir / "threshold.tsv").string() << "\n"
            << (dir / "encounter.json").string() << "\n";
  print_figure(dir / "fig3-encounter");
  if (!quiet)
    std::cerr << "encounter: largest |Delta I(dt) - Delta I(10 dt)| = "
              << shortest_float_text(worst) << " (d = " << shortest_float_text(worst_d)
              << " m, phi = " << shortest_float_text(worst_phi)
              << "); smallest |Delta I| = " << shortest_float_text(smallest) << "\n";
}

}  // namespace

int encounter_command(const EncounterOptions& options) {
  std::vector<std::string> sets = options.sets;
  if (options.quick) sets.push_back("integrator.dt=1e-4");
  const Scene scene = load_scene(options.scene_path, sets);
  const std::vector<double> ds = !options.d.empty() ? sorted_unique(options.d)
                                 : options.quick    ? std::vector<double>{0.5, 1, 2}
                                                    : std::vector<double>{0.25, 0.5, 1, 1.5, 2, 3};
  std::vector<double> phis = sorted_unique(options.phi);
  if (phis.empty())
    for (int a = options.quick ? 20 : 10; a < 180; a += options.quick ? 20 : 10) phis.push_back(a);
  const EncounterSetup shape;
  SimConfig coarse_base = scene.sim;
  coarse_base.integrator.dt *= 10;
  for (double d : ds)  // every point a valid configuration, before anything runs
    for (double phi : phis) {
      EncounterSetup g = shape;
      g.d = d;
      g.phi = phi;
      try {
        encounter_config(scene.sim, g);
        encounter_config(coarse_base, g);
      } catch (const std::invalid_argument& e) {
        throw SceneError(std::string("encounter at d = ") + shortest_float_text(d) +
                         " m, phi = " + shortest_float_text(phi) + ": " + e.what());
      }
    }
  const fs::path dir = claim_experiment_dir(
      options.job.out_dir, scene, "encounter",
      spec_text(options.scene_path, "d =" + values_text(ds) + "\nphi =" + values_text(phis), sets));

  // Each process keeps its finished points in its own file: points.tsv, or
  // points-K-of-N.tsv for a share; all of them count as done.
  const Share share = experiment_share(options.share.shard, options.share.merge);
  std::vector<EncounterPoint> grid;
  EncounterRun run{
      scene.sim,         coarse_base,  shape, grid, {}, {}, jobs_or_default(options.jobs),
      options.job.quiet, share.label()};
  run.points_file = dir / (share.count == 1 ? std::string("points.tsv")
                                            : "points-" + std::to_string(share.index + 1) + "-of-" +
                                                  std::to_string(share.count) + ".tsv");
  std::map<std::string, EncounterPoint> done = finished_points(dir);
  for (double d : ds)
    for (double phi : phis) {
      const auto it = done.find(point_key(d, phi));
      if (it == done.end() && share.mine(grid.size()) && !share.merge_only)
        run.todo.push_back(grid.size());
      grid.push_back(it != done.end() ? it->second : EncounterPoint{d, phi, {}, {}});
    }
  int code = kExitOk;
  if (!share.merge_only) {  // the header and this file's points (not a line cut short)
    std::string kept = kPointsHeader;
    for (const auto& [key, p] : read_points(run.points_file)) kept += point_line(p);
    write_file_atomic(run.points_file.string(), kept);
    install_stop_handlers();
    if (!options.job.quiet)
      std::cerr << "encounter" << share.label() << ": " << run.todo.size() << " of " << grid.size()
                << " points to run, " << run.jobs
                << " at a time, dt = " << shortest_float_text(scene.sim.integrator.dt)
                << " and 10 dt\n";
    code = run_encounter_points(run);
  }
  code = all_ranks_done(code);
  if (code != kExitOk) return code;
  if (!share.merges()) {
    if (!options.job.quiet && !share.mpi)
      std::cerr << "encounter" << share.label() << ": its points are complete; once every "
                << "shard's are: the same command with --merge (without --shard)\n";
    return kExitOk;
  }
  done = finished_points(dir);
  std::size_t missing = 0;
  for (EncounterPoint& p : grid) {
    const auto it = done.find(point_key(p.d, p.phi));
    if (it == done.end())
      ++missing;
    else
      p = it->second;
  }
  if (missing > 0)
    throw OutputError(std::to_string(missing) + " of " + std::to_string(grid.size()) +
                      " encounter points in " + dir.string() +
                      " are not complete: run every shard (or the whole grid) before --merge");
  write_encounter(dir, scene, ds, phis, grid, figure_style(options.figure), options.job.quiet);
  return kExitOk;
}

namespace {

// A TSV with a header line: its columns by name (numbers; "none" and the like as NaN).
std::map<std::string, std::vector<double>> read_columns(const fs::path& file) {
  std::istringstream in(read_text(file));
  std::string line;
  std::vector<std::string> names;
  if (std::getline(in, line)) {
    std::istringstream h(line);
    for (std::string name; std::getline(h, name, '\t');) names.push_back(name);
  }
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string cell;
    for (std::size_t k = 0; k < names.size() && std::getline(f, cell, '\t'); ++k)
      columns[names[k]].push_back(std::strtod(cell.c_str(), nullptr));
  }
  return columns;
}

}  // namespace

int structure_command(const StructureOptions& options) {
  std::vector<std::string> sets = options.sets;
  Scene scene = load_scene(options.scene_path, sets);
  if (options.quick) {
    if (scene.sim.start.equilibration > 2000) sets.push_back("start.equilibration=2000.0");
    if (scene.run.duration > 2000) sets.push_back("run.duration=2000.0");
    scene = load_scene(options.scene_path, sets);
  }
  check_fits_in_memory(scene, false);
  const fs::path dir = claim_experiment_dir(options.job.out_dir, scene, "structure",
                                            spec_text(options.scene_path, "", sets));
  const RunSpec run =
      base_run(options.scene_path, sets).with("run", {{"output.structure", "true"}});
  const Share share = experiment_share(options.share.shard, options.share.merge);
  bool merge_here = false;
  if (const int code = run_share(dir, {run}, share, 1, options.job.quiet,
                                 "structure of " + scene.name, merge_here);
      code != kExitOk || !merge_here)
    return code;

  auto t = read_columns(dir / "run" / "structure.tsv");
  auto gr = read_columns(dir / "run" / "gr.tsv");
  if (t["t"].empty() || gr["r"].empty())
    throw OutputError((dir / "run").string() + ": structure.tsv or gr.tsv is empty");
  const std::vector<LabelledSeries> curves{{"E (polar order)", t["t"], t["E"], {}, false},
                                           {"S (nematic order)", t["t"], t["nematic"], {}, true},
                                           {"q6 (bond order)", t["t"], t["q6"], {}, false},
                                           {"q4 (bond order)", t["t"], t["q4"], {}, true}};
  structure_figure(curves, "Structure of the flock: " + scene.name,
                   (dir / "fig-structure").string(), figure_style(options.figure));
  pair_distribution_figure(gr["r"], gr["g"], "Pair distribution at the end: " + scene.name,
                           (dir / "fig-gr").string(), figure_style(options.figure));
  // The last state's bond order beside the crystals' (12 neighbours; Lechner and Dellago
  // 2008) and an ideal gas's (measured, tests/experiment/structure_test.cpp's gas).
  struct Reference {
    const char* name;
    double q4, q6;
  };
  const Reference refs[] = {
      {"fcc", 0.19094, 0.57452}, {"hcp", 0.09722, 0.48476}, {"icosahedral", 0.0, 0.66332}};
  const double q4 = t["q4"].back(), q6 = t["q6"].back();
  nlohmann::ordered_json json;
  json["t"] = t["t"].back();
  json["E"] = t["E"].back();
  json["q4"] = q4;
  json["q6"] = q6;
  json["nn_mean"] = t["nn_mean"].back();
  json["nn_std"] = t["nn_std"].back();
  json["references"] = nlohmann::ordered_json::object();
  const Reference* nearest = &refs[0];
  for (const Reference& r : refs) {
    json["references"][r.name] = {r.q4, r.q6};
    if (std::hypot(q4 - r.q4, q6 - r.q6) < std::hypot(q4 - nearest->q4, q6 - nearest->q6))
      nearest = &r;
  }
  // A crystal's q4, q6 are sharp; thermal ones stay within a few hundredths of them.
  const double distance = std::hypot(q4 - nearest->q4, q6 - nearest->q6);
  json["nearest"] = nearest->name;
  json["distance"] = distance;
  json["crystal"] = distance <= 0.05 ? nearest->name : "none";
  write_file_atomic((dir / "structure.json").string(), json.dump(2) + "\n");
  std::cout << (dir / "run" / "structure.tsv").string() << "\n"
            << (dir / "run" / "gr.tsv").string() << "\n"
            << (dir / "structure.json").string() << "\n";
  print_figure(dir / "fig-structure");
  print_figure(dir / "fig-gr");
  return kExitOk;
}

}  // namespace floc
