// ella-crashtest: kills ella-memory-server with SIGKILL under load, again and again, and checks
// after every restart that no acknowledged write is lost, nothing unacknowledged is
// half-present, and retrieval over the recovered data equals the reference scorer.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "args.h"
#include "crash_model.h"
#include "ella/base/lock_order_checks.h"
#include "ella/client/memory_client.h"
#include "nearest_word.h"
#include "server_process.h"

namespace ella::tools::crashtest {
namespace {

namespace v1 = ::ella::memory::v1;

constexpr int64_t kDay1Us = 1746090000LL * 1000000;  // 2025-05-01T09:00:00Z
constexpr int kWriters = 2;
const char* const kWords[] = {"party", "latte", "park",  "books", "train",  "garden",
                              "music", "bread", "river", "chess", "picnic", "museum"};

/// A failed call is expected only when the server is gone.
bool ServerGone(const absl::Status& s) {
  return s.code() == absl::StatusCode::kUnavailable ||
         s.code() == absl::StatusCode::kDeadlineExceeded ||
         s.code() == absl::StatusCode::kCancelled;
}

/// Load calls fail fast once the server is killed; verification streams whole memories and
/// gets longer.
std::unique_ptr<client::MemoryClient> Connect(
    const std::string& address, std::chrono::seconds deadline = std::chrono::seconds(5)) {
  client::ClientConfig config;
  config.target = address;
  config.deadline = deadline;
  return std::make_unique<client::MemoryClient>(config);
}

/// The load of one cycle: writers, a deleter and a retriever (touching last-access times),
/// until the server is killed.
class Load {
 public:
  Load(CrashModel& model, const std::string& address, int cycle, uint64_t seed,
       std::atomic<int64_t>& clock)
      : model_(model), address_(address), cycle_(cycle), seed_(seed), clock_(clock) {}

  void Start() {
    for (int w = 0; w < kWriters; ++w) threads_.emplace_back([this, w] { Write(w); });
    threads_.emplace_back([this] { Delete(); });
    threads_.emplace_back([this] { Retrieve(); });
  }
  /// After the kill: every call has failed or returned by then.
  void Join() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
  }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  void Unexpected(const std::string& what, const absl::Status& s) {
    std::lock_guard lock(errors_mu_);
    errors_.push_back(absl::StrCat(what, ": ", s.ToString()));
  }

  void Write(int writer) {
    std::mt19937_64 rng(seed_ * 1000 + writer);
    std::unique_ptr<client::MemoryClient> c = Connect(address_);
    for (int batch = 0; !stop_; ++batch) {
      const std::string& agent = model_.agents()[rng() % model_.agents().size()];
      const size_t size = 1 + rng() % 40;
      const int64_t created = kDay1Us + static_cast<int64_t>(rng() % 36000) * 1000000;
      std::vector<v1::Event> events;
      std::vector<std::string> descriptions;
      for (size_t i = 0; i < size; ++i) {
        v1::Event& e = events.emplace_back();
        descriptions.push_back(absl::StrCat(kWords[rng() % 12], " and ", kWords[rng() % 12], " c",
                                            cycle_, " w", writer, " b", batch, " i", i));
        e.set_description(descriptions.back());
        e.mutable_created_at()->set_seconds(created / 1000000);
        e.mutable_location()->set_x(static_cast<double>(rng() % 200));
        e.mutable_location()->set_y(static_cast<double>(rng() % 200));
        e.set_place(absl::StrCat("place ", rng() % 5));
      }
      absl::StatusOr<std::vector<uint64_t>> ids = c->AddEvents(agent, events);
      if (ids.ok()) {
        model_.AddAcknowledged(agent, descriptions, *ids, created);
      } else {
        model_.AddUnacknowledged(agent, descriptions);
        if (!ServerGone(ids.status())) Unexpected("AddEvents", ids.status());
        return;  // the server is gone: this thread's work in the cycle is over
      }
    }
  }

  void Delete() {
    std::mt19937_64 rng(seed_ * 1000 + 77);
    std::unique_ptr<client::MemoryClient> c = Connect(address_);
    while (!stop_) {
      const std::string& agent = model_.agents()[rng() % model_.agents().size()];
      const std::optional<uint64_t> id = model_.PickLive(agent, rng);
      if (!id) {
        std::this_thread::yield();
        continue;
      }
      absl::StatusOr<uint64_t> deleted = c->DeleteEvents(agent, {*id});
      if (deleted.ok()) {
        model_.DeleteAcknowledged(agent, *id);
      } else {
        model_.DeleteUnacknowledged(agent, *id);
        if (!ServerGone(deleted.status())) Unexpected("DeleteEvents", deleted.status());
        return;
      }
    }
  }

