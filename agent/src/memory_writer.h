#pragma once

// When the agent writes an episodic event (paper section 4.2): an agent or object comes into
// view that it has not seen for a while, it enters or leaves a place, it hears a line, an
// action ends, or a conversation finishes (its summary, the participants as names). Visual
// events carry the frame as their image; the server embeds it.
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "ella/memory/v1/episodic_memory.pb.h"
#include "ella/sim/v1/simulator.pb.h"
#include "perception_step.h"

namespace ella::agent {

namespace v1 = ::ella::memory::v1;

struct MemoryWriterConfig {
  /// An agent or object in view again after this long out of view is news again.
  absl::Duration seen_again_after = absl::Minutes(30);
  bool images = true;  ///< attach the RGB frame (PNG) to events of what was seen
};

/// The simulator's clock ("2024-06-03T08:00:00", the town's time zone: UTC).
absl::StatusOr<absl::Time> SimTimeOf(const sim::v1::Observation& observation);

/// One agent's event writer; remembers, between steps, what it has just seen.
class MemoryWriter {
 public:
  MemoryWriter(std::string self, const MemoryWriterConfig& config = {});

  /// The events of one step: what came into view, a place entered or left, lines heard.
  std::vector<v1::Event> EventsOf(const sim::v1::Observation& observation,
                                  const FramePerception& seen, absl::Time now);
  /// A conversation's summary, with its participants as names.
  v1::Event ConversationEvent(const std::string& summary,
                              const std::vector<std::string>& participants,
                              const sim::v1::Observation& where, absl::Time now) const;
  /// An action that ended ("bought seeds at the Corner Shop").
  v1::Event ActionEvent(const std::string& description, const sim::v1::Observation& where,
                        absl::Time now) const;

 private:
  /// An event at the observation's pose and place.
  v1::Event At(const sim::v1::Observation& where, absl::Time now, std::string kind,
               std::string description) const;
  /// Whether `name` is news now, marking it seen.
  bool News(const std::string& name, absl::Time now);

  std::string self_;
  MemoryWriterConfig config_;
  std::map<std::string, absl::Time> last_seen_;
  bool started_ = false;
  std::string place_;
};

}  // namespace ella::agent
