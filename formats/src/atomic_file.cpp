#include "geotrace/formats/atomic_file.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>

#include "geotrace/mesh/errors.h"

namespace geotrace {

namespace fs = std::filesystem;

namespace {

// Through symbolic links: the file or folder they name (existing or not), not the link.
fs::path follow_links(fs::path target) {
  std::error_code ec;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) break;
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  return target;
}

// ".NAME.tmpPID" beside `target`.
fs::path temp_sibling(const fs::path& target, long pid) {
  std::string name(1, '.');  // appended piecewise: GCC 12 misreports `"." + std::string` (-Wrestrict)
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(pid);
  return target.parent_path() / name;
}

fs::path temp_sibling(const fs::path& target) { return temp_sibling(target, ::getpid()); }

// The file or folder `path` names: "out/" is the folder "out", links are followed.
fs::path named_target(const std::string& path) {
  fs::path target(path);
  if (!target.has_filename()) target = target.parent_path();
  return follow_links(target);
}

}  // namespace

fs::path temporary_path(const std::string& path, long pid) { return temp_sibling(named_target(path), pid); }

fs::path replaced_path(const std::string& path) { return named_target(path); }

bool written_in_place(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  return fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status);
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  fs::path target(path);
  if (fs::is_directory(target)) throw InputError(path + ": is a directory");
  if (written_in_place(path)) {
    std::ofstream out(target, std::ios::binary);
    if (!out) throw InputError(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
    write(out);
    out.flush();
    if (!out) throw InputError(path + ": write failed");
    return;
  }
  target = follow_links(target);  // replace the file a link names, not the link
  const fs::path temp = temp_sibling(target);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      fs::remove(temp, ec);
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(temp, ec);
      throw InputError(path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw InputError(path + ": cannot write (" + ec.message() + ")");
  }
}

AtomicFolder::AtomicFolder(const std::string& path, const std::function<bool(const fs::path&)>& replaceable)
    : path_(path), target_(named_target(path)) {
  std::error_code ec;
  const fs::file_status status = fs::status(target_, ec);
  if (fs::exists(status) && !fs::is_directory(status)) throw InputError(path_ + ": exists and is not a folder");
  if (fs::is_directory(status) && !fs::is_empty(target_, ec) && !replaceable(target_))
    throw InputError(path_ + ": is a folder of other files (not replaced)");
  temp_ = temp_sibling(target_);
  fs::remove_all(temp_, ec);  // a leftover of a killed run with the same process id
  if (!fs::create_directory(temp_, ec) || ec)
    throw InputError(path_ + ": cannot create the folder (" + (ec ? ec.message() : std::string("exists")) + ")");
}

AtomicFolder::~AtomicFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(temp_, ec);
}

void AtomicFolder::commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    // Swapped in one step (Linux renameat2), so readers see the old folder or the new one; where
    // the file system cannot swap, the old folder is moved aside first.
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      const fs::path old = temp_.string() + ".old";
      fs::rename(target_, old, ec);
      if (ec) throw InputError(path_ + ": cannot replace the folder (" + ec.message() + ")");
      fs::rename(temp_, target_, ec);
      if (ec) {
        fs::rename(old, target_, ec);
        throw InputError(path_ + ": cannot replace the folder");
      }
      committed_ = true;
      fs::remove_all(old, ec);
      return;
    }
    committed_ = true;
    fs::remove_all(temp_, ec);  // now the old folder
    return;
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw InputError(path_ + ": cannot write (" + ec.message() + ")");
  committed_ = true;
}

}  // namespace geotrace
