#include "values.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"

namespace ella::tools {
namespace {

absl::Status Bad(const std::string& option, const std::string& text, absl::string_view expected) {
  return absl::InvalidArgumentError(
      absl::StrCat("--", option, ": cannot read \"", text, "\" as ", expected));
}

}  // namespace

absl::StatusOr<google::protobuf::Timestamp> ParseTime(const std::string& text,
                                                      const std::string& option) {
  absl::Time time;
  bool parsed = false;
  if (!text.empty() && text[0] == '@') {
    int64_t seconds = 0;
    if (absl::SimpleAtoi(text.substr(1), &seconds)) {
      time = absl::FromUnixSeconds(seconds);
      parsed = true;
    }
  } else {
    std::string error;
    for (const char* format : {absl::RFC3339_full, "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M",
                               "%Y-%m-%dT%H:%M:%S", "%Y-%m-%d"}) {
      if (absl::ParseTime(format, text, absl::UTCTimeZone(), &time, &error)) {
        parsed = true;
        break;
      }
    }
  }
  if (!parsed) return Bad(option, text, "a time (e.g. 2025-05-01T09:00:00Z or @1746090000)");
  const int64_t micros = absl::ToUnixMicros(time);
  google::protobuf::Timestamp out;
  out.set_seconds(static_cast<int64_t>(std::floor(static_cast<double>(micros) / 1e6)));
  out.set_nanos(static_cast<int32_t>((micros - out.seconds() * 1000000) * 1000));
  return out;
}

std::string FormatTime(const google::protobuf::Timestamp& time) {
  const absl::Time t = absl::FromUnixSeconds(time.seconds()) + absl::Nanoseconds(time.nanos());
  return absl::FormatTime(time.nanos() == 0 ? "%Y-%m-%dT%H:%M:%SZ" : "%Y-%m-%dT%H:%M:%E3SZ", t,
                          absl::UTCTimeZone());
}

absl::StatusOr<ella::memory::v1::Vec3> ParseLocation(const std::string& text,
                                                     const std::string& option) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  double xyz[3] = {0, 0, 0};
  if (parts.size() < 2 || parts.size() > 3) return Bad(option, text, "x,y or x,y,z");
  for (size_t i = 0; i < parts.size(); ++i) {
    if (!absl::SimpleAtod(parts[i], &xyz[i]) || !std::isfinite(xyz[i])) {
      return Bad(option, text, "x,y or x,y,z with finite numbers");
    }
  }
  ella::memory::v1::Vec3 v;
  v.set_x(xyz[0]);
  v.set_y(xyz[1]);
  v.set_z(xyz[2]);
  return v;
}

std::string FormatLocation(const ella::memory::v1::Vec3& location) {
  return absl::StrFormat("(%.1f, %.1f, %.1f)", location.x(), location.y(), location.z());
}

absl::StatusOr<double> ParseDouble(const std::string& text, const std::string& option) {
  double v = 0;
  if (!absl::SimpleAtod(text, &v) || !std::isfinite(v)) return Bad(option, text, "a number");
  return v;
}

absl::StatusOr<uint64_t> ParseUint(const std::string& text, const std::string& option) {
  uint64_t v = 0;
  if (!absl::SimpleAtoi(text, &v)) return Bad(option, text, "a non-negative integer");
  return v;
}

absl::StatusOr<std::vector<float>> ParseFloatList(const std::string& text,
                                                  const std::string& option) {
  std::vector<float> values;
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    float v = 0;
    if (!absl::SimpleAtof(part, &v)) return Bad(option, text, "comma-separated numbers");
    values.push_back(v);
  }
  return values;
}

absl::StatusOr<std::map<std::string, std::string>> ParsePairs(const std::vector<std::string>& pairs,
                                                              const std::string& option) {
  std::map<std::string, std::string> out;
  for (const std::string& pair : pairs) {
    const size_t eq = pair.find('=');
    if (eq == std::string::npos || eq == 0) return Bad(option, pair, "key=value");
    out[pair.substr(0, eq)] = pair.substr(eq + 1);
  }
  return out;
}

}  // namespace ella::tools
