// mpstopo: the command-line program (usage below; README "Running a scene").
#include <malloc.h>
#include <mpstopo/version.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/io/design_files.h"
#include "engine/io/finished_design.h"
#include "engine/io/optimization_run.h"
#include "engine/io/output_file.h"
#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/io/simulation.h"
#ifdef MPSTOPO_HAVE_PETSC
#include "engine/distributed/distributed.h"
#endif

namespace {

// Exit statuses: what a script can tell apart.
enum ExitStatus : int {
  exit_valid = 0,        // the result is valid
  exit_not_valid = 1,    // a result that is not valid (summary.json says why), or an internal error
  exit_bad_input = 2,    // bad input or usage: nothing was written
  exit_environment = 3,  // the machine stopped the run: a write failed, memory ran out, interrupted
};

const char* exit_statuses =
    "  Exit status: 0 valid; 1 not valid (summary.json says why); 2 bad input or usage (no\n"
    "  folder is created); 3 the environment stopped the run: a file could not be written, memory\n"
    "  ran out, or SIGINT/SIGTERM (the files of the last finished stage are written).\n";

const char* general_usage =
    "usage: mpstopo simulate SCENE.toml -o DIR [--threads N] [--quiet]\n"
    "       mpstopo optimize SCENE.toml -o DIR [--resume] [--pictures-every N] [--threads N]\n"
    "                        [--quiet | --verbose]\n"
    "       mpstopo export DIR --format svg|dxf|stl [--smooth] [-o OUT]\n"
    "       mpstopo keys [material|lattice|solver|optimize]\n"
    "       mpstopo COMMAND --help | mpstopo --help | mpstopo --version\n"
    "  simulate   run the scene's static or dynamic analysis\n"
    "  optimize   optimise the design of the scene's [optimize] table\n"
    "  export     write the design of an optimisation's folder as an outline or a solid\n"
    "  keys       the scene file's settings: every key, its default, what it accepts (markdown)\n";

const char* simulate_usage =
    "usage: mpstopo simulate SCENE.toml -o DIR [--threads N] [--quiet] [--backend engine|petsc]\n"
    "                        [-- PETSC_OPTIONS...]\n"
    "  Runs the scene's static or dynamic analysis ([solver] analysis) and writes summary.json,\n"
    "  particles.csv, state.vtu, von_mises.png (and probes.csv for a dynamic analysis) into DIR,\n"
    "  created if missing.\n"
    "  -o, --output DIR  where the files go\n"
    "  --threads N       worker threads (default: all cores, shared by the ranks on a machine);\n"
    "                    results do not depend on it\n"
    "  --quiet           no progress lines\n"
    "  --backend B       who solves a static analysis: engine (default on one process), or petsc\n"
    "                    (the default under mpirun: `mpirun -np N mpstopo simulate ...` solves on\n"
    "                    N ranks); needs a build with PETSc\n"
    "  -- OPTIONS        the rest of the line goes to PETSc's options database (with petsc):\n"
    "                    -- -ksp_monitor -log_view -pc_type mg ...\n";

const char* optimize_usage =
    "usage: mpstopo optimize SCENE.toml -o DIR [--resume] [--pictures-every N] [--threads N]\n"
    "                        [--quiet | --verbose] [--figures png,svg,pdf] [--magnification M]\n"
    "  Optimises the design of the scene's [optimize] table and writes history.csv,\n"
    "  summary.json, final_particles.csv, final.vtu, topology.png, deformed.png,\n"
    "  relative_std.png, the design's outline (design.svg, design.dxf) and solid (design.stl),\n"
    "  stage pictures and their animation (evolution.png), stage_NNNN.vtu, stages.pvd and\n"
    "  checkpoint.bin into DIR, created if missing (a previous run's files there are removed\n"
    "  first). A progress line a stage goes to the standard error.\n"
    "  -o, --output DIR    where the files go\n"
    "  --resume            go on from DIR's checkpoint.bin (the last finished stage of an\n"
    "                      interrupted run of the same scene): the same final design, bit for bit\n"
    "  --pictures-every N  a picture and .vtu of every Nth stage (default 10; 0: the final only)\n"
    "  --threads N         worker threads (default: all cores); results do not depend on it\n"
    "  --quiet             no progress lines\n"
    "  --verbose           every stage on its own line, with its solve's detail\n"
    "  --figures LIST      the final figures (topology, deformed, relative_std) in these formats,\n"
    "                      comma-separated: png (default), svg, pdf\n"
    "  --magnification M   of the deformed picture (default: the largest displacement shown as\n"
    "                      5 % of the domain, or true scale if it is more)\n";

const char* export_usage =
    "usage: mpstopo export DIR --format svg|dxf|stl [--smooth] [-o OUT]\n"
    "  Writes the final design of the `mpstopo optimize` run in DIR (finished, interrupted or\n"
    "  resumed; read from its summary.json and final_particles.csv) as design.svg or design.dxf\n"
    "  (the outline: closed polygons, holes as inner loops, metres in DXF, millimetres in SVG)\n"
    "  or design.stl (the cells extruded by the thickness, metres); of a 3D run design.stl, the\n"
    "  cells' closed surface, or with --smooth design_smooth.stl, a smooth one of the same volume.\n"
    "  --format F   svg, dxf or stl\n"
    "  --smooth     cut the staircase's corners (the outline through the midpoints of the cells'\n"
    "               edges; the area changes by (holes - pieces) / 2 cells); for stl only in 3D\n"
    "  -o OUT       the folder to write into (default DIR)\n";

struct Arguments {
  std::string command, scene, out_dir, format, backend;
  std::vector<std::string> petsc_options;
  std::optional<int> threads;
  int pictures_every = 10;
  std::vector<std::string> figures{"png"};
  double magnification = 0;
  bool quiet = false, verbose = false, resume = false, smooth = false;
};

[[noreturn]] void bad_usage(const std::string& what, const char* usage = general_usage) {
  std::cerr << "mpstopo: " << what << "\n" << usage;
  std::exit(exit_bad_input);
}

void print_usage(const char* usage) { std::cout << usage << exit_statuses; }

// SIGINT and SIGTERM: the first sets the flag the solvers and the optimiser poll, and the run
// ends with its files written; a second one ends the process at once (default action).
std::atomic<bool> interrupt_requested{false};
volatile std::sig_atomic_t interrupt_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set in a signal handler");

extern "C" void on_interrupt(int signal) {
  interrupt_signal = signal;
  interrupt_requested.store(true);
  std::signal(signal, SIG_DFL);
}

// A signal ignored when the program starts stays ignored: a shell without job control starts
// `mpstopo ... &` with SIGINT ignored, so that a Ctrl-C meant for the shell does not reach it.
void catch_interruptions() {
  for (const int signal : {SIGINT, SIGTERM}) {
    struct sigaction now {};
    if (sigaction(signal, nullptr, &now) == 0 && now.sa_handler == SIG_IGN) continue;
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(signal, &action, nullptr);
  }
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) bad_usage("no command given");
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage(general_usage);
    std::exit(exit_valid);
  }
  if (args[0] == "--version" || args[0] == "version") {
    std::cout << "mpstopo " << mpstopo::version << '\n';
    std::exit(0);
  }
  if (args[0] == "keys") {
    if (args.size() > 2) bad_usage("keys takes at most one table name");
    const std::string table =
        args.size() == 2 ? mpstopo::settings_table(args[1]) : mpstopo::settings_tables();
    if (table.empty())
      bad_usage("keys " + args[1] +
                ": no such settings table (expected material, lattice, solver or optimize)");
    std::cout << table;
    std::exit(exit_valid);
  }
  // The command first: an unknown one is reported as such, before its options are read.
  a.command = args[0];
  if (a.command != "simulate" && a.command != "optimize" && a.command != "export")
    bad_usage(a.command[0] == '-'
                  ? "expected a command before the option " + a.command
                  : "unknown command '" + a.command + "' (expected simulate, optimize, export or keys)");
  const char* usage = a.command == "simulate"   ? simulate_usage
                      : a.command == "optimize" ? optimize_usage
                                                : export_usage;
  for (std::size_t k = 1; k < args.size(); ++k)
    if (args[k] == "--help" || args[k] == "-h") {
      print_usage(usage);
      std::exit(exit_valid);
    }
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& arg = args[k];
    const auto value = [&]() -> const std::string& {
      if (k + 1 >= args.size()) bad_usage(arg + " needs a value", usage);
      return args[++k];
    };
    if (arg == "-o" || arg == "--output") {
      a.out_dir = value();
    } else if (arg == "--threads") {
      const std::string& v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 1024)
        bad_usage("--threads " + v + ": expected a whole number from 1 to 1024", usage);
      a.threads = int(n);
    } else if (arg == "--pictures-every" && a.command == "optimize") {
      const std::string& v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 0 || n > 1000000)
        bad_usage("--pictures-every " + v + ": expected a whole number >= 0", usage);
      a.pictures_every = int(n);
    } else if (arg == "--resume" && a.command == "optimize") {
      a.resume = true;
    } else if (arg == "--quiet" && a.command != "export") {
      a.quiet = true;
    } else if (arg == "--verbose" && a.command == "optimize") {
      a.verbose = true;
    } else if (arg == "--figures" && a.command == "optimize") {
      const std::string& v = value();
      a.figures.clear();
      for (std::size_t start = 0; start <= v.size();) {
        const std::size_t end = std::min(v.find(',', start), v.size());
        const std::string format = v.substr(start, end - start);
        if (format != "png" && format != "svg" && format != "pdf")
          bad_usage("--figures " + v + ": expected a comma-separated list of png, svg, pdf", usage);
        if (std::find(a.figures.begin(), a.figures.end(), format) == a.figures.end())
          a.figures.push_back(format);
        start = end + 1;
      }
    } else if (arg == "--magnification" && a.command == "optimize") {
      const std::string& v = value();
      char* end = nullptr;
      const double m = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(m > 0) || !(m < 1e12))
        bad_usage("--magnification " + v + ": expected a positive number", usage);
      a.magnification = m;
    } else if (arg == "--format" && a.command == "export") {
      a.format = value();
      try {
        mpstopo::geometry_format(a.format);  // the one list of formats, and its message
      } catch (const std::invalid_argument& e) {
        bad_usage(e.what(), usage);
      }
    } else if (arg == "--backend" && a.command == "simulate") {
      a.backend = value();
      if (a.backend != "engine" && a.backend != "petsc")
        bad_usage("--backend " + a.backend + ": expected engine or petsc", usage);
    } else if (arg == "--" && a.command == "simulate") {
      a.petsc_options.assign(args.begin() + std::ptrdiff_t(k) + 1, args.end());
      break;
    } else if (arg == "--smooth" && a.command == "export") {
      a.smooth = true;
    } else if (!arg.empty() && arg[0] == '-') {
      bad_usage("unknown option " + arg + " for " + a.command, usage);
    } else if (a.scene.empty()) {
      a.scene = arg;
    } else {
      bad_usage("unexpected argument " + arg, usage);
    }
  }
  if (a.command == "export") {
    // The run's folder is the positional argument; the files go there unless -o says otherwise.
    if (a.scene.empty()) bad_usage("no run folder given", usage);
    if (a.format.empty()) bad_usage("no --format given (svg, dxf or stl)", usage);
    if (a.out_dir.empty()) a.out_dir = a.scene;
    return a;
  }
  if (a.scene.empty()) bad_usage("no scene file given", usage);
  if (a.out_dir.empty()) bad_usage("no output directory given (-o DIR)", usage);
  if (a.quiet && a.verbose) bad_usage("--quiet and --verbose together", usage);
  if (!a.petsc_options.empty() && a.backend == "engine")
    bad_usage("PETSc options after -- are for --backend petsc, not engine", usage);
  return a;
}

