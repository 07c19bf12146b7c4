#include "load_runner.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "bench_util.h"
#include "ella/base/status_macros.h"
#include "ella/client/memory_client.h"
#include "ella/server/memory_server.h"
#include "synthetic_town.h"

namespace ella::tools::bench {
namespace {

namespace v1 = ::ella::memory::v1;
using Clock = std::chrono::steady_clock;

std::string AgentId(size_t a) { return absl::StrCat("load-agent-", a); }

/// Latencies of one thread, by wall-clock second.
struct ThreadRecord {
  std::vector<std::vector<double>> add_ms, retrieve_ms;
  std::vector<size_t> errors, late;
  std::string first_error;

  explicit ThreadRecord(size_t seconds)
      : add_ms(seconds), retrieve_ms(seconds), errors(seconds, 0), late(seconds, 0) {}
};

double Ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

/// One client thread: its agents, each due once per second at a fixed offset in the second.
void Drive(const std::string& address, const LoadConfig& config, size_t thread,
           Clock::time_point start, size_t seconds, ThreadRecord& record) {
  client::ClientConfig cc;
  cc.target = address;
  cc.token = config.token;
  cc.deadline = std::chrono::seconds(10);
  client::MemoryClient client(cc);
  TownConfig town_config;
  town_config.seed = config.seed * 7919 + static_cast<uint32_t>(thread);
  SyntheticTown town(town_config);
  for (size_t s = 0; s < seconds; ++s) {
    for (size_t a = thread; a < config.agents; a += config.client_threads) {
      const Clock::time_point due =
          start + std::chrono::microseconds(static_cast<int64_t>(
                      (static_cast<double>(s) + static_cast<double>(a) / config.agents) * 1e6));
      // Pacing of an open-loop load generator, not synchronisation.
      std::this_thread::sleep_until(due);
      const Clock::time_point begin = Clock::now();
      if (begin - due > std::chrono::seconds(1)) ++record.late[s];
      const std::string agent = AgentId(a);
      std::vector<v1::Event> events = town.NextEvents(1);
      absl::Status status = client.AddEvents(agent, std::move(events)).status();
      const Clock::time_point added = Clock::now();
      v1::RetrieveRequest q = town.MakeQuery(agent, config.top_k);
      q.set_read_only(false);  // agents mark what they recall, as in the paper
      if (status.ok()) status = client.Retrieve(q).status();
      const Clock::time_point retrieved = Clock::now();
      if (!status.ok()) {
        ++record.errors[s];
        if (record.first_error.empty()) record.first_error = status.ToString();
        continue;
      }
      record.add_ms[s].push_back(Ms(begin, added));
      record.retrieve_ms[s].push_back(Ms(added, retrieved));
    }
  }
}

}  // namespace

absl::StatusOr<LoadResult> RunLoad(const LoadConfig& config) {
  if (config.agents == 0 || config.client_threads == 0 || config.duration_s < 1) {
    return absl::InvalidArgumentError("load: agents, client threads >= 1 and duration >= 1 s");
  }
  std::unique_ptr<server::MemoryServer> server;
  std::string address = config.target;
  if (address.empty()) {
    std::string work = config.work_dir;
    if (work.empty()) {
      work = (std::filesystem::temp_directory_path() / "ella-load-XXXXXX").string();
      if (::mkdtemp(work.data()) == nullptr) {
        return absl::InternalError("cannot create a temp dir");
      }
    }
    std::filesystem::create_directories(work);
    std::filesystem::remove_all(work + "/data");
    server::ServerConfig server_config;
    server_config.listen = "127.0.0.1:0";
    server_config.engine.data_dir = work + "/data";
    server_config.engine.search_threads = config.search_threads;
    ASSIGN_OR_RETURN(server, server::MemoryServer::Start(server_config));
    address = server->address();
  }
  {
    client::ClientConfig cc;
    cc.target = address;
    cc.token = config.token;
    client::MemoryClient admin(cc);
    for (size_t a = 0; a < config.agents; ++a) {
      v1::CreateAgentRequest create;
      create.set_agent_id(AgentId(a));
      absl::Status created = admin.CreateAgent(create).status();
      // A target keeps the agents of an earlier run: they are loaded again.
      if (!created.ok() && !absl::IsAlreadyExists(created)) return created;
    }
  }

  const size_t seconds = static_cast<size_t>(config.duration_s);
  std::vector<ThreadRecord> records(config.client_threads, ThreadRecord(seconds));
  std::vector<double> rss_mb(seconds, 0.0);
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(200);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < config.client_threads; ++t) {
    threads.emplace_back(Drive, std::cref(address), std::cref(config), t, start, seconds,
                         std::ref(records[t]));
  }
  for (size_t s = 0; s < seconds; ++s) {
    std::this_thread::sleep_until(start + std::chrono::seconds(s + 1));
    rss_mb[s] = static_cast<double>(ResidentBytes()) / (1 << 20);
    Progress(Bar(absl::StrCat("load: ", config.agents, " agents"), s + 1, seconds));
  }
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "\n");

  LoadResult result;
  std::vector<double> all_add, all_retrieve;
  for (size_t s = 0; s < seconds; ++s) {
    LoadSecond second;
    second.second = s;
    std::vector<double> add, retrieve;
    for (const ThreadRecord& r : records) {
      add.insert(add.end(), r.add_ms[s].begin(), r.add_ms[s].end());
      retrieve.insert(retrieve.end(), r.retrieve_ms[s].begin(), r.retrieve_ms[s].end());
      second.errors += r.errors[s];
      second.late += r.late[s];
    }
    second.calls = 2 * (add.size() + second.errors);
    second.add_p50_ms = Percentile(add, 0.5);
    second.add_p99_ms = Percentile(add, 0.99);
    second.retrieve_p50_ms = Percentile(retrieve, 0.5);
    second.retrieve_p99_ms = Percentile(retrieve, 0.99);
    second.rss_mb = rss_mb[s];
    result.calls += second.calls;
    result.errors += second.errors;
    result.late += second.late;
    result.max_rss_mb = std::max(result.max_rss_mb, second.rss_mb);
    all_add.insert(all_add.end(), add.begin(), add.end());
    all_retrieve.insert(all_retrieve.end(), retrieve.begin(), retrieve.end());
    result.seconds.push_back(second);
  }
  result.add_p50_ms = Percentile(all_add, 0.5);
  result.add_p99_ms = Percentile(all_add, 0.99);
  result.retrieve_p50_ms = Percentile(all_retrieve, 0.5);
  result.retrieve_p99_ms = Percentile(all_retrieve, 0.99);
  for (const ThreadRecord& r : records) {
    if (!r.first_error.empty()) {
      std::fprintf(stderr, "first error: %s\n", r.first_error.c_str());
      break;
    }
  }
  return result;
}

