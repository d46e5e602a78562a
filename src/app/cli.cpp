#include "app/cli.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "app/commands.h"
#include "app/compare_command.h"
#include "app/experiment_command.h"
#include "app/output.h"
#include "app/run_info.h"
#include "app/serve_command.h"
#include "io/checkpoint.h"
#include "io/trajectory.h"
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

void add_common(CLI::App* cmd, Common& c, bool scene_required = true) {
  auto* scene = cmd->add_option("scene", c.scene_path, "scene file (TOML)");
  if (scene_required) scene->required();
  cmd->add_option("-o,--out", c.job.out_dir, "output directory (default: out/<scene name>)");
  cmd->add_option("--set", c.sets, "override a scene key, e.g. --set model.noise=50")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);  // one value per --set: a scene path after it stays positional
  cmd->add_flag("--force", c.job.force, "write into an existing non-empty output directory");
  cmd->add_flag("-q,--quiet", c.job.quiet, "no progress on stderr");
  cmd->add_option("--threads", c.job.threads, "threads for the simulation (default: all cores)")
      ->check(CLI::Range(1, 1024));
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

// A check of an option's value by a function that says what is wrong ("" when nothing).
CLI::Validator problem_check(std::string (*problem)(const std::string&)) {
  return CLI::Validator([problem](std::string& text) { return problem(text); }, "");
}

// An experiment's scene: the one given, else its own from floc's scenes/ (the source tree's,
// or share/floc/scenes of an installed floc; FLOC_SCENE_DIR overrides).
std::string experiment_scene(const std::string& given, const char* own) {
  if (!given.empty()) return given;
  return data_directory("scenes", "FLOC_SCENE_DIR", FLOC_SCENE_DIR) + "/" + own;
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
  cmd->add_option("--seeds", seeds, seeds_doc)->check(CLI::Range(1, 100000));
  cmd->add_option("--jobs", jobs, "runs at once (default: one per core)")
      ->check(CLI::Range(1, 1024));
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

}  // namespace

