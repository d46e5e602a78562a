#include "app/cli.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <utility>
#include <vector>

#include "app/commands.h"
#include "app/compare_command.h"
#include "app/experiment_command.h"
#include "app/serve_command.h"
#include "io/checkpoint.h"
#include "io/trajectory.h"
#include "pipeline/output.h"
#include "pipeline/progress.h"
#include "pipeline/run_info.h"
#include "render/data_dir.h"
#include "render/egl_context.h"
#include "scene/scene.h"
#include "serve/addresses.h"
#include "sim/simd.h"
#include "sim/simulation.h"

namespace floc {

namespace {

struct Common {
  std::string scene_path;
  std::vector<std::string> sets;
  JobOptions job;
};

// " (did you mean X?)" for the nearest of `names` to `word`, when it is near enough.
std::string suggestion(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < distance) {
      distance = d;
      best = n;
    }
  }
  return best.empty() ? "" : " (did you mean " + best + "?)";
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A number in [lo, hi] (`unit` after it, e.g. "s"; "" for a count), and a message in floc's
// words otherwise (CLI11's Range prints "not in range 0.000000 to 1000000000000.000000").
CLI::Validator within(double lo, double hi, const std::string& unit, bool integer = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool whole = !integer || v == std::floor(v);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi || !whole) {
          char range[96];
          std::snprintf(range, sizeof range, "%g to %g", lo, hi);
          return "got " + text + " (allowed: " + (integer ? "a whole number " : "") + range +
                 (unit.empty() ? "" : " " + unit) + ")";
        }
        return {};
      },
      "");
}

// floc's shipped scenes: the source tree's scenes/, or share/floc/scenes of an installed floc
// (FLOC_SCENE_DIR overrides).
std::string shipped_scenes() {
  return data_directory("scenes", "FLOC_SCENE_DIR", FLOC_SCENE_DIR);
}

// A scene named that is not a file here, given without a folder ("fig2", "fig2.toml"), is
// the shipped scene of that name when there is one; floc says which file it used.
CLI::Validator find_scene() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        std::error_code ec;
        if (path.empty() || std::filesystem::exists(path, ec) ||
            path.find('/') != std::string::npos)
          return {};
        const std::string name =
            path.size() > 5 && path.substr(path.size() - 5) == ".toml" ? path : path + ".toml";
        const std::string shipped = shipped_scenes() + "/" + name;
        if (std::filesystem::is_regular_file(shipped, ec)) {
          std::cerr << "floc: " << path << " is not a file here: using the shipped scene "
                    << shipped << "\n";
          path = shipped;
        }
        return {};
      },
      "");
}

void add_common(CLI::App* cmd, Common& c, bool scene_required = true) {
  auto* scene = cmd->add_option("scene", c.scene_path,
                                "scene file (TOML), or the name of a shipped one (floc scenes)")
                    ->transform(find_scene());
  if (scene_required) scene->required();
  cmd->add_option("-o,--out", c.job.out_dir, "output directory (default: out/<scene name>)");
  cmd->add_option("--set", c.sets, "override a scene key, e.g. --set model.noise=50")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);  // one value per --set: a scene path after it stays positional
  cmd->add_flag("--force", c.job.force, "write into an existing non-empty output directory");
  cmd->add_flag("-q,--quiet", c.job.quiet, "no progress on stderr");
  cmd->add_option("--threads", c.job.threads, "threads for the simulation (default: all cores)")
      ->check(within(1, 1024, "", true));
  cmd->add_option_function<std::string>(
         "--progress-file", [](const std::string& path) { Progress::mirror_to(path); },
         "keep FILE up to date with the progress as one JSON object (phase, fraction, "
         "elapsed_s, eta_s), even with -q; the experiments read their runs' files")
      ->type_name("FILE");
}

// A finite number > 0 of `unit`, and a message saying so otherwise (CLI11's PositiveNumber
// would print the range of a double).
CLI::Validator positive(const std::string& unit) {
  return CLI::Validator(
      [unit](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v <= 0)
          return "got " + text + " (allowed: a number > 0 of " + unit + ")";
        return {};
      },
      "");
}

