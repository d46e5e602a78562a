#include "app/experiment_command.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "app/output.h"
#include "app/signals.h"
#include "experiment/ensemble.h"
#include "scene/scene.h"

namespace floc {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool complete(const fs::path& run) {
  return fs::exists(run / "efficiency.tsv") &&
         read_text(run / "run.json").find("\"status\": \"complete\"") != std::string::npos;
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

}  // namespace

int ensemble_command(const EnsembleOptions& options) {
  std::vector<std::string> sets = options.sets;
  Scene scene = load_scene(options.scene_path, sets);
  if (options.quick && scene.run.duration > 2000) {
    sets.push_back("run.duration=2000.0");
    scene = load_scene(options.scene_path, sets);
  }
  check_fits_in_memory(scene, false);
  const int seeds = options.seeds > 0 ? options.seeds : options.quick ? 8 : 30;
  const int jobs = options.jobs > 0
                       ? options.jobs
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const fs::path dir = options.job.out_dir.empty() ? fs::path("out") / (scene.name + "-ensemble")
                                                   : fs::path(options.job.out_dir);
  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec) throw OutputError(dir.string() + ": cannot create the directory: " + ec.message());
  // The ensemble's own record: the same command goes on with it; another is refused.
  std::ostringstream spec;
  spec << "scene = " << fs::absolute(options.scene_path).string()
       << "\nseeds = " << options.first_seed << " .. "
       << options.first_seed + static_cast<std::uint64_t>(seeds) - 1 << "\n";
  for (const std::string& s : sets) spec << "set = " << s << "\n";
  const fs::path spec_file = dir / "ensemble.spec";
  if (fs::exists(spec_file) && read_text(spec_file) != spec.str())
    throw OutputError(dir.string() + " holds another ensemble (" + spec_file.string() +
                      "); use another -o DIR");
  write_file_atomic(spec_file.string(), spec.str());

  char exe[4096];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len <= 0) throw std::runtime_error("cannot find the floc executable (/proc/self/exe)");
  exe[len] = '\0';

  install_stop_handlers();
  struct Run {
    std::uint64_t seed;
    fs::path dir;
  };
  std::vector<Run> todo;
  int done = 0;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(k);
    const fs::path run = dir / "runs" / ("seed-" + std::to_string(seed));
    if (complete(run))
      ++done;
    else
      todo.push_back({seed, run});
  }
  const auto begin = std::chrono::steady_clock::now();
  if (!options.job.quiet)
    std::cerr << "ensemble: " << seeds << " runs of " << scene.name << " (" << done
              << " done before), " << jobs << " at a time\n";
  std::map<pid_t, Run> running;
  std::size_t next = 0;
  std::string failure;
  int failure_code = 0;
  bool forwarded = false;
  while ((next < todo.size() && failure.empty() && !stop_requested()) || !running.empty()) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < todo.size() &&
           failure.empty() && !stop_requested()) {
      const Run& r = todo[next++];
      std::vector<std::string> args{exe, "run"};
      if (fs::exists(r.dir / "checkpoint.floc")) {
        args.insert(args.end(), {"--resume", r.dir.string()});
      } else {
        fs::remove_all(r.dir);
        args.insert(args.end(), {options.scene_path, "-o", r.dir.string(), "--threads", "1",
                                 "--set", "start.seed=" + std::to_string(r.seed)});
        for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
      }
      args.push_back("-q");
      running[spawn(args, dir / "runs" / ("seed-" + std::to_string(r.seed) + ".log"))] = r;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (stop_requested() && !forwarded) {  // pass it on: each run checkpoints and stops
      for (const auto& [p, r] : running) kill(p, SIGINT);
      forwarded = true;
    }
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Run r = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 0) {
      ++done;
      if (!options.job.quiet) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        std::cerr << "ensemble: " << done << "/" << seeds << " runs done (" << static_cast<int>(s)
                  << " s)\n";
      }
    } else if (code != kExitInterrupted && code != 128 + SIGINT && failure.empty()) {
      failure = "seed " + std::to_string(r.seed) + ": " +
                last_line(dir / "runs" / ("seed-" + std::to_string(r.seed) + ".log"));
      failure_code = code;
      for (const auto& [p, other] : running) kill(p, SIGINT);
    }
  }
  if (!failure.empty()) {
    std::cerr << "floc: the ensemble stopped: " << failure << "\n";
    return failure_code == kExitBadInput || failure_code == kExitNonFinite ? failure_code
                                                                           : kExitFailure;
  }
  if (done < seeds) {
    std::cerr << "floc: the ensemble stopped with " << done << " of " << seeds
              << " runs complete; the same command goes on from there\n";
    return kExitInterrupted;
  }
  std::vector<EfficiencySeries> series;
  for (int k = 0; k < seeds; ++k)
    series.push_back(read_efficiency_tsv(
        (dir / "runs" /
         ("seed-" + std::to_string(options.first_seed + static_cast<std::uint64_t>(k))) /
         "efficiency.tsv")
            .string()));
  const EnsembleStats stats = ensemble_stats(series);
  write_file_atomic((dir / "ensemble.tsv").string(), ensemble_tsv(stats, scene.sim.model.agents));
  write_file_atomic((dir / "histogram.tsv").string(), histogram_tsv(stats));
  std::cout << (dir / "ensemble.tsv").string() << "\n"
            << (dir / "histogram.tsv").string() << "\n"
            << (dir / "runs").string() << "/seed-*/\n";
  return kExitOk;
}

}  // namespace floc
