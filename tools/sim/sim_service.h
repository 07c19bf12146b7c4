// The ella.sim.v1.Simulator gRPC service over a Simulation: validation and translation only.
#pragma once

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "ella/sim/v1/simulator.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "simulation.h"

namespace ella::sim {

// Message <-> simulation types; exposed for tests and the bridge's reference mapping.
absl::StatusOr<Action> ActionFromProto(const v1::Action& action);
absl::StatusOr<CameraConfig> CameraFromProto(const v1::CameraSpec& spec,
                                             const CameraConfig& defaults);
void ObservationToProto(const Observation& obs, const Town& town, double fov_deg,
                        v1::Observation* out);
void CharacterToProto(const Character& c, v1::Character* out);

class SimulatorService final : public v1::Simulator::Service {
 public:
  explicit SimulatorService(Simulation* simulation) : simulation_(simulation) {}
  Simulation* simulation() const { return simulation_; }

  grpc::Status Join(grpc::ServerContext*, const v1::JoinRequest*, v1::JoinResponse*) override;
  grpc::Status Step(grpc::ServerContext*, const v1::StepRequest*, v1::StepResponse*) override;
  grpc::Status Leave(grpc::ServerContext*, const v1::LeaveRequest*, v1::LeaveResponse*) override;
  grpc::Status Reset(grpc::ServerContext*, const v1::ResetRequest*, v1::ResetResponse*) override;
  grpc::Status Observe(grpc::ServerContext*, const v1::ObserveRequest*, v1::WorldState*) override;
  grpc::Status GetCharacter(grpc::ServerContext*, const v1::GetCharacterRequest*,
                            v1::Character*) override;
  grpc::Status SetCommunityGoal(grpc::ServerContext*, const v1::SetCommunityGoalRequest*,
                                v1::Character*) override;
  grpc::Status GetTown(grpc::ServerContext*, const v1::GetTownRequest*,
                       v1::GetTownResponse*) override;

 private:
  Simulation* simulation_;
};

// A running simulator server on `listen` (host:port; port 0 picks one).
class SimServer {
 public:
  static absl::StatusOr<std::unique_ptr<SimServer>> Start(Simulation* simulation,
                                                          const std::string& listen);
  int port() const { return port_; }
  void Wait() { server_->Wait(); }
  void Shutdown();

 private:
  SimServer(Simulation* simulation) : service_(simulation) {}
  SimulatorService service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace ella::sim