// --size WxH: the format, and each side as render.width / render.height allow it.
std::string size_problem(const std::string& size) {
  const auto x = size.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == size.size() ||
      size.find_first_not_of("0123456789x") != std::string::npos ||
      size.find('x', x + 1) != std::string::npos)
    return "got " + size + " (allowed: WIDTHxHEIGHT in pixels, e.g. 640x360)";
  try {
    (void)apply_changes(
        Scene{}, {{"render.width", size.substr(0, x)}, {"render.height", size.substr(x + 1)}},
        "--size", false);
  } catch (const SceneError& e) {
    const std::string what = e.what();
    const auto colon = what.find(": ");
    return "got " + size + ": " + (colon == std::string::npos ? what : what.substr(colon + 2));
  }
  return {};
}

// --figure-size: WxH in points, each 100 to 5000.
std::string figure_size_problem(const std::string& size) {
  const auto x = size.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == size.size() ||
      size.find_first_not_of("0123456789.x") != std::string::npos ||
      size.find('x', x + 1) != std::string::npos)
    return "got " + size + " (allowed: WIDTHxHEIGHT in pt, 1/72 in, e.g. 480x330)";
  const double w = std::atof(size.substr(0, x).c_str()), h = std::atof(size.substr(x + 1).c_str());
  if (!(w >= 100 && w <= 5000 && h >= 100 && h <= 5000))
    return "got " + size + " (allowed: each side 100 to 5000 pt)";
  return {};
}

// A check of an option's value by a function that says what is wrong ("" when nothing).
CLI::Validator problem_check(std::string (*problem)(const std::string&)) {
  return CLI::Validator([problem](std::string& text) { return problem(text); }, "");
}

// An experiment's scene: the one given, else its own from floc's scenes/ (the source tree's,
// or share/floc/scenes of an installed floc; FLOC_SCENE_DIR overrides).
std::string experiment_scene(const std::string& given, const char* own) {
  if (!given.empty()) return given;
  return shipped_scenes() + "/" + own;
}

// The options every experiment has: how many runs, how many at once, the quick version.
void add_share_options(CLI::App* cmd, ShareOptions& share) {
  cmd->add_option("--shard", share.shard,
                  "run only share K of N of the runs (K/N, 1 <= K <= N: a Slurm job array); "
                  "--merge writes the tables once every shard is done")
      ->type_name("K/N");
  cmd->add_flag("--merge", share.merge,
                "run nothing: write the tables and figures from the complete runs of every "
                "shard");
}

void add_runs_options(CLI::App* cmd, int& seeds, int& jobs, bool& quick, ShareOptions& share,
                      const std::string& seeds_doc, const std::string& quick_doc) {
  cmd->add_option("--seeds", seeds, seeds_doc)->check(within(1, 100000, "", true));
  cmd->add_option("--jobs", jobs, "runs at once (default: one per core)")
      ->check(within(1, 1024, "", true));
  cmd->add_flag("--quick", quick, quick_doc);
  add_share_options(cmd, share);
}

// An experiment's exit: MPI ended where it was started (after an error the process exits
// without, and mpirun stops the other ranks).
int finish_cluster(int code) {
  end_cluster();
  return code;
}

// Every error ends as one line on stderr and an exit code.
int report(const std::exception& e, int code) {
  std::cerr << "floc: " << e.what() << "\n";
  return code;
}

// A subcommand: what its options parse into, and what it does once they are parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> action;
  bool simulates = false;  // checks FLOC_SIMD before anything starts
};

// Each register_* adds one subcommand to `parent` and returns it with its action; the options
// it parses live in a shared state that the action holds.

