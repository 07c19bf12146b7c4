#include "bench_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "bandwidth.h"
#include "bench_util.h"
#include "ella/base/status_macros.h"
#include "ella/client/memory_client.h"
#include "ella/server/memory_server.h"
#include "ella/server/proto_convert.h"
#include "faiss_shortlist.h"
#include "float_scan.h"
#include "synthetic_town.h"

namespace ella::tools::bench {
namespace {

namespace v1 = ::ella::memory::v1;
using Clock = std::chrono::steady_clock;
constexpr char kRetrievalAgent[] = "bench-agent";

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

/// A retrieval method under test: runs query i, returns the ids it ranked.
using Method = std::function<absl::StatusOr<std::vector<uint64_t>>(const v1::RetrieveRequest&)>;

struct Timing {
  std::vector<double> latencies_ms;
  double qps_1 = 0, qps_2 = 0;
};

absl::StatusOr<Timing> Measure(const Method& method,
                               const std::vector<v1::RetrieveRequest>& queries,
                               const BenchConfig& config, const std::string& label) {
  Timing timing;
  const Clock::time_point warmup_start = Clock::now();
  for (size_t i = 0; i < std::min(config.warmup_queries, queries.size()); ++i) {
    RETURN_IF_ERROR(method(queries[i]).status());
    if (Seconds(warmup_start) > config.max_seconds_per_method / 4) break;
  }
  const Clock::time_point start = Clock::now();
  for (size_t i = 0; i < queries.size(); ++i) {
    const Clock::time_point t = Clock::now();
    RETURN_IF_ERROR(method(queries[i]).status());
    timing.latencies_ms.push_back(Seconds(t) * 1000);
    if (i % 10 == 0) Progress(Bar(label, i + 1, queries.size()));
    if (Seconds(start) > config.max_seconds_per_method) break;
  }
  timing.qps_1 = static_cast<double>(timing.latencies_ms.size()) / Seconds(start);

  // Two client threads splitting the same number of queries.
  const size_t count = timing.latencies_ms.size();
  absl::Status failure;
  std::mutex failure_mu;
  const Clock::time_point start2 = Clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = static_cast<size_t>(t); i < count; i += 2) {
        if (absl::Status s = method(queries[i]).status(); !s.ok()) {
          std::lock_guard lock(failure_mu);
          failure = s;
          return;
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (!failure.ok()) return failure;
  timing.qps_2 = static_cast<double>(count) / Seconds(start2);
  return timing;
}

std::vector<uint64_t> Ids(const v1::RetrieveResponse& response) {
  std::vector<uint64_t> ids;
  for (const v1::ScoredEvent& s : response.results()) ids.push_back(s.event().event_id());
  return ids;
}

}  // namespace

absl::StatusOr<BenchResult> RunBench(const BenchConfig& config) {
  std::vector<size_t> sizes = config.sizes;
  std::sort(sizes.begin(), sizes.end());
  if (sizes.empty() || sizes.front() == 0) return absl::InvalidArgumentError("sizes: need N > 0");
  BenchResult result;
  BenchMachine& machine = result.machine;
  machine.cores = std::max<size_t>(1, std::thread::hardware_concurrency());
  machine.search_threads = config.search_threads != 0 ? config.search_threads : machine.cores;
  if (double load[1]; ::getloadavg(load, 1) == 1) machine.load_average = load[0];
  Progress("measuring the read bandwidth");
  machine.read_gb_per_s_1_thread = MeasureReadBandwidth(1, config.bandwidth_bytes);
  machine.read_gb_per_s_all_threads = MeasureReadBandwidth(machine.cores, config.bandwidth_bytes);
  Progress("measuring how often the machine stalls a busy thread");
  machine.stalls = MeasureStalls(machine.cores, config.bandwidth_bytes, config.stall_seconds);
  std::string work = config.work_dir;
  if (work.empty()) work = (std::filesystem::temp_directory_path() / "ella-bench-XXXXXX").string();
  if (config.work_dir.empty() && ::mkdtemp(work.data()) == nullptr) {
    return absl::InternalError("cannot create a temp dir");
  }
  std::error_code ec;
  std::filesystem::create_directories(work, ec);
  if (ec) return absl::InvalidArgumentError(absl::StrCat("--work-dir ", work, ": ", ec.message()));
  const std::string data_dir = work + "/data";
  std::filesystem::remove_all(data_dir);

  server::ServerConfig server_config;
  server_config.listen = "127.0.0.1:0";
  server_config.engine.data_dir = data_dir;
  server_config.engine.search_threads = config.search_threads;
  server_config.engine.limits.max_events_per_batch = std::max<size_t>(1000, config.ingest_batch);
  auto start_server = [&]() { return server::MemoryServer::Start(server_config); };
  absl::StatusOr<std::unique_ptr<server::MemoryServer>> server = start_server();
  if (!server.ok()) return server.status();
  auto make_client = [&](const server::MemoryServer& s) {
    client::ClientConfig cc;
    cc.target = s.address();
    cc.deadline = std::chrono::seconds(600);
    return std::make_unique<client::MemoryClient>(cc);
  };
  std::unique_ptr<client::MemoryClient> client = make_client(**server);

  TownConfig town_config;
  town_config.seed = config.seed;
  town_config.external_vectors = config.paper_dims;
  SyntheticTown town(town_config);
  v1::CreateAgentRequest create;
  create.set_agent_id(kRetrievalAgent);
  if (config.paper_dims) {
    create.set_text_model("text-embedding-3-small");
    create.set_text_dim(town_config.text_dim);
    create.set_image_model("clip-vit-b-32");
    create.set_image_dim(town_config.image_dim);
  }
  RETURN_IF_ERROR(client->CreateAgent(create).status());

  std::vector<BenchRow>& rows = result.rows;
  size_t stored = 0;
  const uint64_t rss_before = ResidentBytes();
  for (size_t n : sizes) {
    // Grow the memory to N through the public API, batches of ingest_batch, WAL on.
    // Only the AddEvents calls are timed: generating the synthetic events is not ingest.
    double ingest_seconds = 0;
    const size_t to_add = n - stored;
    while (stored < n) {
      const size_t batch = std::min(config.ingest_batch, n - stored);
      std::vector<v1::Event> events = town.NextEvents(batch);
      const Clock::time_point call_start = Clock::now();
      absl::StatusOr<std::vector<uint64_t>> ids =
          client->AddEvents(kRetrievalAgent, std::move(events));
      ingest_seconds += Seconds(call_start);
      if (!ids.ok()) return ids.status();
      stored += batch;
      if (stored % 10000 < batch) {
        Progress(Bar(absl::StrCat("N=", n, " ingest"), stored, n));
      }
    }
    const double ingest_rate = static_cast<double>(to_add) / ingest_seconds;
    const double rss_per_event =
        static_cast<double>(ResidentBytes() - std::min(ResidentBytes(), rss_before)) / n;

    // Restart on the same directory: start-up time and the size on disk.
    client.reset();
    server->reset();
    const Clock::time_point startup_start = Clock::now();
    server = start_server();
    if (!server.ok()) return server.status();
    const double startup_ms = Seconds(startup_start) * 1000;
    client = make_client(**server);
    RETURN_IF_ERROR((*server)->engine().Flush());
    const double disk_per_event = static_cast<double>(DirectoryBytes(data_dir)) / n;

    std::vector<v1::RetrieveRequest> queries;
    for (size_t i = 0; i < config.queries; ++i)
      queries.push_back(town.MakeQuery(kRetrievalAgent, config.top_k));

    engine::Engine& engine = (*server)->engine();
    const auto with_mode = [](v1::RetrieveRequest q, v1::RetrieveMode mode) {
      q.set_mode(mode);
      return q;
    };
    const auto in_process = [&](v1::RetrieveMode mode) -> Method {
      return [&, mode](const v1::RetrieveRequest& q) -> absl::StatusOr<std::vector<uint64_t>> {
        ASSIGN_OR_RETURN(engine::RetrievalQuery query, server::FromProto(with_mode(q, mode)));
        ASSIGN_OR_RETURN(engine::RetrievalResult retrieved,
                         engine.episodic().Retrieve(kRetrievalAgent, query));
        std::vector<uint64_t> ids;
        for (const engine::ScoredEvent& s : retrieved.results) ids.push_back(s.event.event_id);
        return ids;
      };
    };
    const auto over_grpc = [&](v1::RetrieveMode mode) -> Method {
      return [&, mode](const v1::RetrieveRequest& q) -> absl::StatusOr<std::vector<uint64_t>> {
        ASSIGN_OR_RETURN(v1::RetrieveResponse response, client->Retrieve(with_mode(q, mode)));
        return Ids(response);
      };
    };
    // The comparison baseline: the same data as float32 matrices in RAM, scanned in full, with
    // one thread and with as many as exact mode uses.
    ASSIGN_OR_RETURN(FloatScanBaseline float_scan,
                     FloatScanBaseline::Load(engine, kRetrievalAgent));
    const auto full_scan = [&](size_t threads) -> Method {
      return [&, threads](const v1::RetrieveRequest& q) -> absl::StatusOr<std::vector<uint64_t>> {
        ASSIGN_OR_RETURN(engine::RetrievalQuery query, server::FromProto(q));
        return float_scan.Retrieve(query, threads);
      };
    };
    const size_t cores = machine.search_threads;
    // What a full scan reads: exact mode the codes of the events that have each modality (rows
    // padded to the engine's 32-value kernel blocks), the float scan its matrices
    // (FloatScanBaseline::bytes_per_query); both the location and last access of every event.
    constexpr uint64_t kCriteriaBytes = 4 * sizeof(double);
    const auto padded = [](uint64_t dim) { return (dim + 31) / 32 * 32; };
    const uint64_t code_bytes = float_scan.with_text() * padded(float_scan.text_dim()) +
                                float_scan.with_image() * padded(float_scan.image_dim()) +
                                float_scan.size() * kCriteriaBytes;
    struct Candidate {
      std::string name;
      Method method;
      uint64_t bytes_per_query;  ///< 0: not a full scan
      size_t threads;
      std::optional<FaissShortlist::Kind> faiss = std::nullopt;  ///< the FAISS index it reads
    };
    const auto selected = [&](const std::string& name) {
      return config.methods.empty() ||
             std::any_of(config.methods.begin(), config.methods.end(),
                         [&](const std::string& word) { return name.find(word) != name.npos; });
    };
    std::vector<Candidate> methods = {
        {"reference in-process", in_process(v1::RETRIEVE_MODE_REFERENCE), 0, 1},
        {"exact in-process", in_process(v1::RETRIEVE_MODE_EXACT), code_bytes, cores},
        {"exact gRPC", over_grpc(v1::RETRIEVE_MODE_EXACT), code_bytes, cores},
        {"approximate in-process", in_process(v1::RETRIEVE_MODE_APPROXIMATE), 0, cores},
        {"approximate gRPC", over_grpc(v1::RETRIEVE_MODE_APPROXIMATE), 0, cores},
        {"float32 full scan, 1 thread", full_scan(1), float_scan.bytes_per_query(), 1},
        {absl::StrCat("float32 full scan, ", cores, " threads"), full_scan(cores),
         float_scan.bytes_per_query(), cores}};
    // What a vector database does: a FAISS index finds the most relevant events, the formula
    // ranks only those. Each index is built right before its method is measured and freed
    // after (an index over 1M paper-size vectors is gigabytes).
    std::unique_ptr<FaissShortlist> faiss_index;
    for (FaissShortlist::Kind kind : {FaissShortlist::Kind::kFlat, FaissShortlist::Kind::kIvfSq8,
                                      FaissShortlist::Kind::kHnsw}) {
      const std::string name = absl::StrCat("faiss-", FaissShortlist::KindName(kind), " top ",
                                            config.faiss_shortlist, " + formula");
      if (kind == FaissShortlist::Kind::kHnsw && n > config.faiss_hnsw_max_n) {
        if (selected(name)) {
          Progress(absl::StrCat("N=", n, " ", name, ": not built above N=", config.faiss_hnsw_max_n,
                                "\n"));
        }
        continue;
      }
      methods.push_back(
          {name,
           [&](const v1::RetrieveRequest& q) -> absl::StatusOr<std::vector<uint64_t>> {
             ASSIGN_OR_RETURN(engine::RetrievalQuery query, server::FromProto(q));
             return faiss_index->Retrieve(query);
           },
           0, 1, kind});
    }
    // Every method's results are compared with exact mode's, which the tests prove equal to
    // the reference scorer's: recall@k and the share of identical rankings (order included).
    std::vector<std::vector<uint64_t>> expected;
    for (const v1::RetrieveRequest& q : queries) {
      ASSIGN_OR_RETURN(std::vector<uint64_t> ids, in_process(v1::RETRIEVE_MODE_EXACT)(q));
      expected.push_back(std::move(ids));
    }
    for (const auto& [name, method, bytes_per_query, threads, faiss] : methods) {
      if (!selected(name)) continue;
      double index_build_s = 0;
      if (faiss) {
        Progress(absl::StrCat("N=", n, " ", name, ": building the index\n"));
        faiss_index.reset();
        FaissShortlist::Config faiss_config;
        faiss_config.kind = *faiss;
        faiss_config.shortlist = config.faiss_shortlist;
        ASSIGN_OR_RETURN(faiss_index, FaissShortlist::Build(float_scan, faiss_config));
        index_build_s = faiss_index->build_seconds();
      }
      // A slow method is compared on the first queries that fit in its time budget.
      size_t hits = 0, wanted = 0, identical = 0, compared = 0;
      const Clock::time_point compare_start = Clock::now();
      for (size_t i = 0; i < queries.size(); ++i) {
        ASSIGN_OR_RETURN(std::vector<uint64_t> ids, method(queries[i]));
        for (uint64_t id : expected[i]) {
          hits += std::find(ids.begin(), ids.end(), id) != ids.end();
        }
        wanted += expected[i].size();
        identical += ids == expected[i];
        ++compared;
        Progress(Bar(absl::StrCat("N=", n, " ", name, " vs exact"), i + 1, queries.size()));
        if (Seconds(compare_start) > config.max_seconds_per_method / 4) break;
      }
      ASSIGN_OR_RETURN(Timing timing,
                       Measure(method, queries, config, absl::StrCat("N=", n, " ", name)));
      BenchRow row;
      row.n = n;
      row.method = name;
      row.queries = timing.latencies_ms.size();
      row.p50_ms = Percentile(timing.latencies_ms, 0.50);
      row.p95_ms = Percentile(timing.latencies_ms, 0.95);
      row.p99_ms = Percentile(timing.latencies_ms, 0.99);
      row.qps_1_thread = timing.qps_1;
      row.qps_2_threads = timing.qps_2;
      row.recall_at_k = wanted == 0 ? 1.0 : static_cast<double>(hits) / wanted;
      row.identical_share = static_cast<double>(identical) / static_cast<double>(compared);
      row.compared_queries = compared;
      row.ingest_events_per_s = ingest_rate;
      row.rss_bytes_per_event = rss_per_event;
      row.disk_bytes_per_event = disk_per_event;
      row.startup_ms = startup_ms;
      row.index_build_s = index_build_s;
      if (bytes_per_query != 0 && row.p50_ms > 0) {
        row.bytes_per_query = bytes_per_query;
        row.read_gb_per_s = static_cast<double>(bytes_per_query) / (row.p50_ms / 1000) / 1e9;
        const double floor =
            threads == 1 ? machine.read_gb_per_s_1_thread : machine.read_gb_per_s_all_threads;
        row.bandwidth_share = floor > 0 ? row.read_gb_per_s / floor : 0;
      }
      rows.push_back(row);
      faiss_index.reset();
    }
    Progress(absl::StrCat("N=", n, " done\n"));
  }
  client.reset();
  server->reset();
  if (config.work_dir.empty()) std::filesystem::remove_all(work);
  return result;
}

}  // namespace ella::tools::bench
