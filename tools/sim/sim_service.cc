#include "sim_service.h"

#include <cstring>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::sim {
namespace {

grpc::Status ToGrpc(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()));
}

v1::ActionStatus StatusToProto(ActionStatus s) {
  switch (s) {
    case ActionStatus::kSuccess:
      return v1::SUCCESS;
    case ActionStatus::kOngoing:
      return v1::ONGOING;
    case ActionStatus::kCollide:
      return v1::COLLIDE;
    case ActionStatus::kFail:
    default:
      return v1::FAIL;
  }
}

void PoseToProto(const Agent& a, v1::Pose* out) {
  out->mutable_position()->set_x(a.position.x);
  out->mutable_position()->set_y(a.position.y);
  out->mutable_position()->set_z(0);
  out->set_yaw_deg(a.yaw_deg);
}

void HandsToProto(const Agent& a, google::protobuf::RepeatedPtrField<v1::HeldObject>* out) {
  for (int h = 0; h < 2; ++h)
    if (a.hands[h].id != 0) {
      v1::HeldObject* held = out->Add();
      held->set_hand(h);
      held->set_name(a.hands[h].name);
      held->set_item_id(a.hands[h].id);
    }
}

}  // namespace

absl::StatusOr<Action> ActionFromProto(const v1::Action& in) {
  Action a;
  switch (in.kind_case()) {
    case v1::Action::kMoveForward:
      a.kind = ActionKind::kMoveForward;
      a.amount = in.move_forward().distance_m();
      break;
    case v1::Action::kTurnLeft:
      a.kind = ActionKind::kTurnLeft;
      a.amount = in.turn_left().degrees();
      break;
    case v1::Action::kTurnRight:
      a.kind = ActionKind::kTurnRight;
      a.amount = in.turn_right().degrees();
      break;
    case v1::Action::kEnter:
      a.kind = ActionKind::kEnter;
      a.text = in.enter().place();
      break;
    case v1::Action::kExit:
      a.kind = ActionKind::kExit;
      break;
    case v1::Action::kPick:
      a.kind = ActionKind::kPick;
      a.hand = static_cast<int>(std::min<uint32_t>(in.pick().hand(), 2));
      a.text = in.pick().item();
      break;
    case v1::Action::kPut:
      a.kind = ActionKind::kPut;
      a.hand = static_cast<int>(std::min<uint32_t>(in.put().hand(), 2));
      break;
    case v1::Action::kConverse:
      a.kind = ActionKind::kConverse;
      a.text = in.converse().message();
      a.amount = in.converse().range_m();
      break;
    case v1::Action::kWait:
      a.kind = ActionKind::kWait;
      break;
    case v1::Action::KIND_NOT_SET:
      a.kind = ActionKind::kNone;
      break;
  }
  return a;
}

absl::StatusOr<CameraConfig> CameraFromProto(const v1::CameraSpec& spec,
                                             const CameraConfig& defaults) {
  CameraConfig c = defaults;
  if (spec.width() > 1024) return absl::InvalidArgumentError("camera.width: expected 1..1024");
  if (spec.height() > 1024) return absl::InvalidArgumentError("camera.height: expected 1..1024");
  if (spec.width()) c.width = static_cast<int>(spec.width());
  if (spec.height()) c.height = static_cast<int>(spec.height());
  if (spec.fov_deg() != 0) c.fov_deg = spec.fov_deg();
  c.rgb = spec.rgb();
  c.depth = spec.depth();
  c.segmentation = spec.segmentation();
  RETURN_IF_ERROR(ValidateCamera(c));
  return c;
}

void CharacterToProto(const Character& c, v1::Character* out) {
  out->set_name(c.name);
  out->set_age(static_cast<uint32_t>(std::max(0, c.age)));
  out->set_occupation(c.occupation);
  out->set_values(c.values);
  out->set_hobbies(c.hobbies);
  out->set_lifestyle(c.lifestyle);
  out->set_community_goal(c.community_goal);
  out->set_cash(c.cash);
  out->set_residence(c.residence);
  for (const std::string& p : c.known_places) out->add_known_places(p);
  for (const std::string& a : c.familiar_agents) out->add_familiar_agents(a);
  out->set_group(c.group);
  out->set_appearance(c.appearance);
}

