#pragma once
// An enumeration's names, written once as a table: NameOf and ParseName read it both ways, and
// a parse error lists every name.
#include <cstddef>
#include <string>

#include "core/result.h"

namespace qocsim::core {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

template <typename E, std::size_t N>
const char* NameOf(const EnumName<E> (&names)[N], E value) {
  for (const auto& n : names) {
    if (n.value == value) return n.name;
  }
  return "unknown";
}

// "'<text>' is not a <what> (a, b, c)" ("an" before a vowel).
template <typename E, std::size_t N>
Result<E> ParseName(const EnumName<E> (&names)[N], const std::string& text, const char* what) {
  std::string list;
  for (const auto& n : names) {
    if (text == n.name) return n.value;
    list += (list.empty() ? "" : ", ") + std::string(n.name);
  }
  const bool vowel = std::string("aeiou").find(what[0]) != std::string::npos;
  return BadInput("'" + text + "' is not " + (vowel ? "an " : "a ") + what + " (" + list + ")");
}

}  // namespace qocsim::core
