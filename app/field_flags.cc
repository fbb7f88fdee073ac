#include "app/field_flags.h"

#include <algorithm>

namespace qocsim::app {

std::string FlagName(const std::string& key) {
  std::string flag = key;
  std::replace(flag.begin(), flag.end(), '_', '-');
  std::replace(flag.begin(), flag.end(), '.', '-');
  return "--" + flag;
}

std::string FlagBinder::Describe(const char* help, const std::string& value) {
  const std::string text = help;
  return value.empty() ? text : text + " (default " + value + ")";
}

}  // namespace qocsim::app
