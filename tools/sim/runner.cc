#include "runner.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/time/clock.h"
#include "ella/base/status_macros.h"
#include "frame_files.h"
#include "scripted_agent.h"
#include "sim_service.h"
#include "town_map.h"

namespace ella::sim {
namespace {

// Renders agents [0, n) on `threads` threads, each thread a strided share.
void RenderAll(const Renderer& renderer, int agents, const CameraConfig& camera, int threads,
               std::vector<Frame>& frames) {
  frames.resize(agents);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int a = t; a < agents; a += threads) frames[a] = renderer.Render(a, camera);
    });
  for (int a = 0; a < agents; a += threads) frames[a] = renderer.Render(a, camera);
  for (std::thread& th : pool) th.join();
}

}  // namespace

absl::StatusOr<RunResult> RunInProcess(const Town& town, const RunConfig& config) {
  RETURN_IF_ERROR(ValidateCamera(config.camera));
  World world(town, WorldConfig{});
  std::unique_ptr<ScenarioMonitor> monitor;
  if (config.scenario) {
    ApplyScenarioGoals(*config.scenario, world);
    monitor = std::make_unique<ScenarioMonitor>(*config.scenario, world);
  }
  Renderer renderer(world);
  const int n = static_cast<int>(world.agents().size());
  std::vector<Wanderer> clients;
  for (int a = 0; a < n; ++a) clients.emplace_back(config.seed * 1000 + a);
  std::ofstream trajectories;
  if (!config.trajectories_csv.empty()) {
    trajectories.open(config.trajectories_csv);
    if (!trajectories) return absl::UnavailableError("cannot write " + config.trajectories_csv);
    trajectories << "step,agent,x,y,place\n";
  }
  if (!config.frames_dir.empty()) std::filesystem::create_directories(config.frames_dir);
  std::vector<std::string> file_names;  // "Mira Okafor" -> "Mira_Okafor": no spaces in paths
  for (const Character& c : town.characters)
    file_names.push_back(absl::StrReplaceAll(c.name, {{" ", "_"}}));
  std::vector<Frame> frames;
  std::vector<Action> actions(n);
  const absl::Time start = absl::Now();
  RunResult result;
  for (int64_t step = 0; step < config.steps; ++step) {
    if (config.stop != nullptr && config.stop->load()) {
      result.stopped = true;
      break;
    }
    if (config.render) RenderAll(renderer, n, config.camera, config.threads, frames);
    if (!config.frames_dir.empty() && step % config.frame_every == 0 && config.render)
      for (int a = 0; a < n; ++a) {
        const Agent& agent = world.agents()[a];
        const FrameInfo info{town.characters[a].name, step, World::FormatTime(world.Now()),
                             agent.place >= 0 ? town.places[agent.place].name : ""};
        RETURN_IF_ERROR(WriteFrameFiles(
            config.frames_dir, absl::StrFormat("%s_%06d", file_names[a], step), frames[a], info));
      }
    if (trajectories.is_open() && step % config.trajectory_every == 0)
      for (int a = 0; a < n; ++a) {
        const Agent& agent = world.agents()[a];
        trajectories << step << "," << town.characters[a].name << "," << agent.position.x << ","
                     << agent.position.y << ","
                     << (agent.place >= 0 ? town.places[agent.place].name : "") << "\n";
      }
    for (int a = 0; a < n; ++a) actions[a] = clients[a].Next(world.agents()[a].status);
    world.Step(actions);
    ++result.steps;
    if (monitor) {
      monitor->AfterStep(world);
      if (monitor->Finished(world)) break;
    }
  }
  result.seconds = absl::ToDoubleSeconds(absl::Now() - start);
  result.steps_per_second = result.steps / std::max(1e-9, result.seconds);
  if (monitor) {
    result.report_json = monitor->ReportJson(world, result.stopped && !monitor->Finished(world));
    if (!config.report_path.empty()) {
      std::ofstream out(config.report_path);
      out << result.report_json << "\n";
    }
  }
  return result;
}

absl::StatusOr<RunResult> RunOverGrpc(const Town& town, const RunConfig& config) {
  Simulation::Config sim_config;
  sim_config.camera = config.camera;
  // Every client acts every step; the deadline only keeps a failed client from stalling the rest.
  sim_config.lockstep.step_deadline = absl::Seconds(30);
  Simulation simulation(town, sim_config);
  ASSIGN_OR_RETURN(std::unique_ptr<SimServer> server, SimServer::Start(&simulation, "127.0.0.1:0"));
  const std::string target = absl::StrCat("127.0.0.1:", server->port());
  const int n = static_cast<int>(town.characters.size());
  std::atomic<int> failures{0};
  std::string first_error;
  std::mutex error_mu;
  const absl::Time start = absl::Now();
  std::vector<std::thread> clients;
  for (int a = 0; a < n; ++a)
    clients.emplace_back([&, a] {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(64 << 20);
      auto stub = v1::Simulator::NewStub(
          grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
      auto fail = [&](const grpc::Status& s) {
        ++failures;
        std::lock_guard lock(error_mu);
        if (first_error.empty()) first_error = s.error_message();
      };
      v1::JoinRequest join;
      join.set_agent_name(town.characters[a].name);
      join.mutable_camera()->set_width(config.camera.width);
      join.mutable_camera()->set_height(config.camera.height);
      join.mutable_camera()->set_rgb(config.camera.rgb);
      join.mutable_camera()->set_depth(config.camera.depth);
      join.mutable_camera()->set_segmentation(config.camera.segmentation);
      v1::JoinResponse joined;
      grpc::ClientContext join_context;
      if (grpc::Status s = stub->Join(&join_context, join, &joined); !s.ok()) return fail(s);
      Wanderer wanderer(config.seed * 1000 + a);
      ActionStatus last = ActionStatus::kSuccess;
      for (int64_t step = 0; step < config.steps; ++step) {
        const Action next = wanderer.Next(last);
        v1::StepRequest request;
        request.set_agent_name(town.characters[a].name);
        if (next.kind == ActionKind::kMoveForward)
          request.mutable_action()->mutable_move_forward()->set_distance_m(next.amount);
        else
          request.mutable_action()->mutable_turn_left()->set_degrees(next.amount);
        v1::StepResponse response;
        grpc::ClientContext context;
        if (grpc::Status s = stub->Step(&context, request, &response); !s.ok()) return fail(s);
        last = response.observation().action_status() == v1::COLLIDE ? ActionStatus::kCollide
                                                                     : ActionStatus::kSuccess;
      }
    });
  for (std::thread& t : clients) t.join();
  RunResult result;
  result.seconds = absl::ToDoubleSeconds(absl::Now() - start);
  server->Shutdown();
  if (failures > 0)
    return absl::InternalError(absl::StrCat(failures.load(), " clients failed: ", first_error));
  result.steps = config.steps;
  result.steps_per_second = result.steps / std::max(1e-9, result.seconds);
  return result;
}

}  // namespace ella::sim
