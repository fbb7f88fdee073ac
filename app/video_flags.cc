#include "app/video_flags.h"

#include <CLI/CLI.hpp>
#include <string>
#include <type_traits>

#include "app/field_flags.h"

namespace qocsim::app {
namespace {

// The video field list (viz/video_options.h) as CLI11 options: a value per flag, a bool as a
// switch (--no-overlay).
struct VideoFlags {
  CLI::App& app;
  bool with_video_flag;

  template <typename T>
  void Field(const char* key, T& value, const core::fields::Kind<T>& kind, const char* help) {
    const std::string flag = FlagName(key);
    if (flag == "--video" && !with_video_flag) return;
    if constexpr (std::is_same_v<T, bool>) {
      app.add_flag(flag, value, help);
    } else {
      CLI::Option* option = app.add_option(flag, value, help);
      if (!kind.format(value).empty()) option->capture_default_str();  // not "" for a file
    }
  }
};

}  // namespace

void AddVideoOptions(CLI::App& app, viz::VideoOptions& v, bool with_video_flag) {
  VideoFlags flags{app, with_video_flag};
  viz::Fields(flags, v);
}

}  // namespace qocsim::app
