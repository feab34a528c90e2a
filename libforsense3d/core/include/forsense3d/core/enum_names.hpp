#pragma once
// The names enumerations carry in files and on the command line: one table per enumeration,
// each enumerator listed once, read both ways.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace forsense3d {

/// One enumerator and the name it is written as.
template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name `table` gives `value`; "?" where the table lists none (a value cast from a number).
template <class E, size_t N>
const char* NameOf(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// The names in `table`, joined with ", ": the choices an error lists.
template <class E, size_t N>
std::string NamesOf(const EnumName<E> (&table)[N]) {
  std::string out;
  for (const EnumName<E>& entry : table) out += (out.empty() ? "" : ", ") + std::string(entry.name);
  return out;
}

/// The enumerator `table` names `name`. Throws std::invalid_argument
/// `unknown WHAT "NAME" (one of: a, b, c)` where no entry has that name.
template <class E, size_t N>
E ValueOf(const EnumName<E> (&table)[N], const std::string& name, const char* what) {
  for (const EnumName<E>& entry : table)
    if (name == entry.name) return entry.value;
  throw std::invalid_argument("unknown " + std::string(what) + " \"" + name +
                              "\" (one of: " + NamesOf(table) + ")");
}

}  // namespace forsense3d
