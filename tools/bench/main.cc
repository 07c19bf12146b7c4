// ella-bench: retrieval latency, throughput, ingest rate and footprint as an agent's memory grows.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "args.h"
#include "bench_runner.h"
#include "ella/base/lock_order_checks.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/engine/index/kernel_path.h"
#include "knowledge_runner.h"
#include "load_runner.h"
#include "relevance_runner.h"
#include "report.h"
#include "spatial_runner.h"
#include "values.h"

namespace ella::tools::bench {
namespace {

constexpr char kUsage[] =
    "ella-bench: retrieval latency as memory grows, on a synthetic town (600 m x 600 m, events\n"
    "clustered at places, an event every few seconds of 9-hour days).\n\n"
    "Usage: ella-bench [--sizes 1000,10000,100000] [--queries 200] [--top-k 10] [--paper-dims]\n"
    "                  [--max-seconds 20] [--seed 1] [--out ella-bench-out] [--work-dir DIR]\n"
    "                  [--methods exact,float] [--search-threads N] [--quick]\n"
    "                  [--faiss-shortlist 1000] [--faiss-hnsw-max-n 100000]\n\n"
    "  --sizes        N values (events in memory), grown in one store\n"
    "  --queries      measured queries per method and N (after 10 warm-up queries)\n"
    "  --paper-dims   1536-d text + 512-d image vectors from the client (the paper's models)\n"
    "                 instead of the server's built-in 384-d embedders\n"
    "  --max-seconds  stop measuring one method at one N after this long\n"
    "  --methods      only the methods whose name contains one of these words (reference,\n"
    "                 exact, approximate, gRPC, in-process, float32, faiss)\n"
    "  --faiss-shortlist  events per modality a FAISS index (flat, IVF-SQ8, HNSW) hands to\n"
    "                 the formula (default 1000)\n"
    "  --faiss-hnsw-max-n  build the HNSW graph only up to this N (default 100000)\n"
    "  --search-threads  the server's threads per retrieval (default: one per core); the\n"
    "                 multi-threaded float32 scan uses as many\n"
    "  --quick        small sizes and few queries: proves the tool works in seconds\n"
    "  --out          folder for results.csv, results.md and latency.png\n"
    "  The machine's read bandwidth (1 thread and all) is measured first; every full scan's\n"
    "  bytes per query and share of that floor are reported, and how often a busy thread\n"
    "  loses the CPU for over 5 ms (a VM's host taking vCPUs back: the floor of any p99).\n"
    "  ELLA_SIMD=avx2 (or portable, avx-vnni) runs the engine's int8 kernels on a weaker\n"
    "  path, for comparison.\n\n"
    "Load mode: ella-bench --load [--agents 1000] [--duration 600] [--client-threads 16]\n"
    "  N simulated agents share one server; each adds one event and retrieves (touching\n"
    "  last-access times) once per second. Writes load.csv, load.md and load.png (p99 and\n"
    "  RSS over time) to --out; --quick runs 100 agents for 3 s. --target HOST:PORT loads a\n"
    "  running server or proxy instead of an in-process server (--token: an admin token).\n\n"
    "Knowledge mode: ella-bench --knowledge [--sizes 10000,100000] [--queries 200]\n"
    "  one agent's semantic memory grows to each size (a synthetic community); QueryKnowledge\n"
    "  (exact vs the brute-force reference) and MultiHop are timed in-process and over gRPC.\n"
    "  Writes knowledge.csv and knowledge.md; --quick uses 2000 and 5000 items.\n\n"
    "Spatial mode: ella-bench --spatial [--hours 9] [--side 512]\n"
    "  one agent walks a 600 m x 600 m street town at 1 frame/s; each RGB-D frame becomes a\n"
    "  voxel delta (timed against an unordered_map baseline), is stored and updates the\n"
    "  occupancy map; then A* plans corner to corner and the stored bytes are compared with\n"
    "  the paper's 161 MB per agent. Writes spatial.md and map.png; --quick walks 60 frames.\n\n"
    "Relevance mode: ella-bench --relevance [--set tests/data/relevance/community_queries.jsonl]\n"
    "  ranks every sentence of the set for each of its queries with each built-in text\n"
    "  embedder and prints recall@10 and MRR, overall and by topic.\n";

/// The spatial mode's flags and run.
int RunSpatialMode(const cli::Args& args) {
  SpatialBenchConfig config;
  if (args.Has("quick")) config.hours = 60.0 / 3600;
  if (std::optional<std::string> v = args.Get("hours")) {
    absl::StatusOr<double> hours = ParseDouble(*v, "hours");
    if (!hours.ok() || *hours <= 0 || *hours > 48) {
      std::cerr << "ella-bench: --hours: > 0 and at most 48\n";
      return 2;
    }
    config.hours = *hours;
  }
  if (std::optional<std::string> v = args.Get("side")) {
    absl::StatusOr<uint64_t> side = ParseUint(*v, "side");
    if (!side.ok() || *side < 16 || *side > 4096) {
      std::cerr << "ella-bench: --side: 16 to 4096 pixels\n";
      return 2;
    }
    config.side = static_cast<uint32_t>(*side);
  }
  config.work_dir = args.Get("work-dir").value_or("");
  config.out_dir = args.Get("out").value_or("ella-bench-out");
  spdlog::set_level(spdlog::level::warn);
  absl::StatusOr<SpatialBenchResult> result = RunSpatialBench(config);
  if (!result.ok()) {
    std::cerr << "\nella-bench: " << result.status() << "\n";
    return 1;
  }
  if (absl::Status s = WriteSpatialReport(config, *result); !s.ok()) {
    std::cerr << "ella-bench: " << s.message() << "\n";
    return 1;
  }
  std::ifstream table(config.out_dir + "/spatial.md");
  std::cout << "ella-bench --spatial on " << std::thread::hardware_concurrency()
            << " cores (perception and storage on one thread)\n\n"
            << table.rdbuf() << "\nwrote " << config.out_dir << "/spatial.md, map.png\n";
  return 0;
}

/// The relevance mode: recall@10 and MRR of the built-in text embedders on a query set.
int RunRelevanceMode(const cli::Args& args) {
  const std::string path = args.Get("set").value_or("tests/data/relevance/community_queries.jsonl");
  absl::StatusOr<std::vector<RelevanceQuery>> set = LoadRelevanceSet(path);
  if (!set.ok()) {
    std::cerr << "ella-bench --relevance: " << set.status().message()
              << " (run from the repository root, or give --set FILE)\n";
    return 1;
  }
  const engine::HashedTextEmbedder hashed(engine::kDefaultTextDim);
  const RelevanceResult r =
      EvaluateEmbedder(*set, [&](absl::string_view text) { return hashed.Embed(text); });
  std::cout << absl::StrFormat(
      "ella-bench --relevance: %d queries, %d sentences ranked for each\n\n"
      "| embedder | topic | queries | recall@10 | MRR |\n|---|---|---:|---:|---:|\n"
      "| %s (%d-d) | all | %d | %.3f | %.3f |\n",
      r.all.queries, r.documents, engine::kBuiltinTextModel, engine::kDefaultTextDim, r.all.queries,
      r.all.recall_at_10, r.all.mrr);
  for (const auto& [topic, s] : r.by_topic) {
    std::cout << absl::StrFormat("| | %s | %d | %.3f | %.3f |\n", topic, s.queries, s.recall_at_10,
                                 s.mrr);
  }
  return 0;
}

/// The knowledge mode's flags and run.
int RunKnowledgeMode(const cli::Args& args) {
  KnowledgeBenchConfig config;
  if (args.Has("quick")) {
    config.sizes = {2000, 5000};
    config.queries = 20;
    config.max_seconds_per_method = 5;
  }
  if (std::optional<std::string> sizes = args.Get("sizes")) {
    config.sizes.clear();
    for (const std::string& part : std::vector<std::string>(absl::StrSplit(*sizes, ','))) {
      absl::StatusOr<uint64_t> n = ParseUint(part, "sizes");
      if (!n.ok() || *n == 0) {
        std::cerr << "ella-bench: --sizes: positive integers\n";
        return 2;
      }
      config.sizes.push_back(*n);
    }
  }
  for (const auto& [flag, field] : {std::pair<const char*, size_t*>{"queries", &config.queries}}) {
    if (std::optional<std::string> v = args.Get(flag)) {
      absl::StatusOr<uint64_t> n = ParseUint(*v, flag);
      if (!n.ok() || *n == 0) {
        std::cerr << "ella-bench: --" << flag << ": positive integer\n";
        return 2;
      }
      *field = *n;
    }
  }
  if (std::optional<std::string> v = args.Get("max-seconds")) {
    absl::StatusOr<double> seconds = ParseDouble(*v, "max-seconds");
    if (!seconds.ok() || *seconds <= 0) {
      std::cerr << "ella-bench: --max-seconds: > 0\n";
      return 2;
    }
    config.max_seconds_per_method = *seconds;
  }
  config.work_dir = args.Get("work-dir").value_or("");
  const std::string out = args.Get("out").value_or("ella-bench-out");
  spdlog::set_level(spdlog::level::warn);
  absl::StatusOr<std::vector<KnowledgeRow>> rows = RunKnowledgeBench(config);
  if (!rows.ok()) {
    std::cerr << "\nella-bench: " << rows.status() << "\n";
    return 1;
  }
  if (absl::Status s = WriteKnowledgeReports(*rows, out); !s.ok()) {
    std::cerr << "ella-bench: " << s.message() << "\n";
    return 1;
  }
  std::ifstream table(out + "/knowledge.md");
  std::cout << "ella-bench --knowledge on " << std::thread::hardware_concurrency()
            << " cores, built-in 384-d text embedder, top_k 10\n\n"
            << table.rdbuf() << "\nwrote " << out << "/knowledge.csv, knowledge.md\n";
  return 0;
}

/// The load mode's flags and run.
int RunLoadMode(const cli::Args& args) {
  LoadConfig config;
  if (args.Has("quick")) {
    config.agents = 100;
    config.duration_s = 3;
    config.client_threads = 4;
  }
  const auto number = [&](const char* flag, auto& field, double low, double high) {
    if (std::optional<std::string> v = args.Get(flag)) {
      absl::StatusOr<double> x = ParseDouble(*v, flag);
      if (!x.ok() || *x < low || *x > high) {
        std::cerr << "ella-bench: --" << flag << ": " << low << ".." << high << "\n";
        return false;
      }
      field = static_cast<std::remove_reference_t<decltype(field)>>(*x);
    }
    return true;
  };
  if (!number("agents", config.agents, 1, 1e6) ||
      !number("duration", config.duration_s, 1, 86400) ||
      !number("client-threads", config.client_threads, 1, 1024) ||
      !number("search-threads", config.search_threads, 1, 256) ||
      !number("top-k", config.top_k, 1, 1000) || !number("seed", config.seed, 0, 4e9)) {
    return 2;
  }
  config.work_dir = args.Get("work-dir").value_or("");
  config.target = args.Get("target").value_or("");
  config.token = args.Get("token").value_or("");
  const std::string out = args.Get("out").value_or("ella-bench-out");
  spdlog::set_level(spdlog::level::warn);
  absl::StatusOr<LoadResult> result = RunLoad(config);
  if (!result.ok()) {
    std::cerr << "\nella-bench: " << result.status() << "\n";
    return 1;
  }
  if (absl::Status s = WriteLoadReports(config, *result, out); !s.ok()) {
    std::cerr << "ella-bench: " << s.message() << "\n";
    return 1;
  }
  std::ifstream table(out + "/load.md");
  std::cout << table.rdbuf() << "\nwrote " << out << "/load.csv, load.md, load.png\n";
  return 0;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  const cli::OptionSpec spec{
      {"sizes", "queries", "top-k", "max-seconds", "seed", "out", "work-dir", "methods",
       "search-threads", "agents", "duration", "client-threads", "hours", "side", "faiss-shortlist",
       "faiss-hnsw-max-n", "target", "token", "set"},
      {"paper-dims", "quick", "help", "load", "knowledge", "spatial", "relevance"}};
  absl::StatusOr<cli::Args> args = cli::Args::Parse(words, spec);
  if (!args.ok() || !args->positional().empty()) {
    std::cerr << "ella-bench: "
              << (args.ok() ? "unexpected argument " + args->positional()[0]
                            : std::string(args.status().message()))
              << "\n'ella-bench --help' lists the options.\n";
    return 2;
  }
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (args->Has("load")) return RunLoadMode(*args);
  if (args->Has("knowledge")) return RunKnowledgeMode(*args);
  if (args->Has("relevance")) return RunRelevanceMode(*args);
  if (args->Has("spatial")) return RunSpatialMode(*args);
  BenchConfig config;
  if (args->Has("quick")) {
    config.sizes = {1000, 3000};
    config.queries = 30;
    config.max_seconds_per_method = 5;
    config.bandwidth_bytes = size_t{256} << 20;
    config.stall_seconds = 0.5;
  }
  const auto fail = [](const absl::Status& s) {
    std::cerr << "ella-bench: " << s.message() << "\n";
    return 2;
  };
  if (std::optional<std::string> sizes = args->Get("sizes")) {
    config.sizes.clear();
    for (const std::string& part : std::vector<std::string>(absl::StrSplit(*sizes, ','))) {
      absl::StatusOr<uint64_t> n = ParseUint(part, "sizes");
      if (!n.ok() || *n == 0) return fail(absl::InvalidArgumentError("--sizes: positive integers"));
      config.sizes.push_back(*n);
    }
  }
  if (std::optional<std::string> v = args->Get("queries")) {
    absl::StatusOr<uint64_t> n = ParseUint(*v, "queries");
    if (!n.ok() || *n == 0) return fail(absl::InvalidArgumentError("--queries: positive integer"));
    config.queries = *n;
  }
  if (std::optional<std::string> v = args->Get("top-k")) {
    absl::StatusOr<uint64_t> k = ParseUint(*v, "top-k");
    if (!k.ok() || *k == 0 || *k > 1000)
      return fail(absl::InvalidArgumentError("--top-k: 1..1000"));
    config.top_k = static_cast<uint32_t>(*k);
  }
  if (std::optional<std::string> v = args->Get("seed")) {
    absl::StatusOr<uint64_t> seed = ParseUint(*v, "seed");
    if (!seed.ok()) return fail(seed.status());
    config.seed = static_cast<uint32_t>(*seed);
  }
  if (std::optional<std::string> v = args->Get("max-seconds")) {
    absl::StatusOr<double> seconds = ParseDouble(*v, "max-seconds");
    if (!seconds.ok() || *seconds <= 0)
      return fail(absl::InvalidArgumentError("--max-seconds: > 0"));
    config.max_seconds_per_method = *seconds;
  }
  config.paper_dims = args->Has("paper-dims");
  config.work_dir = args->Get("work-dir").value_or("");
  if (std::optional<std::string> v = args->Get("search-threads")) {
    absl::StatusOr<uint64_t> n = ParseUint(*v, "search-threads");
    if (!n.ok() || *n == 0 || *n > 256) {
      return fail(absl::InvalidArgumentError("--search-threads: 1..256"));
    }
    config.search_threads = *n;
  }
  if (std::optional<std::string> v = args->Get("methods")) {
    config.methods = absl::StrSplit(*v, ',', absl::SkipEmpty());
  }
  for (const auto& [flag, field] :
       {std::pair<const char*, size_t*>{"faiss-shortlist", &config.faiss_shortlist},
        std::pair<const char*, size_t*>{"faiss-hnsw-max-n", &config.faiss_hnsw_max_n}}) {
    if (std::optional<std::string> v = args->Get(flag)) {
      absl::StatusOr<uint64_t> n = ParseUint(*v, flag);
      if (!n.ok() || *n == 0)
        return fail(absl::InvalidArgumentError(absl::StrCat("--", flag, ": positive integer")));
      *field = *n;
    }
  }
  const std::string out = args->Get("out").value_or("ella-bench-out");

  spdlog::set_level(spdlog::level::warn);  // the in-process server's info lines would interleave
  absl::StatusOr<BenchResult> result = RunBench(config);
  if (!result.ok()) {
    std::cerr << "\nella-bench: " << result.status() << "\n";
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  const BenchMachine& m = result->machine;
  const std::string header = absl::StrCat(
      "ella-bench on ", m.cores, " cores (load average ", absl::StrFormat("%.2f", m.load_average),
      " before the run), read bandwidth ", absl::StrFormat("%.1f", m.read_gb_per_s_1_thread),
      " GB/s on 1 thread and ", absl::StrFormat("%.1f", m.read_gb_per_s_all_threads), " GB/s on ",
      m.cores, ", ", absl::StrFormat("%.1f", m.stalls.per_second),
      " stalls over 5 ms per second with every core busy (longest ",
      absl::StrFormat("%.0f", m.stalls.max_ms), " ms), ", m.search_threads,
      " search threads, int8 kernels ", engine::ActiveKernelPathName(), "; ",
      config.paper_dims ? "paper dims (1536-d text + 512-d image, 30% without image)"
                        : "built-in embedders (384-d text, no images)",
      ", top_k ", config.top_k, ", read-only queries with time, location and content");
  const std::vector<BenchRow>& rows = result->rows;
  for (const absl::Status& s :
       {WriteCsv(rows, out + "/results.csv"), WriteMarkdown(rows, header, out + "/results.md"),
        WritePlot(rows, out + "/latency.png")}) {
    if (!s.ok()) {
      std::cerr << "ella-bench: " << s.message() << "\n";
      return 1;
    }
  }
  std::ifstream table(out + "/results.md");
  std::cout << table.rdbuf() << "\nwrote " << out << "/results.csv, results.md, latency.png\n";
  return 0;
}

}  // namespace
}  // namespace ella::tools::bench

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  return ella::tools::bench::Main(argc, argv);
}
