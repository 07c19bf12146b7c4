#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ella::cli {

/// Which options a command accepts: those taking a value and plain switches.
struct OptionSpec {
  std::set<std::string> with_value;  ///< e.g. "server", "time" (written --server X or --server=X)
  std::set<std::string> switches;    ///< e.g. "json", "read-only"
};

/// Command-line words split into positional arguments and options: the one parser of ellactl,
/// ella-bench, ella-crashtest and ella-sim. Options may come anywhere, as --name VALUE or
/// --name=VALUE; "--" ends option parsing; "-k N" is accepted for "--k N", -h for --help, and
/// an underscore in a name for a dash (--work_dir is --work-dir). An unknown option is an error
/// that suggests the nearest known one.
class Args {
 public:
  static absl::StatusOr<Args> Parse(const std::vector<std::string>& words, const OptionSpec& spec);

  const std::vector<std::string>& positional() const { return positional_; }
  /// Removes the first n positional arguments (the command's name words).
  void DropLeadingPositional(size_t n);
  bool Has(const std::string& name) const { return values_.contains(name); }
  /// The last value given for `name`.
  std::optional<std::string> Get(const std::string& name) const;
  /// Every value given for a repeatable option, in order.
  std::vector<std::string> GetAll(const std::string& name) const;
  /// The value of `name`, or `fallback` when it was not given.
  std::string GetOr(const std::string& name, const std::string& fallback) const;
  /// The value of `name` as a finite number, or `fallback`; INVALID_ARGUMENT naming the option
  /// for anything else.
  absl::StatusOr<double> GetNumber(const std::string& name, double fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
};

}  // namespace ella::cli
