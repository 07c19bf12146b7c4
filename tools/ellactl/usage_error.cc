#include "absl/strings/cord.h"
#include "commands.h"

namespace ella::tools {
namespace {

// Marks a status as a command-line mistake, so main prints the command's usage (exit 2).
constexpr char kUsagePayload[] = "type.ella.dev/ellactl.usage";

}  // namespace

absl::Status UsageError(absl::string_view message) {
  absl::Status status = absl::InvalidArgumentError(message);
  status.SetPayload(kUsagePayload, absl::Cord("1"));
  return status;
}

bool IsUsageError(const absl::Status& status) {
  return status.GetPayload(kUsagePayload).has_value();
}

}  // namespace ella::tools
