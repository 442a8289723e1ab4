// The all-or-nothing file write every output of geotrace goes through.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace geotrace {

// Writes a file through `write` into a temporary file beside it, renamed over `path` only when
// everything was written: a failure never leaves a half-written file. A symbolic link is followed
// (the file it names is replaced, the link stays); a device, FIFO or socket (/dev/stdout) is
// written in place. Throws InputError naming the path when it cannot be written.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The temporary name write_file_atomically and AtomicFolder give `path` in the process `pid`:
// what another process removes when that one is killed (geotrace trace under MPI).
std::filesystem::path temporary_path(const std::string& path, long pid);
// A device, FIFO or socket (/dev/stdout, /dev/null), which write_file_atomically writes in place:
// renaming a temporary over it would replace the device node itself.
bool written_in_place(const std::string& path);
// The file write_file_atomically replaces for `path`: the one its symbolic links name.
std::filesystem::path replaced_path(const std::string& path);

// A folder built under a temporary name beside `path` (temp()) and renamed into place by
// commit(): a failure never leaves a half-written folder at `path`, and a folder that is never
// committed is removed. A folder already at `path` is replaced (swapped atomically where the file
// system can) only when it is empty or `replaceable` says it is a previous output; a symbolic
// link is followed. Throws InputError naming the path when the folder cannot be made.
class AtomicFolder {
 public:
  AtomicFolder(const std::string& path, const std::function<bool(const std::filesystem::path&)>& replaceable);
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  const std::string& path() const { return path_; }  // as given
  const std::filesystem::path& temp() const { return temp_; }
  void commit();

 private:
  std::string path_;  // as the user gave it, for messages
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

}  // namespace geotrace
