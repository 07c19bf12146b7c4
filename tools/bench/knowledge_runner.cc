#include "knowledge_runner.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "bench_util.h"
#include "ella/base/status_macros.h"
#include "ella/client/memory_client.h"
#include "ella/engine/engine.h"
#include "ella/server/memory_server.h"

namespace ella::tools::bench {
namespace {

namespace v1 = ::ella::memory::v1;
using Clock = std::chrono::steady_clock;

constexpr char kKnowledgeAgent[] = "knower";
constexpr engine::TimeMicros kDay1 = 1746090000LL * 1000000;
constexpr size_t kBatch = 1000;

const char* const kWords[] = {
    "bread",  "coffee", "garden", "music",   "party",   "market", "river",  "library", "train",
    "bakery", "paint",  "soccer", "concert", "picnic",  "school", "doctor", "flowers", "cheese",
    "bike",   "rain",   "sunny",  "evening", "morning", "quiet",  "busy",   "fresh",   "old"};
constexpr size_t kWordCount = sizeof(kWords) / sizeof(kWords[0]);

/// A community's knowledge: people, places, groups and objects linked by typed facts.
class SyntheticKnowledge {
 public:
  explicit SyntheticKnowledge(uint32_t seed) : rng_(seed) {}

  static std::string Person(size_t i) { return absl::StrCat("Person ", i); }
  static std::string Place(size_t i) { return absl::StrCat("Place ", i); }
  static std::string Group(size_t i) { return absl::StrCat("Group ", i); }
  static std::string Object(size_t i) { return absl::StrCat("Object ", i); }

  /// Items [begin, end) of a memory of `total` items (node counts scale with the total).
  std::vector<engine::KnowledgeItem> Items(uint64_t begin, uint64_t end, uint64_t total) {
    people_ = std::max<uint64_t>(50, total / 20);
    places_ = std::max<uint64_t>(20, total / 50);
    groups_ = std::max<uint64_t>(5, total / 500);
    objects_ = std::max<uint64_t>(20, total / 40);
    std::vector<engine::KnowledgeItem> items;
    for (uint64_t n = begin; n < end; ++n) {
      engine::KnowledgeItem item;
      const size_t person = Pick(people_);
      switch (n % 7) {
        case 0:
          Fill(item, Person(person), "knows", Person(Pick(people_)));
          break;
        case 1:
          Fill(item, Person(person), "member_of", Group(Pick(groups_)));
          break;
        case 2:
          Fill(item, Group(Pick(groups_)), "meets_at", Place(Pick(places_)));
          break;
        case 3:
          Fill(item, Person(person), "lives_at", Place(Pick(places_)));
          break;
        case 4:
          Fill(item, Person(person), "likes", Object(Pick(objects_)));
          break;
        case 5:
          Fill(item, Object(Pick(objects_)), "located_in", Place(Pick(places_)));
          break;
        default:
          Fill(item, Person(person), "works_at", Place(Pick(places_)));
      }
      item.valid_from = kDay1 + static_cast<engine::TimeMicros>(n) * 1000000;
      item.source =
          n % 2 ? engine::KnowledgeSource::kConversation : engine::KnowledgeSource::kObservation;
      items.push_back(std::move(item));
    }
    return items;
  }

  std::string QueryText() { return absl::StrCat(Word(), " ", Word(), " ", Word()); }
  std::string MultiHopText() {
    return n_++ % 2
               ? absl::StrCat("Where does ", Person(Pick(people_)), "'s group meet?")
               : absl::StrCat("Which ", Word(), " places does ", Person(Pick(people_)), " know?");
  }
  uint64_t nodes() const { return people_ + places_ + groups_ + objects_; }

 private:
  size_t Pick(uint64_t n) { return static_cast<size_t>(rng_() % n); }
  const char* Word() { return kWords[rng_() % kWordCount]; }
  void Fill(engine::KnowledgeItem& item, std::string s, const char* p, std::string o) {
    item.text = absl::StrCat(s, " ", p, " ", o, " ", Word(), " ", Word(), " ", Word());
    item.subject = std::move(s);
    item.predicate = p;
    item.object = std::move(o);
  }

