#include "engine/distributed/distributed.h"

#include <petscsys.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <vector>

#include "engine/distributed/lattice_partition.h"
#include "engine/distributed/petsc_check.h"
#include "engine/distributed/petsc_static_solver.h"

namespace mpstopo::distributed {

Session::Session(const std::vector<std::string>& options) {
  // PETSc reads only the options given, never the program's own command line.
  std::vector<std::string> words{"mpstopo"};
  words.insert(words.end(), options.begin(), options.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  int argc = int(words.size());
  char** args = argv.data();
  MPSTOPO_PETSC(PetscInitialize(&argc, &args, nullptr, nullptr));
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank_);
  MPI_Comm_size(PETSC_COMM_WORLD, &size_);
}

Session::~Session() { PetscFinalize(); }

namespace {

class PetscBackend final : public StaticBackend {
 public:
  PetscBackend() {
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank_);
    MPI_Comm_size(PETSC_COMM_WORLD, &size_);
  }
  std::string name() const override { return "petsc"; }
  int ranks() const override { return size_; }
  int rank() const override { return rank_; }
  bool writes_files() const override { return rank_ == 0; }
  StaticResult solve(Body<float, 2>& b, const StaticSettings& s) override { return run(b, s); }
  StaticResult solve(Body<double, 2>& b, const StaticSettings& s) override { return run(b, s); }
  StaticResult solve(Body<float, 3>& b, const StaticSettings& s) override { return run(b, s); }
  StaticResult solve(Body<double, 3>& b, const StaticSettings& s) override { return run(b, s); }
  const std::vector<std::size_t>& owned_cells() const override { return outcome_.owned; }
  std::optional<double> stability_limit() const override { return outcome_.stability_limit; }
  void barrier() override { MPI_Barrier(PETSC_COMM_WORLD); }
  int first_refusing_rank(bool accepted) override {
    const int mine = accepted ? size_ : rank_;
    MPI_Allreduce(&mine, &refusing_, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD);
    if (refusing_ == size_) refusing_ = -1;
    known_ = true;
    return refusing_;
  }
  bool acceptance_known() const override { return known_; }
  int refusing_rank() const override { return refusing_; }
  void broadcast(std::vector<double>& values) override {
    unsigned long long n = values.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, PETSC_COMM_WORLD);
    values.resize(std::size_t(n));
    MPI_Bcast(values.data(), int(n), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  }
  void partition(int dimension, int reach, const LatticeCell& lo, const LatticeCell& hi, LatticeCell& part_lo,
                 LatticeCell& part_hi) override {
    const int unknowns = dimension == 3 ? 6 : 3;
    partition_ = std::make_unique<LatticePartition>(PETSC_COMM_WORLD, dimension, lo, hi, unknowns, reach);
    const int halo = rank_halo(reach);
    const LatticeCell a = partition_->owned_min(), b = partition_->owned_max();
    part_lo = {std::max(lo.i, a.i - halo), std::max(lo.j, a.j - halo),
               dimension == 3 ? std::max(lo.k, a.k - halo) : 0};
    part_hi = {std::min(hi.i, b.i - 1 + halo), std::min(hi.j, b.j - 1 + halo),
               dimension == 3 ? std::min(hi.k, b.k - 1 + halo) : 0};
  }

 private:
  template <class B>
  StaticResult run(B& body, const StaticSettings& settings) {
    return solve_static_petsc(body, settings, PETSC_COMM_WORLD, partition_.get(), &outcome_);
  }
  int rank_ = 0, size_ = 1;
  bool known_ = false;
  int refusing_ = -1;
  RankOutcome outcome_;
  std::unique_ptr<LatticePartition> partition_;  // of the last partition(), for the solves
};

}  // namespace

std::unique_ptr<StaticBackend> petsc_backend() { return std::make_unique<PetscBackend>(); }

void abort_all(int code) {
  MPI_Abort(PETSC_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace mpstopo::distributed
