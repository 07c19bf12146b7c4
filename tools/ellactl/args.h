#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ella::tools {

/// Which options a command accepts: those taking a value and plain switches.
struct OptionSpec {
  std::set<std::string> with_value;  ///< e.g. "server", "time" (written --server X or --server=X)
  std::set<std::string> switches;    ///< e.g. "json", "read-only"
};

/// Command-line words split into positional arguments and options. Options may come anywhere;
/// "--" ends option parsing; "-k N" is accepted for "--k N", and -h for --help.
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

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
};

}  // namespace ella::tools