void ObservationToProto(const Observation& obs, const Town& town, double fov_deg,
                        v1::Observation* out) {
  const Frame& f = obs.frame;
  out->set_width(static_cast<uint32_t>(f.width));
  out->set_height(static_cast<uint32_t>(f.height));
  // Little-endian hosts only (x86-64, aarch64): the arrays go out as they are in memory.
  if (!f.rgb.empty()) out->set_rgb(f.rgb.data(), f.rgb.size());
  if (!f.depth.empty()) out->set_depth(f.depth.data(), f.depth.size() * sizeof(float));
  if (!f.segmentation.empty())
    out->set_segmentation(f.segmentation.data(), f.segmentation.size() * sizeof(int32_t));
  for (const SegmentLabel& l : obs.labels) {
    v1::SegmentLabel* label = out->add_labels();
    label->set_id(l.id);
    label->set_type(l.type);
    label->set_name(l.name);
  }
  out->set_fov_deg(fov_deg);
  for (double e : f.extrinsics) out->add_extrinsics(e);
  PoseToProto(obs.state, out->mutable_pose());
  out->set_current_place(obs.place);
  out->set_current_building(obs.building);
  for (const std::string& p : obs.accessible_places) out->add_accessible_places(p);
  HandsToProto(obs.state, out->mutable_held_objects());
  out->set_cash(obs.state.cash);
  out->set_current_time(obs.time);
  out->set_steps(obs.steps);
  out->set_action_status(StatusToProto(obs.state.status));
  out->set_action_explanation(obs.state.explanation);
  for (const SpeechEvent& e : obs.heard) {
    v1::SpeechEvent* event = out->add_events();
    event->set_speaker(town.characters[e.speaker].name);
    event->set_content(e.content);
    event->mutable_position()->set_x(e.position.x);
    event->mutable_position()->set_y(e.position.y);
    event->set_step(e.step);
    event->set_time(e.time);
  }
}

grpc::Status SimulatorService::Join(grpc::ServerContext*, const v1::JoinRequest* request,
                                    v1::JoinResponse* response) {
  // No camera message: the server's defaults, every image on.
  absl::StatusOr<CameraConfig> camera =
      request->has_camera() ? CameraFromProto(request->camera(), simulation_->config().camera)
                            : absl::StatusOr<CameraConfig>(simulation_->config().camera);
  if (!camera.ok()) return ToGrpc(camera.status());
  absl::StatusOr<Observation> obs = simulation_->Join(request->agent_name(), *camera);
  if (!obs.ok()) return ToGrpc(obs.status());
  absl::StatusOr<Character> character = simulation_->GetCharacter(request->agent_name());
  if (!character.ok()) return ToGrpc(character.status());
  CharacterToProto(*character, response->mutable_character());
  simulation_->Read([&](const World& w) {
    ObservationToProto(*obs, w.town(), camera->fov_deg, response->mutable_observation());
    return 0;
  });
  return grpc::Status::OK;
}

grpc::Status SimulatorService::Step(grpc::ServerContext*, const v1::StepRequest* request,
                                    v1::StepResponse* response) {
  absl::StatusOr<Action> action = ActionFromProto(request->action());
  if (!action.ok()) return ToGrpc(action.status());
  absl::StatusOr<Observation> obs = simulation_->Step(request->agent_name(), *action);
  if (!obs.ok()) return ToGrpc(obs.status());
  simulation_->Read([&](const World& w) {
    ObservationToProto(*obs, w.town(), obs->frame.fov_deg, response->mutable_observation());
    return 0;
  });
  return grpc::Status::OK;
}

grpc::Status SimulatorService::Leave(grpc::ServerContext*, const v1::LeaveRequest* request,
                                     v1::LeaveResponse*) {
  return ToGrpc(simulation_->Leave(request->agent_name()));
}

grpc::Status SimulatorService::Reset(grpc::ServerContext*, const v1::ResetRequest*,
                                     v1::ResetResponse* response) {
  response->set_steps(simulation_->Reset());
  return grpc::Status::OK;
}

