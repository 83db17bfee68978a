// mpstopo: the command-line program.
//   mpstopo simulate SCENE.toml -o DIR [--threads N] [--quiet]
#include <malloc.h>
#include <tbb/global_control.h>

#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/optimization_run.h"
#include "engine/io/scene.h"
#include "engine/io/simulation.h"

namespace {

const char* usage =
    "usage: mpstopo simulate SCENE.toml -o DIR [--threads N] [--quiet]\n"
    "       mpstopo optimize SCENE.toml -o DIR [--pictures-every N] [--threads N] [--quiet]\n"
    "  simulate   run the scene's static or dynamic analysis and write summary.json,\n"
    "             particles.csv, state.vtu, von_mises.png (and probes.csv for a dynamic\n"
    "             analysis) into DIR\n"
    "  optimize   optimise the design of the scene's [optimize] table; write history.csv,\n"
    "             summary.json, final_particles.csv, topology.png and stage pictures into DIR\n"
    "  --pictures-every N  optimize: a picture and .vtu of every Nth stage (default 10, 0: none)\n"
    "  --threads  worker threads (default: all cores); results do not depend on it\n"
    "  --quiet    no progress lines\n";

struct Arguments {
  std::string command, scene, out_dir;
  std::optional<int> threads;
  int pictures_every = 10;
  bool quiet = false;
};

[[noreturn]] void bad_usage(const std::string& what) {
  std::cerr << "mpstopo: " << what << "\n" << usage;
  std::exit(2);
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) bad_usage("no command given");
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage;
    std::exit(0);
  }
  a.command = args[0];
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& arg = args[k];
    const auto value = [&]() -> const std::string& {
      if (k + 1 >= args.size()) bad_usage(arg + " needs a value");
      return args[++k];
    };
    if (arg == "-o" || arg == "--output") {
      a.out_dir = value();
    } else if (arg == "--threads") {
      const std::string& v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 1024)
        bad_usage("--threads " + v + ": expected a whole number from 1 to 1024");
      a.threads = int(n);
    } else if (arg == "--pictures-every") {
      const std::string& v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 0 || n > 1000000)
        bad_usage("--pictures-every " + v + ": expected a whole number >= 0");
      a.pictures_every = int(n);
    } else if (arg == "--quiet") {
      a.quiet = true;
    } else if (!arg.empty() && arg[0] == '-') {
      bad_usage("unknown option " + arg);
    } else if (a.scene.empty()) {
      a.scene = arg;
    } else {
      bad_usage("unexpected argument " + arg);
    }
  }
  if (a.scene.empty()) bad_usage("no scene file given");
  if (a.out_dir.empty()) bad_usage("no output directory given (-o DIR)");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory in the process: a stage's sparse factorisation allocates and frees some
  // 100 MB, and giving it back to the kernel each time costs page faults on the next stage
  // (measured: 30.5 s against 22.3 s for the 160 x 100 design).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const Arguments args = parse(argc, argv);
  std::optional<tbb::global_control> threads;
  if (args.threads) threads.emplace(tbb::global_control::max_allowed_parallelism, *args.threads);
  try {
    if (args.command == "simulate") {
      const mpstopo::Scene scene = mpstopo::load_scene(args.scene);
      const auto outcome = mpstopo::simulate(scene, args.out_dir, args.quiet ? nullptr : &std::cerr);
      return outcome.valid ? 0 : 1;
    }
    if (args.command == "optimize") {
      const mpstopo::Scene scene = mpstopo::load_scene(args.scene);
      mpstopo::OptimizationOptions options;
      options.picture_every = args.pictures_every;
      const auto outcome =
          mpstopo::run_optimization(scene, args.out_dir, options, args.quiet ? nullptr : &std::cerr);
      return outcome.valid ? 0 : 1;
    }
    bad_usage("unknown command " + args.command);
  } catch (const mpstopo::InputError& e) {
    std::cerr << "mpstopo: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mpstopo: error: " << e.what() << '\n';
    return 1;
  }
}
