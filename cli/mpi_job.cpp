// mpi_job.h with MPI (GEOTRACE_MPI on).
#include "mpi_job.h"

#include <mpi.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include "geotrace/formats/atomic_file.h"
#include "geotrace/mesh/errors.h"
#include "options.h"

namespace geotrace::cli::mpi {

namespace {

// What a launcher sets in every rank's environment: Open MPI's mpirun, PMIx (mpirun, srun
// --mpi=pmix) and PMI-2 (srun, MPICH). Without one of them the program never touches MPI.
constexpr const char* kLauncherVariables[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"};
// The signals by which a launcher stops the ranks of a failed or cancelled job.
constexpr int kStopSignals[] = {SIGTERM, SIGINT, SIGHUP};
constexpr int kSignalExitBase = 128;  // a shell's exit status for a process ended by a signal

struct State {
  bool initialized = false;
  int rank = 0, size = 1;
  bool sharing = false, started = false;
  long root_pid = 0;
  std::mutex mutex;  // guards temporaries, read by the signal thread
  std::vector<std::filesystem::path> temporaries;
};

State& state() {
  static State s;
  return s;
}

bool launched_by_mpi() {
  for (const char* name : kLauncherVariables)
    if (std::getenv(name)) return true;
  return false;
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : kStopSignals) sigaddset(&set, s);
  return set;
}

void remove_temporaries() {
  State& s = state();
  const std::lock_guard lock(s.mutex);
  std::error_code ec;
  for (const std::filesystem::path& p : s.temporaries) std::filesystem::remove_all(p, ec);
}

// Waits for a stop signal (blocked in every thread, so only this one receives it), then removes
// the temporaries and ends the process as the signal would have.
void watch_stop_signals() {
  const sigset_t set = stop_signals();
  int signal = 0;
  if (sigwait(&set, &signal) != 0) return;
  remove_temporaries();
  std::_Exit(kSignalExitBase + signal);
}

// The first rank that failed (size() when none did), and its error, broadcast from it: the one
// vote every rank takes part in before work starts.
struct Vote {
  int first_failed;
  int code = 0;
  std::string kind, message;
};

Vote vote(bool failed, const char* kind, const std::string& message, int code) {
  State& s = state();
  const int mine = failed ? s.rank : s.size;
  Vote v{s.size};
  MPI_Allreduce(&mine, &v.first_failed, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (v.first_failed == s.size) return v;
  const bool sender = s.rank == v.first_failed;
  int sizes[3] = {code, sender ? int(std::string(kind).size()) : 0, sender ? int(message.size()) : 0};
  MPI_Bcast(sizes, 3, MPI_INT, v.first_failed, MPI_COMM_WORLD);
  v.code = sizes[0];
  v.kind = sender ? std::string(kind) : std::string(std::size_t(sizes[1]), ' ');
  v.message = sender ? message : std::string(std::size_t(sizes[2]), ' ');
  MPI_Bcast(v.kind.data(), sizes[1], MPI_CHAR, v.first_failed, MPI_COMM_WORLD);
  MPI_Bcast(v.message.data(), sizes[2], MPI_CHAR, v.first_failed, MPI_COMM_WORLD);
  if (s.rank == 0) report(v.kind.c_str(), v.message, v.code);
  s.started = true;  // voted: nothing more is collective
  return v;
}

}  // namespace

Session::Session(int& argc, char**& argv) {
  if (!launched_by_mpi()) return;
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before MPI starts its threads: they inherit the mask
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_MULTIPLE, &provided);
  State& s = state();
  s.initialized = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s.size);
  s.root_pid = long(::getpid());
  MPI_Bcast(&s.root_pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  std::thread(watch_stop_signals).detach();
  if (provided < MPI_THREAD_MULTIPLE && s.size > 1) {
    if (s.rank == 0)
      report("error", "the MPI library offers no MPI_THREAD_MULTIPLE, which geotrace trace under mpirun needs",
             exit_input_error);
    MPI_Finalize();
    std::exit(exit_input_error);
  }
}

Session::~Session() {
  if (state().initialized) MPI_Finalize();
}

bool active() { return state().size > 1; }
int rank() { return state().rank; }
int size() { return state().size; }
void set_sharing(bool sharing) { state().sharing = sharing && active(); }
bool sharing() { return state().sharing; }

void agree_to_start() {
  if (!sharing() || state().started) return;
  const Vote v = vote(false, "", "", 0);
  state().started = true;
  if (v.first_failed != size()) throw StartRefused{v.code};
}

int exit_after_error(const char* kind, const std::string& message, int code) {
  if (!sharing()) return report(kind, message, code);
  if (state().started) fail_run(kind, message, code);
  return vote(true, kind, message, code).code;
}

void fail_run(const char* kind, const std::string& message, int code) {
  report(kind, message, code);
  remove_temporaries();
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

void fail_run_with_current_exception() {
  try {
    throw;
  } catch (const Error& e) {
    fail_run("error", e.what(), exit_input_error);
  } catch (const std::exception& e) {
    fail_run("internal error", e.what(), exit_input_error);
  } catch (...) {
    fail_run("internal error", "unknown exception", exit_input_error);
  }
}

void remove_temporaries_on_failure(const std::vector<std::string>& outputs) {
  State& s = state();
  const std::lock_guard lock(s.mutex);
  for (const std::string& out : outputs)
    if (!out.empty()) s.temporaries.push_back(temporary_path(out, s.root_pid));
}

void remove_on_failure(const std::filesystem::path& temporary) {
  State& s = state();
  const std::lock_guard lock(s.mutex);
  s.temporaries.push_back(temporary);
}

long root_pid() { return state().initialized ? state().root_pid : long(::getpid()); }

}  // namespace geotrace::cli::mpi
