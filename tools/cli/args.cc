#include "args.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "nearest_word.h"

namespace ella::cli {

absl::StatusOr<Args> Args::Parse(const std::vector<std::string>& words, const OptionSpec& spec) {
  Args args;
  bool options_done = false;
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    if (options_done || word.size() < 2 || word[0] != '-' ||
        (word[1] != '-' && !std::isalpha(static_cast<unsigned char>(word[1])))) {
      args.positional_.push_back(word);  // includes negative numbers such as -3.5
      continue;
    }
    if (word == "--") {
      options_done = true;
      continue;
    }
    std::string name = word.substr(word[1] == '-' ? 2 : 1);
    if (IsHelpWord(word) && spec.switches.contains("help")) name = "help";
    std::optional<std::string> value;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
    }
    std::replace(name.begin(), name.end(), '_', '-');
    if (spec.switches.contains(name)) {
      if (value) return absl::InvalidArgumentError(absl::StrCat("--", name, " takes no value"));
      args.values_[name].push_back("true");
      continue;
    }
    if (!spec.with_value.contains(name)) {
      std::vector<std::string> known(spec.with_value.begin(), spec.with_value.end());
      known.insert(known.end(), spec.switches.begin(), spec.switches.end());
      const std::optional<std::string> near = NearestWord(name, known);
      return absl::InvalidArgumentError(absl::StrCat(
          "unknown option --", name, near ? absl::StrCat("; did you mean --", *near, "?") : ""));
    }
    if (!value) {
      if (i + 1 >= words.size()) {
        return absl::InvalidArgumentError(absl::StrCat("--", name, " needs a value"));
      }
      value = words[++i];
    }
    args.values_[name].push_back(*value);
  }
  return args;
}

void Args::DropLeadingPositional(size_t n) {
  positional_.erase(positional_.begin(),
                    positional_.begin() + static_cast<ptrdiff_t>(std::min(n, positional_.size())));
}

std::optional<std::string> Args::Get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::GetAll(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>() : it->second;
}

std::string Args::GetOr(const std::string& name, const std::string& fallback) const {
  return Get(name).value_or(fallback);
}

absl::StatusOr<double> Args::GetNumber(const std::string& name, double fallback) const {
  const std::optional<std::string> value = Get(name);
  if (!value) return fallback;
  double number = 0.0;
  if (!absl::SimpleAtod(*value, &number) || !std::isfinite(number)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", name, ": expected a number, got \"", *value, "\""));
  }
  return number;
}

}  // namespace ella::cli