Command register_run(CLI::App& parent) {
  struct State {
    Common args;
    std::string resume;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand("run", "simulate a scene: efficiency.tsv and run.json");
  add_common(cmd, st->args, false);
  cmd->add_option("--resume", st->resume,
                  "go on with the stopped job in DIR from its checkpoint.floc (no scene then)")
      ->type_name("DIR");
  return {
      cmd,
      [st] {
        const Common& a = st->args;
        if (!st->resume.empty()) {
          if (!a.scene_path.empty() || !a.sets.empty() || !a.job.out_dir.empty())
            throw SceneError(
                "--resume DIR takes no scene, --set or -o: the job goes on as it was "
                "started, in DIR");
          return resume_command("run", st->resume, a.job, "");
        }
        if (a.scene_path.empty())
          throw SceneError("floc run needs a scene file, or --resume DIR (see floc run --help)");
        return run_command(load_scene(a.scene_path, a.sets), a.job);
      },
      true};
}

Command register_render(CLI::App& parent) {
  struct State {
    Common args;
    std::string egl_device, from, resume;
    double from_dt = 0;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand(
      "render", "simulate and record a scene: MP4 movie, PNG frames, still, efficiency.tsv");
  add_common(cmd, st->args, false);
  cmd->add_option("--resume", st->resume,
                  "go on with the stopped render in DIR from its checkpoint.floc (no scene "
                  "then): the movie keeps the frames already encoded")
      ->type_name("DIR");
  cmd->add_option("--from", st->from,
                  "film this trajectory (H5MD .h5, extended XYZ, LAMMPS dump) instead of "
                  "simulating; the scene then gives only camera, render, overlay and output keys")
      ->type_name("TRAJ");
  cmd->add_option("--dt", st->from_dt,
                  "with --from: seconds per step, for files that store steps but no times "
                  "(LAMMPS dumps; default 1)")
      ->check(positive("seconds per step"));
  cmd->add_option("--egl-device", st->egl_device,
                  "EGL device: auto, software, surfaceless, default, or an index "
                  "(default: $FLOC_EGL_DEVICE or auto)")
      ->check(problem_check(egl_device_problem));
  return {cmd,
          [st] {
            const Common& a = st->args;
            if (!st->resume.empty()) {
              if (!a.scene_path.empty() || !a.sets.empty() || !a.job.out_dir.empty() ||
                  !st->from.empty())
                throw SceneError(
                    "--resume DIR takes no scene, --set, -o or --from: the job goes on as "
                    "it was started, in DIR");
              return resume_command("render", st->resume, a.job, st->egl_device);
            }
            if (a.scene_path.empty() && st->from.empty())
              throw SceneError(
                  "floc render needs a scene file, or --from TRAJ (see floc render --help)");
            if (st->from_dt > 0 && st->from.empty())
              throw SceneError("--dt applies only with --from TRAJ");
            const bool film = !st->from.empty();
            const Scene scene = a.scene_path.empty() ? parse_scene("", st->from, a.sets, film)
                                                     : load_scene(a.scene_path, a.sets, film);
            return render_command(scene, RenderOptions{a.job, st->egl_device, st->from, st->from_dt,
                                                       a.scene_path, a.sets});
          },
          true};
}

Command register_snapshot(CLI::App& parent) {
  struct State {
    Common args;
    SnapshotOptions snap;
    std::string size;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand(
      "snapshot", "render the one frame at simulated time T to a PNG (for snapshot tests)");
  add_common(cmd, st->args, false);
  cmd->get_option("-o")->description("the PNG to write (default: snapshot.png)");
  cmd->get_option("--force")->description("replace the PNG if it exists");
  cmd->add_option("--at", st->snap.at, "simulated time of the frame (s)")
      ->required()
      ->check(within(0, 1e12, "s"));
  cmd->add_option("--size", st->size, "frame size, e.g. 640x360 (sets render.width, render.height)")
      ->type_name("WxH")
      ->check(problem_check(size_problem));
  cmd->add_option("--from", st->snap.render.from, "render the frame from this trajectory")
      ->type_name("TRAJ");
  cmd->add_option("--dt", st->snap.render.from_dt, "with --from: seconds per step (LAMMPS)")
      ->check(positive("seconds per step"));
  cmd->add_option("--egl-device", st->snap.render.egl_device, "EGL device (see floc render)")
      ->check(problem_check(egl_device_problem));
  return {cmd,
          [st] {
            Common& a = st->args;
            SnapshotOptions& snap = st->snap;
            if (a.scene_path.empty() && snap.render.from.empty())
              throw SceneError("floc snapshot needs a scene file, or --from TRAJ");
            if (!st->size.empty()) {  // (checked by size_problem)
              const auto x = st->size.find('x');
              a.sets.push_back("render.width=" + st->size.substr(0, x));
              a.sets.push_back("render.height=" + st->size.substr(x + 1));
            }
            snap.out = a.job.out_dir.empty() ? "snapshot.png" : a.job.out_dir;
            snap.render.job = a.job;
            snap.render.scene_path = a.scene_path;
            snap.render.sets = a.sets;
            const bool film = !snap.render.from.empty();
            const Scene scene = a.scene_path.empty()
                                    ? parse_scene("", snap.render.from, a.sets, film)
                                    : load_scene(a.scene_path, a.sets, film);
            return snapshot_command(scene, snap);
          },
          true};
}

Command register_compare(CLI::App& parent) {
  struct State {
    std::string expected, actual;
    CompareOptions options;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand(
      "compare", "compare PNG images (two files, or two directories of them) within tolerances");
  cmd->add_option("expected", st->expected, "the expected (golden) image or directory")->required();
  cmd->add_option("actual", st->actual, "the image or directory to check")->required();
  cmd->add_option("--max-diff", st->options.max_diff,
                  "largest channel difference allowed (0-255); given alone, only it is checked "
                  "(neither: the images must be equal)")
      ->check(within(0, 255, "", true));
  cmd->add_option("--rms", st->options.rms,
                  "largest RMS channel difference allowed; given alone, only it is checked")
      ->check(within(0, 255, ""));
  cmd->add_option("--diff", st->options.diff, "files: write the difference image here");
  cmd->add_option("--report", st->options.report,
                  "directories: where report.html and the diff images go "
                  "(default: ACTUAL/compare-report)");
  return {cmd, [st] { return compare_command(st->expected, st->actual, st->options); }};
}

Command register_scene(CLI::App& parent) {
  auto st = std::make_shared<Common>();
  CLI::App* cmd = parent.add_subcommand(
      "scene", "print the resolved scene (every key with its value) as TOML that floc reads");
  cmd->add_option("scene", st->scene_path,
                  "scene file (TOML), or the name of a shipped one (floc scenes)")
      ->required()
      ->transform(find_scene());
  cmd->add_option("--set", st->sets, "override a scene key, e.g. --set model.noise=50")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  return {cmd, [st] {
            std::cout << resolved_toml(load_scene(st->scene_path, st->sets)) << "\n";
            return int{kExitOk};
          }};
}

Command register_keys(CLI::App& parent) {
  struct State {
    std::string prefix;
    bool live = false;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand(
      "keys",
      "list the scene keys with their defaults and ranges; (live) marks those that can "
      "change during a run");
  cmd->add_option("prefix", st->prefix,
                  "only this section (e.g. render) or the keys that start so (e.g. model.no)");
  cmd->add_flag("--live", st->live, "only the keys that can change during a run");
  return {cmd, [st] {
            const std::string text = describe_keys(st->prefix, st->live);
            if (text.empty()) {
              std::vector<std::string> names = scene_key_names();
              const std::vector<std::string> sections = key_sections();
              names.insert(names.end(), sections.begin(), sections.end());
              throw SceneError(
                  "no scene key starts with " + st->prefix + suggestion(st->prefix, names) +
                  " (allowed: a section: " + joined(sections) + ", or the start of a key)");
            }
            std::cout << text;
            return int{kExitOk};
          }};
}

Command register_scenes(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "scenes", "list the shipped scenes (any command takes one by name, e.g. floc run fig2)");
  return {cmd, [] {
            const std::string dir = shipped_scenes();
            std::vector<std::filesystem::path> files;
            std::error_code ec;
            for (const auto& e : std::filesystem::directory_iterator(dir, ec))
              if (e.path().extension() == ".toml") files.push_back(e.path());
            if (ec) throw OutputError(dir + ": cannot list the shipped scenes: " + ec.message());
            std::sort(files.begin(), files.end());
            std::cout << "# " << dir << "\n";
            for (const auto& f : files) {
              std::ifstream in(f);
              std::string first;
              std::getline(in, first);
              if (first.rfind("# ", 0) == 0) first = first.substr(2);
              const std::string name = f.stem().string();
              std::cout << name << std::string(name.size() < 24 ? 24 - name.size() : 1, ' ')
                        << first << "\n";
            }
            return int{kExitOk};
          }};
}

// The options of a command ("--out -o --set ..."), for the completion script.
std::string option_words(const CLI::App* cmd) {
  std::string words;
  for (const CLI::Option* o : cmd->get_options()) {
    for (const std::string& n : o->get_lnames()) words += " --" + n;
    for (const std::string& n : o->get_snames()) words += " -" + n;
  }
  return words.empty() ? words : words.substr(1);
}

// `floc completion bash`: a bash completion script made from the command line's own
// commands and options and the scene keys (for --set), so it never falls behind them.
std::string bash_completion(CLI::App& app) {
  std::string keys;
  for (const std::string& k : scene_key_names()) keys += " " + k + "=";
  std::string out =
      "# bash completion for floc, made by `floc completion bash`: commands, options, scene\n"
      "# keys after --set, scene files\n"
      "_floc() {\n"
      "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" prev=\"${COMP_WORDS[COMP_CWORD-1]}\"\n"
      "  local cmd=\"\" sub=\"\" words=\"\" i\n"
      "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
      "    case \"${COMP_WORDS[i]}\" in\n"
      "      -*) ;;\n"
      "      *) if [ -z \"$cmd\" ]; then cmd=\"${COMP_WORDS[i]}\";\n"
      "         elif [ \"$cmd\" = experiment ] && [ -z \"$sub\" ]; then sub=\"${COMP_WORDS[i]}\"; "
      "fi ;;\n"
      "    esac\n"
      "  done\n"
      "  if [ \"$prev\" = --set ]; then\n"
      "    COMPREPLY=($(compgen -W \"" +
      keys.substr(1) +
      "\" -- \"$cur\"))\n"
      "    compopt -o nospace 2>/dev/null\n"
      "    return\n"
      "  fi\n"
      "  case \"$cmd\" in\n";
  std::string commands;
  for (CLI::App* cmd : app.get_subcommands([](CLI::App*) { return true; })) {
    commands += " " + cmd->get_name();
    const auto subs = cmd->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) {
      out += "    " + cmd->get_name() + ") words=\"" + option_words(cmd) + "\" ;;\n";
      continue;
    }
    std::string names, cases;
    for (CLI::App* s : subs) {
      names += " " + s->get_name();
      cases += "        " + s->get_name() + ") words=\"" + option_words(s) + "\" ;;\n";
    }
    out += "    " + cmd->get_name() +
           ")\n      case \"$sub\" in\n        \"\")\n          COMPREPLY=($(compgen -W \"" +
           names.substr(1) + "\" -- \"$cur\"))\n          return ;;\n" + cases + "      esac ;;\n";
  }
  out += "    \"\")\n      COMPREPLY=($(compgen -W \"" + commands.substr(1) + " " +
         option_words(&app) +
         "\" -- \"$cur\"))\n      return ;;\n"
         "  esac\n"
         "  if [[ \"$cur\" == -* ]]; then\n"
         "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
         "  else\n"
         "    COMPREPLY=($(compgen -f -X '!*.toml' -- \"$cur\") $(compgen -d -- \"$cur\"))\n"
         "  fi\n"
         "}\n"
         "complete -F _floc floc\n";
  return out;
}

Command register_completion(CLI::App& parent) {
  auto shell = std::make_shared<std::string>();
  CLI::App* cmd = parent.add_subcommand(
      "completion",
      "print the shell completion script: floc completion bash (installed with "
      "floc into bash-completion's folder)");
  cmd->add_option("shell", *shell, "the shell (allowed: bash)")
      ->required()
      ->check(CLI::IsMember({"bash"}));
  CLI::App* root = &parent;
  // The action holds `shell`, the option's value, so that it lives as long as the option.
  return {cmd, [root, shell] {
            if (*shell == "bash") std::cout << bash_completion(*root);
            return int{kExitOk};
          }};
}

Command register_serve(CLI::App& parent) {
  struct State {
    Common args;
    ServeOptions options;
  };
  auto st = std::make_shared<State>();
  CLI::App* cmd = parent.add_subcommand(
      "serve", "the scene live in a browser: steer noise, delay, speed, camera as it runs");
  add_common(cmd, st->args);
  cmd->get_option("-o")->description("where recordings go (default: out/<scene name>)");
  cmd->add_option("--port", st->options.port, "TCP port (default 8080; 0: any free one)")
      ->check(within(0, 65535, "", true));
  ServeOptions& o = st->options;
  cmd->add_option("--bind", o.bind,
                  "address to listen on (default 127.0.0.1, with ::1 beside it where there is "
                  "IPv6: this machine only; 0.0.0.0 or another address serves the network, "
                  "unencrypted)")
      ->type_name("ADDRESS")
      ->check(problem_check(bind_problem));
  cmd->add_option("--host", o.host_names,
                  "also accept requests that name this server NAME (a reverse proxy's name; "
                  "the addresses listened on are always accepted)")
      ->type_name("NAME")
      ->check(problem_check(host_name_problem));
  cmd->add_option("--egl-device", o.egl_device,
                  "EGL device: auto, software, surfaceless, default, or an index (see floc "
                  "render)")
      ->type_name("DEVICE")
      ->check(problem_check(egl_device_problem));
  cmd->add_option("--url-file", o.url_file,
                  "also write the URL (with its token) here, readable by this user only");
  cmd->add_option("--max-recording-minutes", o.max_recording_minutes,
                  "a recording ends by itself once its movie is this long (default 60)")
      ->type_name("MINUTES")
      ->check(positive("minutes"));
  cmd->add_option("--max-recording-mb", o.max_recording_mb,
                  "a recording ends by itself once its file holds this many MiB (default 2048)")
      ->type_name("MIB")
      ->check(positive("MiB"));
  return {cmd,
          [st] {
            st->options.job = st->args.job;
            st->options.job.force = true;  // recordings are added beside what is there
            const Scene scene = load_scene(st->args.scene_path, st->args.sets);
            if (st->args.job.threads > 0) apply_threads(st->args.job.threads);
            return serve_command(scene, st->options);
          },
          true};
}

// The experiments: each with its own scene from floc's scenes/ when none is given.
template <class Options>
Command experiment_command(CLI::App* cmd, const char* own_scene, const char* default_out,
                           std::shared_ptr<std::pair<Common, Options>> st,
                           int (*run)(const Options&)) {
  add_common(cmd, st->first, false);
  // An experiment's runs take one thread each (--jobs sets how many at once), and it resumes
  // in its own directory or refuses another's: --threads and --force would do nothing, so
  // they are not offered, and given they say what to use instead.
  CLI::Option* threads = cmd->get_option("--threads");
  CLI::Option* force = cmd->get_option("--force");
  threads->group("");
  force->group("");
  cmd->get_option("scene")->description(std::string("scene file (default: floc's scenes/") +
                                        own_scene + ")");
  cmd->get_option("-o")->description(std::string("output directory (default: ") + default_out +
                                     ")");
  // Every experiment's figures: size, resolution, title.
  auto size = std::make_shared<std::string>();
  cmd->add_option("--figure-size", *size, "the figures' size in pt, WxH (default 480x330)")
      ->check(problem_check(figure_size_problem));
  cmd->add_option("--dpi", st->second.figure.dpi, "the PNG figures' pixels per inch (default 216)")
      ->check(within(30, 1200, "pixels per inch"));
  cmd->add_option("--title", st->second.figure.title,
                  "one title for every figure (default: their own)");
  return {cmd, [st, own_scene, run, size, threads, force] {
            if (threads->count() > 0)
              throw SceneError(
                  "--threads does not apply to an experiment: each of its runs takes one thread "
                  "(allowed: --jobs N, how many runs at once)");
            if (force->count() > 0)
              throw SceneError(
                  "--force does not apply to an experiment: it resumes in its own directory and "
                  "refuses another's (allowed: a new -o DIR)");
            Options& o = st->second;
            if (!size->empty()) {  // (checked by figure_size_problem)
              const auto x = size->find('x');
              o.figure.width = std::atof(size->substr(0, x).c_str());
              o.figure.height = std::atof(size->substr(x + 1).c_str());
            }
            o.job = st->first.job;
            o.scene_path = experiment_scene(st->first.scene_path, own_scene);
            o.sets = st->first.sets;
            return finish_cluster(run(o));
          }};
}

std::vector<Command> register_experiments(CLI::App& parent) {
  CLI::App* experiment =
      parent.add_subcommand("experiment", "the paper's experiments (see docs/experiments.md)");
  experiment->require_subcommand(1);
  std::vector<Command> out;

  auto ensemble = std::make_shared<std::pair<Common, EnsembleOptions>>();
  CLI::App* cmd = experiment->add_subcommand(
      "ensemble",
      "K seeds of a scene on every core: ensemble.tsv (mean, spread, Binder) and "
      "histogram.tsv of E(t) (Figs. 4, 5)");
  out.push_back(experiment_command(cmd, "fig4-ordering.toml", "out/<scene>-ensemble", ensemble,
                                   &ensemble_command));
  EnsembleOptions& e = ensemble->second;
  cmd->add_option("--first-seed", e.first_seed, "seeds S .. S+K-1 (default 1)");
  cmd->add_option("--agents", e.agents,
                  "one ensemble per N at the scene's density (model.box scaled as N^(1/3)), "
                  "e.g. --agents 100,200,400: Fig. 5's Binder inset for several N")
      ->delimiter(',')
      ->check(within(2, 1e7, "agents", true));
  add_runs_options(cmd, e.seeds, e.jobs, e.quick, e.share,
                   "number of runs K (default 30; 8 with --quick)",
                   "run.duration at most 2000 s (minutes here)");

  auto noise = std::make_shared<std::pair<Common, NoiseOptions>>();
  cmd = experiment->add_subcommand(
      "noise", "final E against the noise from ordered and disordered starts: noise.tsv (Fig. 6)");
  out.push_back(experiment_command(cmd, "fig6-noise-ordered.toml", "out/<scene>-noise", noise,
                                   &noise_command));
  NoiseOptions& n = noise->second;
  cmd->add_option("--noise", n.noise, "the xi values, e.g. --noise 0,50,100")->delimiter(',');
  cmd->add_flag("--shared-equilibration", n.shared_equilibration,
                "one equilibrated flock for every ordered start (default: one per seed, as "
                "the paper)");
  add_runs_options(cmd, n.seeds, n.jobs, n.quick, n.share,
                   "runs per xi and start (default 30; 4 with --quick)",
                   "run.duration and start.equilibration at most 1000 s");

  auto delay = std::make_shared<std::pair<Common, DelayOptions>>();
  cmd = experiment->add_subcommand(
      "delay", "mean E(t) for each delay from ordered and disordered starts: delay.tsv (Fig. 7)");
  out.push_back(
      experiment_command(cmd, "fig7-delay.toml", "out/<scene>-delay", delay, &delay_command));
  DelayOptions& d = delay->second;
  cmd->add_option("--delays", d.delays,
                  "the t_d values (s) of both starts, e.g. --delays 0,0.02 (default: 0, 10, 20, "
                  "50 ms; the disordered starts also 1 and 2 ms)")
      ->delimiter(',');
  cmd->add_option("--programs", d.programs,
                  "run everything once per integrator.program, e.g. --programs "
                  "floc,fij-floc-2016 (the model as written and the authors' published update)")
      ->delimiter(',');
  add_runs_options(cmd, d.seeds, d.jobs, d.quick, d.share,
                   "runs per delay and start (default 30; 4 with --quick)",
                   "run.duration at most 1000 s");

  auto encounter = std::make_shared<std::pair<Common, EncounterOptions>>();
  cmd = experiment->add_subcommand(
      "encounter",
      "the symmetric two-agent encounter on a grid of d and phi: encounter.tsv of Delta I, "
      "threshold.tsv (Fig. 3)");
  out.push_back(experiment_command(cmd, "fig3-encounter.toml", "out/<scene>-encounter", encounter,
                                   &encounter_command));
  EncounterOptions& g = encounter->second;
  cmd->add_option("--d", g.d, "plane distances (m), e.g. --d 0.5,1,2")->delimiter(',');
  cmd->add_option("--phi", g.phi, "angles (degrees), e.g. --phi 30,60,90")->delimiter(',');
  cmd->add_option("--jobs", g.jobs, "points at once (default: one per core)")
      ->check(within(1, 1024, "", true));
  cmd->add_flag("--quick", g.quick, "integrator.dt = 1e-4 and a coarser grid (minutes here)");
  add_share_options(cmd, g.share);

  auto structure = std::make_shared<std::pair<Common, StructureOptions>>();
  cmd = experiment->add_subcommand(
      "structure",
      "the flock's order, shape, spacing and bond order over time: structure.tsv, gr.tsv, "
      "structure.json and figures");
  out.push_back(experiment_command(cmd, "structure-ordered.toml", "out/<scene>-structure",
                                   structure, &structure_command));
  cmd->add_flag("--quick", structure->second.quick,
                "start.equilibration and run.duration at most 2000 s");
  return out;
}

// The command's action, with every error as one line and its exit code.
int run_action(const Command& command) {
  try {
    // FLOC_SIMD (src/sim/simd.h) is checked before anything starts.
    if (command.simulates) simd_target();
    return command.action();
  } catch (const SceneError& e) {
    return report(e, kExitBadInput);
  } catch (const CheckpointError& e) {
    return report(e, kExitBadInput);
  } catch (const TrajectoryError& e) {
    return report(e, kExitBadInput);
  } catch (const PlacementError& e) {
    return report(e, kExitBadInput);
  } catch (const OutputError& e) {
    return report(e, kExitBadInput);
  } catch (const std::invalid_argument& e) {
    return report(e, kExitBadInput);
  } catch (const std::exception& e) {  // EGL, GL, FFmpeg, files: the environment failed
    return report(e, kExitFailure);
  }
}

}  // namespace

namespace {

// The command line as far as it was parsed: "floc", "floc run", "floc experiment noise".
std::string command_path(const CLI::App* app) {
  std::string path = app->get_name();
  for (const CLI::App* p = app->get_parent(); p != nullptr; p = p->get_parent())
    path = p->get_name() + " " + path;
  return path;
}

// What a command-line mistake gets: one line in floc's words (what was wrong, what is
// allowed, the nearest name when one is near), then the help of the command it was for.
int report_parse_error(CLI::App& app, const CLI::ParseError& e) {
  CLI::App* at = &app;  // the deepest command the words reached
  while (!at->get_subcommands().empty()) at = at->get_subcommands().front();
  std::vector<std::string> commands;
  for (const CLI::App* sub : at->get_subcommands([](CLI::App*) { return true; }))
    commands.push_back(sub->get_name());
  std::vector<std::string> options;
  for (const CLI::Option* o : at->get_options()) {
    for (const std::string& n : o->get_lnames()) options.push_back("--" + n);
    for (const std::string& n : o->get_snames()) options.push_back("-" + n);
  }
  const std::vector<std::string> extra = app.remaining(true);
  const std::string where = command_path(at);
  std::string word;  // the first extra word that is not an option
  for (const std::string& x : extra)
    if (x.empty() || x[0] != '-') {
      word = x;
      break;
    }
  std::string line;
  const bool wants_command = !commands.empty() && at->get_require_subcommand_min() > 0;
  if (!commands.empty() && !word.empty() && (wants_command || extra.front() == word)) {
    line = where + ": " + word + " is not a" + (at == &app ? " command" : "n " + at->get_name()) +
           suggestion(word, commands) + " (allowed: " + joined(commands) + ")";
  } else if (wants_command && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    line = where + " needs one of: " + joined(commands);
  } else if (!extra.empty() && extra.front().size() > 1 && extra.front()[0] == '-') {
    const std::string option = extra.front().substr(0, extra.front().find('='));
    line = where + ": unknown option " + option + suggestion(option, options);
  } else if (!extra.empty()) {
    line = where + ": unexpected argument " + extra.front() + " (" + where +
           " --help lists what it takes)";
  } else {
    line = where + ": " + e.what();
  }
  std::cerr << line << "\n\n" << app.help();
  return kExitBadInput;
}

}  // namespace

int floc_main(int argc, char** argv) {
  CLI::App app{"floc: the Farkas-Wang 3D flocking model, simulated and recorded headlessly",
               "floc"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version",
                       std::string("floc ") + floc_version() + " (" + floc_git_revision() + ")");
  std::vector<Command> commands{register_run(app),      register_render(app),  register_keys(app),
                                register_snapshot(app), register_compare(app), register_scene(app),
                                register_serve(app),    register_scenes(app)};
  for (Command& c : register_experiments(app)) commands.push_back(std::move(c));
  commands.push_back(register_completion(app));

  if (argc < 2) {  // no subcommand: the usage, not only an error
    std::cout << app.help();
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return report_parse_error(app, e);
  }
  for (const Command& c : commands)
    if (c.app->parsed()) return run_action(c);
  return kExitOk;
}

}  // namespace floc
