#pragma once

// Parsing and printing of the values people type: times, locations, numbers, key=value pairs.
#include <google/protobuf/timestamp.pb.h>

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/base/file.h"
#include "ella/memory/v1/types.pb.h"

namespace ella::tools {

/// "2025-05-01T09:00:00Z", "2025-05-01T09:00:00+02:00", "2025-05-01 09:00[:00]" (UTC) or
/// "@1746090000" (Unix seconds).
absl::StatusOr<google::protobuf::Timestamp> ParseTime(const std::string& text,
                                                      const std::string& option);
/// RFC 3339 in UTC, e.g. "2025-05-01T09:00:00Z".
std::string FormatTime(const google::protobuf::Timestamp& time);

/// "x,y" or "x,y,z" in metres (z defaults to 0).
absl::StatusOr<ella::memory::v1::Vec3> ParseLocation(const std::string& text,
                                                     const std::string& option);
std::string FormatLocation(const ella::memory::v1::Vec3& location);

absl::StatusOr<double> ParseDouble(const std::string& text, const std::string& option);
absl::StatusOr<uint64_t> ParseUint(const std::string& text, const std::string& option);
/// Comma-separated floats.
absl::StatusOr<std::vector<float>> ParseFloatList(const std::string& text,
                                                  const std::string& option);
/// Each "key=value" into a map.
absl::StatusOr<std::map<std::string, std::string>> ParsePairs(const std::vector<std::string>& pairs,
                                                              const std::string& option);

using ::ella::ReadFile;  // ella/base/file.h

}  // namespace ella::tools
