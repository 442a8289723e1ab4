// The end of an npy folder's writing, shared by the path and exponential-map writers (private
// to formats/).
#pragma once

#include <fstream>
#include <string>

#include "geotrace/formats/atomic_file.h"
#include "geotrace/mesh/errors.h"

namespace geotrace {

// Writes meta.json into the folder's temporary and renames the folder into place.
inline void commit_npy_folder(AtomicFolder& folder, const std::string& meta) {
  std::ofstream meta_file(folder.temp() / "meta.json");
  meta_file << meta;
  meta_file.close();
  if (!meta_file) throw InputError(folder.path() + ": write failed");
  folder.commit();
}

}  // namespace geotrace
