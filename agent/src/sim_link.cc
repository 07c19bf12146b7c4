#include "sim_link.h"

#include "absl/strings/match.h"
#include "ella/client/memory_client.h"
#include "grpcpp/grpcpp.h"

namespace ella::agent {

SimLink::SimLink(const SimLinkConfig& config, const std::atomic<bool>* stop)
    : config_(config), stop_(stop) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);  // a 1024 x 1024 observation is ~12 MB
  stub_ = sim::v1::Simulator::NewStub(
      grpc::CreateCustomChannel(config_.target, grpc::InsecureChannelCredentials(), args));
}

template <typename Request, typename Response>
absl::StatusOr<Response> SimLink::Call(const std::string& what,
                                       grpc::Status (sim::v1::Simulator::Stub::*method)(
                                           grpc::ClientContext*, const Request&, Response*),
                                       const Request& request) {
  return WithRetries(config_.retry, absl::StrCat("simulator ", config_.target, ": ", what), stop_,
                     [&]() -> absl::StatusOr<Response> {
                       grpc::ClientContext context;
                       context.set_deadline(absl::ToChronoTime(absl::Now() + config_.call_timeout));
                       Response response;
                       absl::Status status = client::FromGrpcStatus(
                           (stub_.get()->*method)(&context, request, &response));
                       if (!status.ok()) return status;
                       return response;
                     });
}

absl::StatusOr<sim::v1::JoinResponse> SimLink::Join() {
  sim::v1::JoinRequest request;
  request.set_agent_name(config_.agent_name);
  *request.mutable_camera() = config_.camera;
  return Call("Join", &sim::v1::Simulator::Stub::Join, request);
}

absl::StatusOr<sim::v1::Observation> SimLink::Step(const sim::v1::Action& action) {
  sim::v1::StepRequest request;
  request.set_agent_name(config_.agent_name);
  *request.mutable_action() = action;
  absl::StatusOr<sim::v1::StepResponse> stepped =
      Call("Step", &sim::v1::Simulator::Stub::Step, request);
  if (!stepped.ok() && absl::IsFailedPrecondition(stepped.status()) &&
      absl::StrContains(stepped.status().message(), "join first")) {
    // The simulator restarted and forgot us: join again, then act.
    absl::StatusOr<sim::v1::JoinResponse> joined = Join();
    if (!joined.ok() && !absl::IsAlreadyExists(joined.status())) return joined.status();
    stepped = Call("Step", &sim::v1::Simulator::Stub::Step, request);
  }
  if (!stepped.ok()) return stepped.status();
  return std::move(*stepped->mutable_observation());
}

absl::Status SimLink::Leave() {
  sim::v1::LeaveRequest request;
  request.set_agent_name(config_.agent_name);
  return Call("Leave", &sim::v1::Simulator::Stub::Leave, request).status();
}

absl::StatusOr<sim::v1::Character> SimLink::GetCharacter() {
  sim::v1::GetCharacterRequest request;
  request.set_agent_name(config_.agent_name);
  return Call("GetCharacter", &sim::v1::Simulator::Stub::GetCharacter, request);
}

absl::StatusOr<std::string> SimLink::GetTownJson() {
  absl::StatusOr<sim::v1::GetTownResponse> town =
      Call("GetTown", &sim::v1::Simulator::Stub::GetTown, sim::v1::GetTownRequest());
  if (!town.ok()) return town.status();
  return std::move(*town->mutable_town_json());
}

}  // namespace ella::agent