grpc::Status SimulatorService::Observe(grpc::ServerContext*, const v1::ObserveRequest*,
                                       v1::WorldState* out) {
  // Taken before the world's read lock: the lockstep's mutex comes first in the lock order.
  const std::vector<bool> joined = simulation_->JoinedAgents();
  simulation_->Read([&](const World& w) {
    out->set_steps(w.steps());
    out->set_current_time(World::FormatTime(w.Now()));
    for (size_t i = 0; i < w.agents().size(); ++i) {
      const Agent& a = w.agents()[i];
      v1::AgentState* state = out->add_agents();
      state->set_name(w.town().characters[i].name);
      PoseToProto(a, state->mutable_pose());
      state->set_current_place(a.place >= 0 ? w.town().places[a.place].name : "");
      const int building = w.CurrentBuilding(static_cast<int>(i));
      state->set_current_building(building >= 0 ? w.town().buildings[building].name : "");
      HandsToProto(a, state->mutable_held_objects());
      state->set_cash(a.cash);
      state->set_last_action_status(StatusToProto(a.status));
      state->set_joined(i < joined.size() && joined[i]);
    }
    for (const LyingItem& item : w.items()) {
      v1::PlacedItem* placed = out->add_items();
      placed->set_item_id(item.id);
      placed->set_name(item.name);
      placed->mutable_position()->set_x(item.position.x);
      placed->mutable_position()->set_y(item.position.y);
      placed->set_place(item.place >= 0 ? w.town().places[item.place].name : "");
    }
    out->set_utterances(w.utterances().size());
    out->set_conversations(
        FindConversations(w.utterances(), w.config().step_s, ConversationConfig{}).size());
    return 0;
  });
  if (simulation_->config().scenario) {
    out->set_scenario(ScenarioKindName(simulation_->config().scenario->kind));
    out->set_scenario_finished(simulation_->ScenarioFinished());
    out->set_report_json(simulation_->ReportJson());
  }
  return grpc::Status::OK;
}

grpc::Status SimulatorService::GetCharacter(grpc::ServerContext*,
                                            const v1::GetCharacterRequest* request,
                                            v1::Character* out) {
  absl::StatusOr<Character> c = simulation_->GetCharacter(request->agent_name());
  if (!c.ok()) return ToGrpc(c.status());
  CharacterToProto(*c, out);
  return grpc::Status::OK;
}

grpc::Status SimulatorService::SetCommunityGoal(grpc::ServerContext*,
                                                const v1::SetCommunityGoalRequest* request,
                                                v1::Character* out) {
  absl::StatusOr<Character> c =
      simulation_->SetCommunityGoal(request->agent_name(), request->community_goal());
  if (!c.ok()) return ToGrpc(c.status());
  CharacterToProto(*c, out);
  return grpc::Status::OK;
}

grpc::Status SimulatorService::GetTown(grpc::ServerContext*, const v1::GetTownRequest*,
                                       v1::GetTownResponse* out) {
  out->set_town_json(simulation_->TownJson());
  return grpc::Status::OK;
}

absl::StatusOr<std::unique_ptr<SimServer>> SimServer::Start(Simulation* simulation,
                                                            const std::string& listen) {
  std::unique_ptr<SimServer> server(new SimServer(simulation));
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT on Linux by default, so a second server on a taken port would start
  // and silently share its calls with the first: own the port, or fail to start.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &server->port_);
  builder.RegisterService(&server->service_);
  // 512x512 frames with depth and segmentation are ~2.3 MB.
  builder.SetMaxSendMessageSize(64 << 20);
  // Every joined agent blocks a thread in Step until the world advances. gRPC's sync server
  // keeps only two idle polling threads by default and ends the rest, so each step would start
  // and end a thread per agent; keep them.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 256);
  grpc::ResourceQuota quota("ella-sim");
  quota.SetMaxThreads(1024);
  builder.SetResourceQuota(quota);
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || server->port_ == 0)
    return absl::UnavailableError(absl::StrCat(
        "cannot listen on ", listen,
        ": the port is taken by another process or the address is invalid; pick another --listen"));
  return server;
}

void SimServer::Shutdown() {
  // Steps blocked in the lockstep would otherwise hold the shutdown forever.
  service_.simulation()->Halt();
  if (server_) server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
}

}  // namespace ella::sim
