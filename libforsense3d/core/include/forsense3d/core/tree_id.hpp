// How trees are named: the tags foresters write on them ("17", "A-17", "plot3-042").
#pragma once

#include <string>

namespace forsense3d {

using TreeId = std::string;

/// True for a tag that is a plain non-negative number of at most 9 digits without a leading
/// zero ("17"; not "017", "A-17"): files write such tags as JSON numbers, as synthetic captures
/// number their trees, and read them back as the same text.
inline bool IsNumericTreeId(const TreeId& id) {
  return !id.empty() && id.size() < 10 && id.find_first_not_of("0123456789") == std::string::npos &&
         (id[0] != '0' || id.size() == 1);
}

}  // namespace forsense3d
