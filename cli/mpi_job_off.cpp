// mpi_job.h without MPI (GEOTRACE_MPI off): one process, and nothing of MPI is ever called.
#include <unistd.h>

#include <stdexcept>

#include "mpi_job.h"
#include "options.h"

namespace geotrace::cli::mpi {

Session::Session(int&, char**&) {}
Session::~Session() = default;
bool active() { return false; }
int rank() { return 0; }
int size() { return 1; }
void set_sharing(bool) {}
bool sharing() { return false; }
void agree_to_start() {}
int exit_after_error(const char* kind, const std::string& message, int code) { return report(kind, message, code); }
void fail_run(const char*, const std::string& message, int) { throw std::logic_error("fail_run without MPI: " + message); }
void fail_run_with_current_exception() { throw std::logic_error("fail_run without MPI"); }
void remove_temporaries_on_failure(const std::vector<std::string>&) {}
void remove_on_failure(const std::filesystem::path&) {}
long root_pid() { return long(::getpid()); }

}  // namespace geotrace::cli::mpi
