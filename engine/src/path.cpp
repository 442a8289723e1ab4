#include "geotrace/engine/path.h"

namespace geotrace {

const char* to_string(Termination t) noexcept {
  switch (t) {
    case Termination::length: return "length";
    case Termination::boundary: return "boundary";
    case Termination::max_steps: return "max_steps";
    case Termination::degenerate: return "degenerate";
  }
  return "degenerate";
}

}  // namespace geotrace
