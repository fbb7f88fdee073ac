#pragma once
// Binds a field list (core/fields.h) to command-line flags: key "q_ul" is flag "--q-ul", sections
// are flattened ("backhaul.sigma" is "--sigma") except the measured link's directions
// ("uplink.law" is "--uplink-law"), the default in the help is the config's own.
// A value that does not parse is kept as the first error, naming its flag, and reported after
// CLI11 has parsed the line (exit 2, nothing written).
#include <CLI/CLI.hpp>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/fields.h"
#include "core/result.h"

namespace qocsim::app {

// The flag of a library field: "q_ul" -> "--q-ul", "on_loss.timeout" -> "--on-loss-timeout".
std::string FlagName(const std::string& key);

class FlagBinder {
 public:
  // `skip`: keys this command sets itself (qocsim paper sweeps pattern and sigma).
  FlagBinder(CLI::App& app, std::shared_ptr<core::Status> error, std::set<std::string> skip = {})
      : app_(app), error_(std::move(error)), skip_(std::move(skip)) {}

  template <typename F>
  void Section(const char* name, F&& visit) {
    const std::string outer = prefix_;
    if (const std::string inner = core::fields::SectionPrefix(name); !inner.empty())
      prefix_ = inner;
    visit();
    prefix_ = outer;
  }

  template <typename T>
  void Field(const char* key, T& value, const core::fields::Kind<T>& kind, const char* help) {
    if (skip_.count(key)) return;
    const std::string flag = FlagName(prefix_ + key);
    auto error = error_;
    app_.add_option_function<std::string>(
            flag,
            [&value, kind, flag, error](const std::string& text) {
              auto parsed = kind.parse(text);
              if (!parsed.ok())
                return Keep(*error, core::BadInput(parsed.error().message, core::AtFlag(flag)));
              value = *parsed;
            },
            Describe(help, kind.format(value)))
        ->type_name("VALUE");
  }

  template <typename T>
  void List(const char* key, std::vector<T>& values, const core::fields::Kind<T>& kind,
            const char* help) {
    if (skip_.count(key)) return;
    const std::string flag = FlagName(prefix_ + key);
    std::string defaults;
    for (const T& v : values) defaults += (defaults.empty() ? "" : ",") + kind.format(v);
    auto error = error_;
    app_.add_option_function<std::vector<std::string>>(
            flag,
            [&values, kind, flag, error](const std::vector<std::string>& texts) {
              values.clear();
              for (const std::string& text : texts) {
                auto parsed = kind.parse(text);
                if (!parsed.ok())
                  return Keep(*error, core::BadInput(parsed.error().message, core::AtFlag(flag)));
                values.push_back(*parsed);
              }
            },
            Describe(help, defaults))
        ->delimiter(',')
        ->type_name("VALUE,...");
  }

 private:
  static void Keep(core::Status& error, core::Error e) {
    if (error.ok()) error = std::move(e);
  }
  static std::string Describe(const char* help, const std::string& value);

  CLI::App& app_;
  std::shared_ptr<core::Status> error_;
  std::set<std::string> skip_;
  std::string prefix_;  // of the current prefixed section
};

}  // namespace qocsim::app