// Under an MPI launcher, how many processes it started, from the environment (before MPI is
// initialised; 1 without a launcher).
int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return 1;
}
int ranks_on_this_machine() {
  if (const char* v = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) return std::max(1, std::atoi(v));
  return launched_ranks();
}
bool is_first_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* v = std::getenv(name)) return std::atoi(v) == 0;
  return true;
}

// The backend `simulate` runs on: the engine's own, or PETSc across the ranks (asked for, or the
// program started by mpirun on more than one process). What the build or the command cannot do
// ends the run before anything is read, on every rank, with the message on the first.
bool wants_petsc(const Arguments& args) {
  const int ranks = launched_ranks();
  const bool petsc =
      args.backend == "petsc" || (args.backend.empty() && ranks > 1 && args.command == "simulate");
  const auto refuse = [](const std::string& what) {
    if (is_first_rank()) std::cerr << "mpstopo: " << what << '\n';
    std::exit(exit_bad_input);
  };
  if (ranks > 1 && !petsc)
    refuse(args.command == "simulate"
               ? "--backend engine runs on one process: start it without mpirun, or use --backend petsc"
               : args.command +
                     " runs on one process (only simulate runs across MPI ranks): start it "
                     "without mpirun");
#ifndef MPSTOPO_HAVE_PETSC
  if (petsc)
    refuse(
        "this mpstopo was built without PETSc (-DMPSTOPO_PETSC=OFF, or no petsc-dev): no --backend "
        "petsc, and one process only");
#endif
  return petsc;
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory in the process: a stage's sparse factorisation allocates and frees some
  // 100 MB, and giving it back to the kernel each time costs page faults on the next stage
  // (measured: 30.5 s against 22.3 s for the 160 x 100 design).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const Arguments args = parse(argc, argv);
  [[maybe_unused]] const bool petsc = wants_petsc(args);
#ifdef MPSTOPO_HAVE_PETSC
  std::optional<mpstopo::distributed::Session> session;
  std::unique_ptr<mpstopo::StaticBackend> backend;
  if (petsc) {
    session.emplace(args.petsc_options);
    backend = mpstopo::distributed::petsc_backend();
  }
  const int ranks = session ? session->size() : 1;
  const bool first_rank = !session || session->rank() == 0;
  mpstopo::StaticBackend* static_backend = backend.get();
#else
  const int ranks = 1;
  const bool first_rank = true;
  mpstopo::StaticBackend* static_backend = nullptr;
#endif
  // The ranks on a machine share its cores.
  std::optional<tbb::global_control> threads;
  if (args.threads)
    threads.emplace(tbb::global_control::max_allowed_parallelism, *args.threads);
  else if (ranks > 1)
    threads.emplace(tbb::global_control::max_allowed_parallelism,
                    std::max<std::size_t>(1, std::thread::hardware_concurrency() /
                                                 std::size_t(std::max(1, ranks_on_this_machine()))));
  catch_interruptions();
  const auto interrupted = [&] {
    if (first_rank)
      std::cerr << "mpstopo: interrupted by " << (interrupt_signal == SIGTERM ? "SIGTERM" : "SIGINT")
                << ": the files of the last solved design are written, summary.json says \"interrupted\"\n";
    return exit_environment;
  };
  // A failure of one rank alone (memory, a file only the first writes) ends every rank: the
  // others would wait for it in a collective.
  const auto fail = [&](const std::string& what, int status) {
    if (ranks == 1) {
      std::cerr << "mpstopo: " << what << '\n';
      return status;
    }
#ifdef MPSTOPO_HAVE_PETSC
    std::cerr << "mpstopo: rank " << session->rank() << " of " << ranks << ": " << what
              << " (every rank stops)\n";
    mpstopo::distributed::abort_all(status);
#else
    return status;
#endif
  };
  try {
    if (args.command == "export") {
      const mpstopo::FinishedDesign design = mpstopo::read_finished_design(args.scene);
      if (!std::filesystem::is_directory(args.out_dir))
        throw mpstopo::InputError(args.out_dir + ": no such folder (expected an existing folder for -o)");
      const mpstopo::GeometryFormat format = mpstopo::geometry_format(args.format);
      std::vector<std::filesystem::path> files;
      if (!design.cells.k.empty()) {
        // A 3D design is a solid: its cells' closed surface, or with --smooth the smooth one.
        if (format != mpstopo::GeometryFormat::stl)
          throw mpstopo::InputError(
              "--format " + args.format +
              ": a 3D design is exported as a closed surface: --format stl (with --smooth "
              "the smooth one, design_smooth.stl)");
        files.push_back(std::filesystem::path(args.out_dir) /
                        (args.smooth ? "design_smooth.stl" : "design.stl"));
        if (args.smooth)
          mpstopo::write_smooth_stl(files.back(), design.cells);
        else
          mpstopo::write_cells_stl(files.back(), design.cells);
      } else {
        if (args.smooth && format == mpstopo::GeometryFormat::stl)
          throw mpstopo::InputError("--smooth is for the outline (svg, dxf), not stl, of a 2D design");
        files = mpstopo::write_design_files(args.out_dir, design.cells, {format}, args.smooth,
                                            design.name + ": final design");
      }
      std::cerr << "mpstopo export: " << design.cells.i.size() << " cells -> " << files.front().string()
                << '\n';
      return exit_valid;
    }
    const mpstopo::Scene scene = mpstopo::load_scene(args.scene);
    std::ostream* log = args.quiet ? nullptr : &std::cerr;
    if (args.command == "simulate") {
      const auto outcome = mpstopo::simulate(scene, args.out_dir, log, &interrupt_requested, static_backend);
      if (outcome.interrupted) return interrupted();
      return outcome.valid ? exit_valid : exit_not_valid;
    }
    mpstopo::OptimizationOptions options;
    options.picture_every = args.pictures_every;
    options.resume = args.resume;
    options.interrupt = &interrupt_requested;
    options.verbosity = args.quiet     ? mpstopo::Verbosity::quiet
                        : args.verbose ? mpstopo::Verbosity::verbose
                                       : mpstopo::Verbosity::normal;
    options.terminal = isatty(STDERR_FILENO) == 1;
    options.figure_formats = args.figures;
    options.magnification = args.magnification;
    const auto outcome = mpstopo::run_optimization(scene, args.out_dir, options, log);
    if (outcome.interrupted) return interrupted();
    return outcome.valid ? exit_valid : exit_not_valid;
  } catch (const mpstopo::InputError& e) {
    // Every rank reads the same scene and refuses it alike, and the first says why; a rank that
    // refused it alone tells the others (which would wait for it), and says why itself.
    int says_why = 0;
#ifdef MPSTOPO_HAVE_PETSC
    if (static_backend) {
      says_why = static_backend->acceptance_known() ? static_backend->refusing_rank()
                                                    : static_backend->first_refusing_rank(false);
      // Refused after every rank accepted the scene, by this rank alone: the others are in a
      // collective already.
      if (says_why < 0) return fail(std::string("error: ") + e.what(), exit_bad_input);
    }
    const bool says = (session ? session->rank() : 0) == says_why;
#else
    const bool says = says_why == 0;
#endif
    if (says) std::cerr << "mpstopo: error: " << e.what() << '\n';
    return exit_bad_input;
  } catch (const mpstopo::EnvironmentError& e) {
    return fail(std::string("error: ") + e.what(), exit_environment);
  } catch (const std::bad_alloc&) {
    return fail("error: out of memory (try a coarser [lattice] spacing or a smaller domain)",
                exit_environment);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), exit_not_valid);
  }
}
