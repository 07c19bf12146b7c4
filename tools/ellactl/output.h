#pragma once

#include <google/protobuf/message.h>

#include <ostream>
#include <string>
#include <vector>

namespace ella::tools {

/// A plain-text table with columns sized to their contents, for people.
class Table {
 public:
  explicit Table(std::vector<std::string> headers);
  void AddRow(std::vector<std::string> cells);
  void Print(std::ostream& out) const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

/// One message as one line of JSON (proto3 JSON mapping, field names in lowerCamelCase as every
/// protobuf JSON parser expects).
std::string ToJsonLine(const google::protobuf::Message& message);

/// `text` cut to at most `max_chars` bytes (on a UTF-8 boundary), with "..." when cut.
std::string Truncate(const std::string& text, size_t max_chars);

}  // namespace ella::tools
