// The processes of one run of the program: one, or the ranks of an MPI job (mpirun or srun
// started the program, in a build with GEOTRACE_MPI). Free of MPI's headers: the rest of the
// program asks only what is below; mpi_job.cpp implements it with MPI, mpi_job_off.cpp without.
//
// Under MPI, `geotrace trace` shares its batch among the ranks (mpi_trace.h); every other command
// runs on rank 0 alone. Errors: every rank runs the same checks on the same input, then all meet
// once (agree_to_start or exit_after_error) before any work, so they agree, rank 0 prints the one
// line and every rank exits with its code; a failure after that aborts the whole job
// (fail_run), and every rank removes the output's temporary files when the job is killed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace geotrace::cli::mpi {

// Started under MPI with more than one rank: MPI_Init_thread (MPI_THREAD_MULTIPLE: every rank's
// pipeline threads ask for work and send results while its main thread serves) and a thread that
// removes the registered temporaries on SIGTERM (how mpirun stops the survivors of a failed
// job). Otherwise nothing: the program is exactly the one-process program.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

bool active();  // more than one rank
int rank();     // 0 without MPI
int size();     // 1 without MPI
inline bool is_root() { return rank() == 0; }

// The command shares work among the ranks (trace): its errors before work are agreed on by all.
void set_sharing(bool sharing);
bool sharing();

// Thrown on a rank whose checks passed when another rank's failed: rank 0 has printed the first
// failing rank's error; exit with `code`.
struct StartRefused {
  int code;
};

// Collective, once per run, after every check: returns when every rank passed its checks, else
// throws StartRefused.
void agree_to_start();
// Collective, instead of agree_to_start, on a rank whose checks failed: rank 0 prints the first
// failing rank's error; returns its exit code. After the start, the error ends the job (fail_run).
int exit_after_error(const char* kind, const std::string& message, int code);
// A failure after the start: prints the error, removes the temporaries, aborts every rank.
[[noreturn]] void fail_run(const char* kind, const std::string& message, int code);
// The current exception (inside a catch block) as fail_run's error.
[[noreturn]] void fail_run_with_current_exception();

// Outputs the run writes through temporaries (atomic_file.h) named after rank 0's process: every
// rank removes them when the job is killed. Empty paths are skipped.
void remove_temporaries_on_failure(const std::vector<std::string>& outputs);
// A temporary of another name (mpi_trace.cpp's copy of standard output), removed likewise.
void remove_on_failure(const std::filesystem::path& temporary);
// Rank 0's process id, what the temporaries are named after (the program's own without MPI).
long root_pid();

}  // namespace geotrace::cli::mpi