int floc_main(int argc, char** argv) {
  CLI::App app{"floc: the Farkas-Wang 3D flocking model, simulated and recorded headlessly"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version",
                       std::string("floc ") + floc_version() + " (" + floc_git_revision() + ")");
  Common run_args;
  CLI::App* run = app.add_subcommand("run", "simulate a scene: efficiency.tsv and run.json");
  add_common(run, run_args, false);
  std::string run_resume;
  run->add_option("--resume", run_resume,
                  "go on with the stopped job in DIR from its checkpoint.floc (no scene then)")
      ->type_name("DIR");
  Common render_args;
  std::string egl_device;
  CLI::App* render = app.add_subcommand(
      "render", "simulate and record a scene: MP4 movie, PNG frames, still, efficiency.tsv");
  add_common(render, render_args, false);
  std::string from, render_resume;
  double from_dt = 0;
  render
      ->add_option("--resume", render_resume,
                   "go on with the stopped render in DIR from its checkpoint.floc (no scene "
                   "then): the movie keeps the frames already encoded")
      ->type_name("DIR");
  render
      ->add_option("--from", from,
                   "film this trajectory (H5MD .h5, extended XYZ, LAMMPS dump) instead of "
                   "simulating; the scene then gives only camera, render, overlay and output keys")
      ->type_name("TRAJ");
  render
      ->add_option("--dt", from_dt,
                   "with --from: seconds per step, for files that store steps but no times "
                   "(LAMMPS dumps; default 1)")
      ->check(CLI::PositiveNumber);
  render->add_option("--egl-device", egl_device,
                     "EGL device: auto, software, surfaceless, default, or an index "
                     "(default: $FLOC_EGL_DEVICE or auto)");
  CLI::App* keys = app.add_subcommand("keys", "list every scene key with its default and range");
  Common snap_args;
  SnapshotOptions snap;
  std::string snap_size;
  CLI::App* snapshot = app.add_subcommand(
      "snapshot", "render the one frame at simulated time T to a PNG (for snapshot tests)");
  add_common(snapshot, snap_args, false);
  snapshot->get_option("-o")->description("the PNG to write (default: snapshot.png)");
  snapshot->add_option("--at", snap.at, "simulated time of the frame (s)")
      ->required()
      ->check(CLI::Range(0.0, 1e12));
  snapshot
      ->add_option("--size", snap_size,
                   "frame size, e.g. 640x360 (sets render.width, render.height)")
      ->type_name("WxH");
  snapshot->add_option("--from", snap.render.from, "render the frame from this trajectory")
      ->type_name("TRAJ");
  snapshot->add_option("--dt", snap.render.from_dt, "with --from: seconds per step (LAMMPS)")
      ->check(CLI::PositiveNumber);
  snapshot->add_option("--egl-device", snap.render.egl_device, "EGL device (see floc render)");
  std::string cmp_expected, cmp_actual;
  CompareOptions cmp;
  CLI::App* compare = app.add_subcommand(
      "compare", "compare PNG images (two files, or two directories of them) within tolerances");
  compare->add_option("expected", cmp_expected, "the expected (golden) image or directory")
      ->required();
  compare->add_option("actual", cmp_actual, "the image or directory to check")->required();
  compare->add_option("--max-diff", cmp.max_diff, "largest channel difference allowed (0-255)")
      ->check(CLI::Range(0, 255));
  compare->add_option("--rms", cmp.rms, "largest RMS channel difference allowed")
      ->check(CLI::Range(0.0, 255.0));
  compare->add_option("--diff", cmp.diff, "files: write the difference image here");
  compare->add_option("--report", cmp.report,
                      "directories: where report.html and the diff images go "
                      "(default: ACTUAL/compare-report)");
  Common scene_args;
  CLI::App* scene_cmd = app.add_subcommand(
      "scene", "print the resolved scene (every key with its value) as TOML that floc reads");
  scene_cmd->add_option("scene", scene_args.scene_path, "scene file (TOML)")->required();
  scene_cmd->add_option("--set", scene_args.sets, "override a scene key, e.g. --set model.noise=50")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  Common serve_args;
  ServeOptions serve_opts;
  CLI::App* serve = app.add_subcommand(
      "serve", "the scene live in a browser: steer noise, delay, speed, camera as it runs");
  add_common(serve, serve_args);
  serve->get_option("-o")->description("where recordings go (default: out/<scene name>)");
  serve->add_option("--port", serve_opts.port, "TCP port (default 8080; 0: any free one)")
      ->check(CLI::Range(0, 65535));
  serve
      ->add_option("--bind", serve_opts.bind,
                   "address to listen on (default 127.0.0.1, with ::1 beside it where there is "
                   "IPv6: this machine only; 0.0.0.0 or another address serves the network, "
                   "unencrypted)")
      ->type_name("ADDRESS")
      ->check(problem_check(bind_problem));
  serve
      ->add_option("--host", serve_opts.host_names,
                   "also accept requests that name this server NAME (a reverse proxy's name; "
                   "the addresses listened on are always accepted)")
      ->type_name("NAME")
      ->check(problem_check(host_name_problem));
  serve
      ->add_option("--egl-device", serve_opts.egl_device,
                   "EGL device: auto, software, surfaceless, default, or an index (see floc "
                   "render)")
      ->type_name("DEVICE")
      ->check(problem_check(egl_device_problem));
  serve->add_option("--url-file", serve_opts.url_file,
                    "also write the URL (with its token) here, readable by this user only");
  serve
      ->add_option("--max-recording-minutes", serve_opts.max_recording_minutes,
                   "a recording ends by itself once its movie is this long (default 60)")
      ->type_name("MINUTES")
      ->check(positive("minutes"));
  serve
      ->add_option("--max-recording-mb", serve_opts.max_recording_mb,
                   "a recording ends by itself once its file holds this many MiB (default 2048)")
      ->type_name("MIB")
      ->check(positive("MiB"));
  CLI::App* experiment = app.add_subcommand("experiment", "the paper's experiments (see README)");
  experiment->require_subcommand(1);
  Common ensemble_args;
  EnsembleOptions ensemble_opts;
  CLI::App* ensemble = experiment->add_subcommand(
      "ensemble",
      "K seeds of a scene on every core: ensemble.tsv (mean, spread, Binder) and "
      "histogram.tsv of E(t) (Figs. 4, 5)");
  add_common(ensemble, ensemble_args, false);
  ensemble->get_option("scene")->description(
      "scene file (default: floc's scenes/fig4-ordering.toml)");
  ensemble->get_option("-o")->description("output directory (default: out/<scene>-ensemble)");
  ensemble->add_option("--first-seed", ensemble_opts.first_seed, "seeds S .. S+K-1 (default 1)");
  ensemble
      ->add_option("--agents", ensemble_opts.agents,
                   "one ensemble per N at the scene's density (model.box scaled as N^(1/3)), "
                   "e.g. --agents 100,200,400: Fig. 5's Binder inset for several N")
      ->delimiter(',')
      ->check(CLI::Range(2, 10000000));
  add_runs_options(ensemble, ensemble_opts.seeds, ensemble_opts.jobs, ensemble_opts.quick,
                   ensemble_opts.share, "number of runs K (default 30; 8 with --quick)",
                   "run.duration at most 2000 s (minutes here)");
  Common noise_args;
  NoiseOptions noise_opts;
  CLI::App* noise_cmd = experiment->add_subcommand(
      "noise", "final E against the noise from ordered and disordered starts: noise.tsv (Fig. 6)");
  add_common(noise_cmd, noise_args, false);
  noise_cmd->get_option("scene")->description(
      "scene file (default: floc's scenes/fig6-noise-ordered.toml)");
  noise_cmd->get_option("-o")->description("output directory (default: out/<scene>-noise)");
  noise_cmd->add_option("--noise", noise_opts.noise, "the xi values, e.g. --noise 0,50,100")
      ->delimiter(',');
  add_runs_options(noise_cmd, noise_opts.seeds, noise_opts.jobs, noise_opts.quick, noise_opts.share,
                   "runs per xi and start (default 30; 4 with --quick)",
                   "run.duration and start.equilibration at most 1000 s");
  Common delay_args;
  DelayOptions delay_opts;
  CLI::App* delay_cmd = experiment->add_subcommand(
      "delay", "mean E(t) for each delay from ordered and disordered starts: delay.tsv (Fig. 7)");
  add_common(delay_cmd, delay_args, false);
  delay_cmd->get_option("scene")->description(
      "scene file (default: floc's scenes/fig7-delay.toml)");
  delay_cmd->get_option("-o")->description("output directory (default: out/<scene>-delay)");
  delay_cmd->add_option("--delays", delay_opts.delays, "the t_d values (s), e.g. --delays 0,0.02")
      ->delimiter(',');
  add_runs_options(delay_cmd, delay_opts.seeds, delay_opts.jobs, delay_opts.quick, delay_opts.share,
                   "runs per delay and start (default 30; 4 with --quick)",
                   "run.duration at most 1000 s");
  Common encounter_args;
  EncounterOptions encounter_opts;
  CLI::App* encounter_cmd = experiment->add_subcommand(
      "encounter",
      "the symmetric two-agent encounter on a grid of d and phi: encounter.tsv of Delta I, "
      "threshold.tsv (Fig. 3)");
  add_common(encounter_cmd, encounter_args, false);
  encounter_cmd->get_option("scene")->description(
      "scene file (default: floc's scenes/fig3-encounter.toml)");
  encounter_cmd->get_option("-o")->description("output directory (default: out/<scene>-encounter)");
  encounter_cmd->add_option("--d", encounter_opts.d, "plane distances (m), e.g. --d 0.5,1,2")
      ->delimiter(',');
  encounter_cmd->add_option("--phi", encounter_opts.phi, "angles (degrees), e.g. --phi 30,60,90")
      ->delimiter(',');
  encounter_cmd->add_option("--jobs", encounter_opts.jobs, "points at once (default: one per core)")
      ->check(CLI::Range(1, 1024));
  encounter_cmd->add_flag("--quick", encounter_opts.quick,
                          "integrator.dt = 1e-4 and a coarser grid (minutes here)");
  add_share_options(encounter_cmd, encounter_opts.share);
  Common structure_args;
  StructureOptions structure_opts;
  CLI::App* structure_cmd = experiment->add_subcommand(
      "structure",
      "the flock's order, shape, spacing and bond order over time: structure.tsv, gr.tsv, "
      "structure.json and figures");
  add_common(structure_cmd, structure_args, false);
  structure_cmd->get_option("scene")->description(
      "scene file (default: floc's scenes/structure-ordered.toml)");
  structure_cmd->get_option("-o")->description("output directory (default: out/<scene>-structure)");
  structure_cmd->add_flag("--quick", structure_opts.quick,
                          "start.equilibration and run.duration at most 2000 s");
  (void)keys;

  if (argc < 2) {  // no subcommand: the usage, not only an error
    std::cout << app.help();
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "floc: " << e.what() << " (see floc --help)\n";
    return kExitBadInput;
  }

  try {
    // FLOC_SIMD (src/sim/simd.h) is checked before anything starts.
    if (run->parsed() || render->parsed() || snapshot->parsed() || serve->parsed()) simd_target();
    if (ensemble->parsed()) {
      ensemble_opts.job = ensemble_args.job;
      ensemble_opts.scene_path = experiment_scene(ensemble_args.scene_path, "fig4-ordering.toml");
      ensemble_opts.sets = ensemble_args.sets;
      return finish_cluster(ensemble_command(ensemble_opts));
    }
    if (noise_cmd->parsed()) {
      noise_opts.job = noise_args.job;
      noise_opts.scene_path = experiment_scene(noise_args.scene_path, "fig6-noise-ordered.toml");
      noise_opts.sets = noise_args.sets;
      return finish_cluster(noise_command(noise_opts));
    }
    if (structure_cmd->parsed()) {
      structure_opts.job = structure_args.job;
      structure_opts.scene_path =
          experiment_scene(structure_args.scene_path, "structure-ordered.toml");
      structure_opts.sets = structure_args.sets;
      return finish_cluster(structure_command(structure_opts));
    }
    if (encounter_cmd->parsed()) {
      encounter_opts.job = encounter_args.job;
      encounter_opts.scene_path =
          experiment_scene(encounter_args.scene_path, "fig3-encounter.toml");
      encounter_opts.sets = encounter_args.sets;
      return finish_cluster(encounter_command(encounter_opts));
    }
    if (delay_cmd->parsed()) {
      delay_opts.job = delay_args.job;
      delay_opts.scene_path = experiment_scene(delay_args.scene_path, "fig7-delay.toml");
      delay_opts.sets = delay_args.sets;
      return finish_cluster(delay_command(delay_opts));
    }
    if (serve->parsed()) {
      serve_opts.job = serve_args.job;
      serve_opts.job.force = true;  // recordings are added beside what is there
      const Scene scene = load_scene(serve_args.scene_path, serve_args.sets);
      if (serve_args.job.threads > 0) apply_threads(serve_args.job.threads);
      return serve_command(scene, serve_opts);
    }
    if (compare->parsed()) return compare_command(cmp_expected, cmp_actual, cmp);
    if (snapshot->parsed()) {
      if (snap_args.scene_path.empty() && snap.render.from.empty())
        throw SceneError("floc snapshot needs a scene file, or --from TRAJ");
      if (!snap_size.empty()) {
        const auto x = snap_size.find('x');
        if (x == std::string::npos ||
            snap_size.find_first_not_of("0123456789x") != std::string::npos)
          throw SceneError("--size " + snap_size + ": expected WIDTHxHEIGHT, e.g. 640x360");
        snap_args.sets.push_back("render.width=" + snap_size.substr(0, x));
        snap_args.sets.push_back("render.height=" + snap_size.substr(x + 1));
      }
      snap.out = snap_args.job.out_dir.empty() ? "snapshot.png" : snap_args.job.out_dir;
      snap.render.job = snap_args.job;
      snap.render.scene_path = snap_args.scene_path;
      snap.render.sets = snap_args.sets;
      const Scene scene = snap_args.scene_path.empty()
                              ? parse_scene("", snap.render.from, snap_args.sets)
                              : load_scene(snap_args.scene_path, snap_args.sets);
      return snapshot_command(scene, snap);
    }
    if (scene_cmd->parsed()) {
      std::cout << resolved_toml(load_scene(scene_args.scene_path, scene_args.sets)) << "\n";
      return kExitOk;
    }
    if (keys->parsed()) {
      std::cout << describe_keys();
      return kExitOk;
    }
    if (render->parsed()) {
      if (!render_resume.empty()) {
        if (!render_args.scene_path.empty() || !render_args.sets.empty() ||
            !render_args.job.out_dir.empty() || !from.empty())
          throw SceneError(
              "--resume DIR takes no scene, --set, -o or --from: the job goes on as "
              "it was started, in DIR");
        return resume_command("render", render_resume, render_args.job, egl_device);
      }
      if (render_args.scene_path.empty() && from.empty())
        throw SceneError("floc render needs a scene file, or --from TRAJ (see floc render --help)");
      if (from_dt > 0 && from.empty()) throw SceneError("--dt applies only with --from TRAJ");
      const Scene scene = render_args.scene_path.empty()
                              ? parse_scene("", from, render_args.sets)
                              : load_scene(render_args.scene_path, render_args.sets);
      return render_command(scene, RenderOptions{render_args.job, egl_device, from, from_dt,
                                                 render_args.scene_path, render_args.sets});
    }
    if (run->parsed()) {
      if (!run_resume.empty()) {
        if (!run_args.scene_path.empty() || !run_args.sets.empty() || !run_args.job.out_dir.empty())
          throw SceneError(
              "--resume DIR takes no scene, --set or -o: the job goes on as it was "
              "started, in DIR");
        return resume_command("run", run_resume, run_args.job, "");
      }
      if (run_args.scene_path.empty())
        throw SceneError("floc run needs a scene file, or --resume DIR (see floc run --help)");
      const Scene scene = load_scene(run_args.scene_path, run_args.sets);
      return run_command(scene, run_args.job);
    }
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
  return kExitOk;
}

}  // namespace floc