  std::mt19937 rng_;
  uint64_t people_ = 0, places_ = 0, groups_ = 0, objects_ = 0;
  size_t n_ = 0;
};

/// Times `call` until `queries` ran or the time budget is spent.
absl::StatusOr<KnowledgeRow> Measure(const std::string& method, const KnowledgeBenchConfig& config,
                                     const std::function<absl::Status(size_t)>& call) {
  for (size_t i = 0; i < 10; ++i) {  // warm-up
    RETURN_IF_ERROR(call(i));
  }
  std::vector<double> ms;
  const Clock::time_point budget_start = Clock::now();
  for (size_t i = 0; i < config.queries; ++i) {
    const Clock::time_point start = Clock::now();
    RETURN_IF_ERROR(call(i + 10));
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    if (std::chrono::duration<double>(Clock::now() - budget_start).count() >
        config.max_seconds_per_method) {
      break;
    }
  }
  KnowledgeRow row;
  row.method = method;
  row.queries = ms.size();
  row.p50_ms = Percentile(ms, 0.5);
  row.p99_ms = Percentile(ms, 0.99);
  double sum = 0;
  for (double v : ms) sum += v;
  row.mean_ms = ms.empty() ? 0 : sum / static_cast<double>(ms.size());
  return row;
}

}  // namespace

absl::StatusOr<std::vector<KnowledgeRow>> RunKnowledgeBench(const KnowledgeBenchConfig& config) {
  std::string work = config.work_dir.empty() ? "/tmp/ella-bench-kXXXXXX" : config.work_dir;
  if (config.work_dir.empty() && ::mkdtemp(work.data()) == nullptr) {
    return absl::InternalError("cannot create a temp dir");
  }
  const std::string data_dir = work + "/knowledge-data";
  std::filesystem::remove_all(data_dir);
  server::ServerConfig server_config;
  server_config.listen = "127.0.0.1:0";
  server_config.engine.data_dir = data_dir;
  server_config.engine.limits.max_knowledge_per_batch = kBatch;
  ASSIGN_OR_RETURN(std::unique_ptr<server::MemoryServer> server,
                   server::MemoryServer::Start(server_config));
  client::ClientConfig cc;
  cc.target = server->address();
  cc.deadline = std::chrono::seconds(600);
  client::MemoryClient client(cc);
  engine::Engine& engine = server->engine();
  engine::AgentSpec spec;
  spec.agent_id = kKnowledgeAgent;
  if (auto created = engine.agents().Create(spec, 0); !created.ok()) return created.status();
  if (auto declared = engine.semantic().DeclarePredicates(kKnowledgeAgent, {{"lives_at", true}});
      !declared.ok()) {
    return declared.status();
  }

  SyntheticKnowledge knowledge(config.seed);
  std::mt19937 query_rng(config.seed + 7);
  std::vector<KnowledgeRow> rows;
  uint64_t stored = 0;
  for (uint64_t size : config.sizes) {
    const Clock::time_point grow_start = Clock::now();
    const uint64_t grown_from = stored;
    while (stored < size) {
      const uint64_t end = std::min<uint64_t>(size, stored + kBatch);
      ASSIGN_OR_RETURN(auto added, engine.semantic().AddKnowledge(
                                       kKnowledgeAgent, knowledge.Items(stored, end, size), true));
      stored = end;
      Progress(
          Bar(absl::StrCat("growing to ", size, " items"), stored - grown_from, size - grown_from));
    }
    const double grow_s = std::chrono::duration<double>(Clock::now() - grow_start).count();
    const double ingest = grow_s > 0 ? static_cast<double>(size - grown_from) / grow_s : 0;

    std::vector<std::string> texts, questions;
    for (size_t i = 0; i < config.queries + 10; ++i) {
      texts.push_back(knowledge.QueryText());
      questions.push_back(knowledge.MultiHopText());
    }
    const engine::TimeMicros now = kDay1 + static_cast<engine::TimeMicros>(size) * 1000000;
    const auto query_of = [&](size_t i) {
      engine::KnowledgeQuery q;
      q.text = texts[i % texts.size()];
      q.top_k = config.top_k;
      q.filter.valid_at = now;
      return q;
    };
    const auto multihop_of = [&](size_t i) {
      engine::MultiHopQuery q;
      q.text = questions[i % questions.size()];
      q.top_k = config.top_k;
      q.filter.valid_at = now;
      return q;
    };
    // Exact mode must rank as the brute-force reference does (checked outside the timing).
    size_t same = 0, compared = 0;
    for (size_t i = 0; i < std::min<size_t>(30, texts.size()); ++i, ++compared) {
      auto fast = engine.semantic().Query(kKnowledgeAgent, query_of(i));
      auto ref = engine.semantic().QueryReference(kKnowledgeAgent, query_of(i));
      if (!fast.ok()) return fast.status();
      if (!ref.ok()) return ref.status();
      bool equal = ref->results.size() == fast->results.size();
      for (size_t r = 0; equal && r < ref->results.size(); ++r) {
        equal = ref->results[r].item.item_id == fast->results[r].item.item_id &&
                ref->results[r].similarity == fast->results[r].similarity;
      }
      same += equal;
    }
    std::vector<std::pair<std::string, std::function<absl::Status(size_t)>>> methods = {
        {"query exact in-process",
         [&](size_t i) { return engine.semantic().Query(kKnowledgeAgent, query_of(i)).status(); }},
        {"query reference in-process",
         [&](size_t i) {
           return engine.semantic().QueryReference(kKnowledgeAgent, query_of(i)).status();
         }},
        {"query exact gRPC",
         [&](size_t i) {
           v1::QueryKnowledgeRequest r;
           r.set_agent_id(kKnowledgeAgent);
           r.set_text(texts[i % texts.size()]);
           r.set_top_k(config.top_k);
           r.mutable_filter()->mutable_valid_at()->set_seconds(now / 1000000);
           return client.QueryKnowledge(r).status();
         }},
        {"multihop in-process",
         [&](size_t i) {
           return engine.semantic().MultiHop(kKnowledgeAgent, multihop_of(i)).status();
         }},
        {"multihop gRPC",
         [&](size_t i) {
           v1::MultiHopRequest r;
           r.set_agent_id(kKnowledgeAgent);
           r.set_text(questions[i % questions.size()]);
           r.set_top_k(config.top_k);
           r.mutable_filter()->mutable_valid_at()->set_seconds(now / 1000000);
           return client.MultiHop(r).status();
         }},
    };
    for (auto& [name, call] : methods) {
      Progress(absl::StrCat("measuring ", name, " at ", size, " items"));
      ASSIGN_OR_RETURN(KnowledgeRow row, Measure(name, config, call));
      row.items = size;
      row.nodes = knowledge.nodes();
      row.ingest_items_per_s = ingest;
      if (name == "query exact in-process") {
        row.identical = compared ? static_cast<double>(same) / static_cast<double>(compared) : 0;
      }
      rows.push_back(std::move(row));
    }
  }
  Progress("");
  server.reset();  // closes the engine before its directory goes
  std::filesystem::remove_all(data_dir);
  if (config.work_dir.empty()) std::filesystem::remove_all(work);
  return rows;
}

absl::Status WriteKnowledgeReports(const std::vector<KnowledgeRow>& rows,
                                   const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::ofstream csv(out_dir + "/knowledge.csv");
  csv << "items,nodes,method,queries,p50_ms,p99_ms,mean_ms,identical_to_reference,"
         "ingest_items_per_s\n";
  for (const KnowledgeRow& r : rows) {
    csv << absl::StrFormat("%d,%d,%s,%d,%.4f,%.4f,%.4f,%.4f,%.0f\n", r.items, r.nodes, r.method,
                           r.queries, r.p50_ms, r.p99_ms, r.mean_ms, r.identical,
                           r.ingest_items_per_s);
  }
  std::ofstream md(out_dir + "/knowledge.md");
  md << "| items | nodes | method | queries | p50 ms | p99 ms | vs reference p50 | identical |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const KnowledgeRow& r : rows) {
    double reference = 0;
    for (const KnowledgeRow& b : rows) {
      if (b.items == r.items && b.method == "query reference in-process") reference = b.p50_ms;
    }
    const bool query = r.method.rfind("query", 0) == 0;
    md << absl::StrFormat(
        "| %d | %d | %s | %d | %.3f | %.3f | %s | %s |\n", r.items, r.nodes, r.method, r.queries,
        r.p50_ms, r.p99_ms,
        query && r.p50_ms > 0 ? absl::StrFormat("%.1fx", reference / r.p50_ms) : "",
        r.identical >= 0 ? absl::StrFormat("%.3f", r.identical) : "");
  }
  if (!rows.empty()) {
    md << "\nIngest (AddKnowledge in batches of " << kBatch << ", in-process): ";
    for (const KnowledgeRow& r : rows) {
      if (r.method == "query exact in-process") {
        md << absl::StrFormat("%d items %.0f items/s; ", r.items, r.ingest_items_per_s);
      }
    }
    md << '\n';
  }
  if (!csv.good() || !md.good()) return absl::UnavailableError("cannot write the reports");
  return absl::OkStatus();
}

}  // namespace ella::tools::bench