  void Retrieve() {
    std::mt19937_64 rng(seed_ * 1000 + 99);
    std::unique_ptr<client::MemoryClient> c = Connect(address_);
    while (!stop_) {
      const std::string& agent = model_.agents()[rng() % model_.agents().size()];
      v1::RetrieveRequest q;
      q.set_agent_id(agent);
      const int64_t time = clock_.fetch_add(1000000) + 1000000;
      q.mutable_time()->set_seconds(time / 1000000);
      q.set_text(kWords[rng() % 12]);
      q.mutable_location()->set_x(static_cast<double>(rng() % 200));
      q.mutable_location()->set_y(static_cast<double>(rng() % 200));
      q.set_top_k(1 + rng() % 10);
      absl::StatusOr<v1::RetrieveResponse> r = c->Retrieve(q);
      if (r.ok()) {
        std::vector<uint64_t> ids;
        for (const v1::ScoredEvent& s : r->results()) ids.push_back(s.event().event_id());
        model_.TouchAcknowledged(agent, ids, time);
      } else {
        model_.TouchUnacknowledged(time);
        if (!ServerGone(r.status())) Unexpected("Retrieve", r.status());
        return;
      }
    }
  }

  CrashModel& model_;
  std::string address_;
  int cycle_;
  uint64_t seed_;
  std::atomic<int64_t>& clock_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
  std::mutex errors_mu_;
  std::vector<std::string> errors_;
};

/// Exact mode against the reference scorer on the recovered data (indexes rebuilt from RocksDB).
std::vector<std::string> CheckRetrieval(client::MemoryClient& c, const CrashModel& model,
                                        std::mt19937_64& rng, int64_t time) {
  std::vector<std::string> v;
  for (const std::string& agent : model.agents()) {
    for (int i = 0; i < 4; ++i) {
      v1::RetrieveRequest q;
      q.set_agent_id(agent);
      q.mutable_time()->set_seconds(time / 1000000);
      q.set_text(kWords[rng() % 12]);
      q.mutable_location()->set_x(static_cast<double>(rng() % 200));
      q.mutable_location()->set_y(static_cast<double>(rng() % 200));
      q.set_top_k(10);
      q.set_read_only(true);
      q.set_mode(v1::RETRIEVE_MODE_EXACT);
      absl::StatusOr<v1::RetrieveResponse> exact = c.Retrieve(q);
      q.set_mode(v1::RETRIEVE_MODE_REFERENCE);
      absl::StatusOr<v1::RetrieveResponse> reference = c.Retrieve(q);
      if (!exact.ok() || !reference.ok()) {
        v.push_back(absl::StrCat(agent, ": retrieval failed: ", exact.status().ToString(), " / ",
                                 reference.status().ToString()));
        continue;
      }
      bool same = exact->results_size() == reference->results_size();
      for (int r = 0; same && r < exact->results_size(); ++r) {
        same = exact->results(r).event().event_id() == reference->results(r).event().event_id() &&
               exact->results(r).score() == reference->results(r).score();
      }
      if (!same) v.push_back(absl::StrCat(agent, ": exact mode differs from the reference"));
    }
  }
  return v;
}

constexpr const char* kUsage =
    "ella-crashtest: kills ella-memory-server with SIGKILL under load, restarts it and checks\n"
    "that no acknowledged write is lost and nothing unacknowledged is half-present.\n\n"
    "Usage: ella-crashtest --server PATH --work-dir DIR [--cycles 10] [--seed 1]\n"
    "                      [--min-run-ms 100] [--max-run-ms 600]\n\n"
    "  --server      the ella-memory-server binary (required)\n"
    "  --work-dir    parent of the data directory, created (required)\n"
    "  --cycles      crash-and-restart cycles\n"
    "  --seed        random seed: batch sizes, deletes, queries, kill moments\n"
    "  --min-run-ms  shortest load before a kill\n"
    "  --max-run-ms  longest load before a kill\n";

int Main(int argc, char** argv) {
  const cli::OptionSpec spec{{"server", "work-dir", "cycles", "seed", "min-run-ms", "max-run-ms"},
                             {"help"}};
  absl::StatusOr<cli::Args> parsed =
      cli::Args::Parse(std::vector<std::string>(argv + 1, argv + argc), spec);
  if (parsed.ok() && parsed->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  absl::StatusOr<double> cycles_value = 10, seed_value = 1, min_value = 100, max_value = 600;
  if (parsed.ok()) {
    cycles_value = parsed->GetNumber("cycles", 10);
    seed_value = parsed->GetNumber("seed", 1);
    min_value = parsed->GetNumber("min-run-ms", 100);
    max_value = parsed->GetNumber("max-run-ms", 600);
  }
  for (const absl::Status& s : {parsed.status(), cycles_value.status(), seed_value.status(),
                                min_value.status(), max_value.status()}) {
    if (!s.ok()) {
      std::cerr << "ella-crashtest: " << s.message()
                << "\n'ella-crashtest --help' lists the options.\n";
      return 2;
    }
  }
  const std::string binary = parsed->GetOr("server", "");
  const std::string work = parsed->GetOr("work-dir", "");
  const int cycles = static_cast<int>(*cycles_value);
  const int min_ms = static_cast<int>(*min_value), max_ms = static_cast<int>(*max_value);
  if (binary.empty() || work.empty() || !parsed->positional().empty() || cycles < 1 ||
      min_ms < 0 || max_ms < min_ms || *seed_value < 0) {
    std::cerr << "ella-crashtest: --server and --work-dir are required, --cycles >= 1, "
                 "0 <= --min-run-ms <= --max-run-ms, --seed >= 0, no other arguments\n";
    return 2;
  }
  std::filesystem::create_directories(work);
  const std::string data = work + "/data";
  std::filesystem::remove_all(data);
  const std::vector<std::string> args = {"--data-dir=" + data, "--log_level=error"};
  std::mt19937_64 rng(static_cast<uint64_t>(*seed_value));
  CrashModel model({"crash-a", "crash-b"});
  std::atomic<int64_t> clock{kDay1Us + 86400LL * 1000000};
  size_t failures = 0;

  for (int cycle = 0; cycle <= cycles; ++cycle) {
    absl::StatusOr<ServerProcess> server = ServerProcess::Start(binary, args);
    if (!server.ok()) {
      std::cerr << "cycle " << cycle << ": " << server.status() << "\n";
      return 1;
    }
    std::unique_ptr<client::MemoryClient> c = Connect(server->address(), std::chrono::seconds(300));
    if (absl::Status s = c->WaitForReady(std::chrono::seconds(30)); !s.ok()) {
      std::cerr << "cycle " << cycle << ": " << s << "\n";
      return 1;
    }
    std::vector<std::string> violations;
    if (cycle == 0) {
      for (const std::string& agent : model.agents()) {
        v1::CreateAgentRequest request;
        request.set_agent_id(agent);
        if (absl::Status s = c->CreateAgent(request).status(); !s.ok()) {
          std::cerr << "creating " << agent << ": " << s << "\n";
          return 1;
        }
      }
    } else {
      violations = model.VerifyAndSettle(*c);
      std::vector<std::string> retrieval = CheckRetrieval(*c, model, rng, clock.load());
      violations.insert(violations.end(), retrieval.begin(), retrieval.end());
    }
    std::cout << "cycle " << cycle << "/" << cycles << ": " << model.acknowledged_events()
              << " events, " << model.acknowledged_deletes() << " deletes, "
              << model.acknowledged_touches() << " touches acknowledged so far; "
              << (cycle == 0           ? "started"
                  : violations.empty() ? "recovered state verified"
                                       : "VIOLATIONS")
              << std::endl;
    for (const std::string& v : violations) std::cout << "  " << v << "\n";
    failures += violations.size();
    if (cycle == cycles) break;

    Load load(model, server->address(), cycle, rng(), clock);
    load.Start();
    // The kill moment is the random part of the test, not a synchronisation.
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<int>(min_ms, max_ms)(rng)));
    server->Kill();
    load.Join();
    for (const std::string& e : load.errors()) std::cout << "  unexpected error: " << e << "\n";
    failures += load.errors().size();
  }
  std::cout << (failures == 0 ? "PASS" : "FAIL") << ": " << cycles << " crashes, " << failures
            << " violations\n";
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace ella::tools::crashtest

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  return ella::tools::crashtest::Main(argc, argv);
}