namespace {

absl::Status WritePlot(const LoadResult& result, const std::string& path) {
  constexpr int kWidth = 900, kPanel = 280, kMargin = 70;
  cv::Mat image(2 * kPanel + 2 * kMargin, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(40, 40, 40), grid(220, 220, 220);
  const double seconds = std::max<double>(1, static_cast<double>(result.seconds.size()));
  const auto panel = [&](int top, const std::string& title, double max_value,
                         const std::vector<std::pair<std::string, std::vector<double>>>& lines) {
    max_value = std::max(max_value, 1e-9) * 1.1;
    const auto to_pixel = [&](double x, double y) {
      return cv::Point(kMargin + static_cast<int>(x / seconds * (kWidth - 2 * kMargin)),
                       top + kPanel - static_cast<int>(y / max_value * kPanel));
    };
    for (int i = 0; i <= 4; ++i) {
      const double y = max_value * i / 4;
      cv::line(image, to_pixel(0, y), to_pixel(seconds, y), grid);
      cv::putText(image, absl::StrFormat("%.3g", y), to_pixel(0, y) + cv::Point(-65, 5),
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, ink);
    }
    cv::putText(image, title, cv::Point(kMargin, top - 12), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 2);
    const cv::Scalar palette[] = {{200, 80, 30}, {30, 120, 220}};
    for (size_t l = 0; l < lines.size(); ++l) {
      const std::vector<double>& v = lines[l].second;
      for (size_t i = 1; i < v.size(); ++i) {
        cv::line(image, to_pixel(static_cast<double>(i - 1), v[i - 1]),
                 to_pixel(static_cast<double>(i), v[i]), palette[l % 2], 2, cv::LINE_AA);
      }
      const cv::Point legend(kWidth - kMargin - 220, top + 15 + 20 * static_cast<int>(l));
      cv::line(image, legend, legend + cv::Point(25, 0), palette[l % 2], 3);
      cv::putText(image, lines[l].first, legend + cv::Point(32, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  ink);
    }
  };
  std::vector<double> add_p99, retrieve_p99, rss;
  double max_ms = 0, max_rss = 0;
  for (const LoadSecond& s : result.seconds) {
    add_p99.push_back(s.add_p99_ms);
    retrieve_p99.push_back(s.retrieve_p99_ms);
    rss.push_back(s.rss_mb);
    max_ms = std::max({max_ms, s.add_p99_ms, s.retrieve_p99_ms});
    max_rss = std::max(max_rss, s.rss_mb);
  }
  panel(kMargin, "p99 latency per second (ms)", max_ms,
        {{"AddEvents p99", add_p99}, {"Retrieve p99", retrieve_p99}});
  panel(2 * kMargin + kPanel, "resident memory (MiB) against seconds", max_rss, {{"RSS", rss}});
  try {
    if (!cv::imwrite(path, image)) return absl::InternalError(absl::StrCat("cannot write ", path));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteLoadReports(const LoadConfig& config, const LoadResult& result,
                              const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::ofstream csv(out_dir + "/load.csv");
  csv << "second,calls,errors,late,add_p50_ms,add_p99_ms,retrieve_p50_ms,retrieve_p99_ms,rss_mb\n";
  for (const LoadSecond& s : result.seconds) {
    csv << absl::StrFormat("%d,%d,%d,%d,%.3f,%.3f,%.3f,%.3f,%.1f\n", s.second, s.calls, s.errors,
                           s.late, s.add_p50_ms, s.add_p99_ms, s.retrieve_p50_ms, s.retrieve_p99_ms,
                           s.rss_mb);
  }
  std::ofstream md(out_dir + "/load.md");
  md << absl::StrFormat(
      "ella-bench load: %d agents, each adding one event and retrieving (top %d, touching) once "
      "per second, %d client threads, %.0f s, %s\n\n"
      "| calls | errors | late | AddEvents p50 / p99 ms | Retrieve p50 / p99 ms | max RSS MiB |\n"
      "|---:|---:|---:|---:|---:|---:|\n"
      "| %d | %d | %d | %.3f / %.3f | %.3f / %.3f | %.0f |\n",
      config.agents, config.top_k, config.client_threads, config.duration_s,
      config.target.empty() ? std::string("in-process server")
                            : absl::StrCat("against ", config.target, " (RSS: the clients only)"),
      result.calls, result.errors, result.late, result.add_p50_ms, result.add_p99_ms,
      result.retrieve_p50_ms, result.retrieve_p99_ms, result.max_rss_mb);
  if (!csv || !md) return absl::InternalError(absl::StrCat("cannot write into ", out_dir));
  return WritePlot(result, out_dir + "/load.png");
}

}  // namespace ella::tools::bench
