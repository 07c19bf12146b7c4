#pragma once

// The agent's connection to the simulator (ella.sim.v1.Simulator): every call with a deadline
// and retries while the simulator is unreachable; a Step after the simulator restarted joins
// again first.
#include <atomic>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "ella/sim/v1/simulator.grpc.pb.h"
#include "retry.h"

namespace ella::agent {

struct SimLinkConfig {
  std::string target = "127.0.0.1:50061";  ///< the simulator's address
  std::string agent_name;                  ///< the character this process plays
  sim::v1::CameraSpec camera;              ///< sent with Join
  /// Per call; a Step waits for the other agents, so this covers the simulator's step deadline.
  absl::Duration call_timeout = absl::Seconds(60);
  RetryPolicy retry;
};

class SimLink {
 public:
  SimLink(const SimLinkConfig& config, const std::atomic<bool>* stop);

  absl::StatusOr<sim::v1::JoinResponse> Join();
  /// The next observation after `action`. FAILED_PRECONDITION "the evaluation has finished"
  /// when the world stopped.
  absl::StatusOr<sim::v1::Observation> Step(const sim::v1::Action& action);
  absl::Status Leave();
  absl::StatusOr<sim::v1::Character> GetCharacter();
  absl::StatusOr<std::string> GetTownJson();

 private:
  template <typename Request, typename Response>
  absl::StatusOr<Response> Call(const std::string& what,
                                grpc::Status (sim::v1::Simulator::Stub::*method)(
                                    grpc::ClientContext*, const Request&, Response*),
                                const Request& request);

  SimLinkConfig config_;
  const std::atomic<bool>* stop_;
  std::unique_ptr<sim::v1::Simulator::Stub> stub_;
};

}  // namespace ella::agent
