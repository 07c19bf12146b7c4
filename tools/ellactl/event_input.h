#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "args.h"
#include "ella/memory/v1/episodic_memory.pb.h"

namespace ella::tools {

/// One event from `events add` flags (--time, --location, --place, --description, --image, ...).
absl::StatusOr<ella::memory::v1::Event> EventFromArgs(const cli::Args& args);

/// Events from a JSON-lines file, one object per line:
///   {"time": "2025-05-01T09:00:00Z", "location": [x, y, z], "place": "...",
///    "description": "...", "image": "relative/or/absolute.png", "kind": "...",
///    "names": ["..."], "attributes": {"k": "v"}, "text_embedding": [...],
///    "image_embedding": [...]}
/// Only "time" is required; unknown keys are errors (they are usually typos). Blank lines and
/// lines starting with '#' are skipped. Errors name the file and line.
absl::StatusOr<std::vector<ella::memory::v1::Event>> EventsFromJsonLines(const std::string& path);

}  // namespace ella::tools
