// ella-memory-server: one process holding every agent's memory, served over gRPC.
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/internal/program_name.h"
#include "absl/flags/internal/usage.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "ella/base/lock_order_checks.h"
#include "ella/base/malloc_tuning.h"
#include "ella/server/memory_server.h"

namespace {
const ella::server::ServerConfig kDefaults;
const ella::engine::EngineLimits kDefaultLimits;

// A library may start threads before main blocks SIGINT and SIGTERM (OpenBLAS, loaded with
// OpenCV, can start its pool when loaded); a signal the kernel hands to one of those would end
// the process without draining. The handler passes it on to the thread that waits for it, or
// keeps it for that thread while it is not running yet.
pthread_t g_signal_waiter;
std::atomic<bool> g_signal_waiter_ready{false};
std::atomic<int> g_early_signal{0};

extern "C" void ForwardSignal(int signal) {
  if (g_signal_waiter_ready.load()) {
    pthread_kill(g_signal_waiter, signal);
  } else {
    g_early_signal.store(signal);
  }
}
}  // namespace

ABSL_FLAG(std::string, listen, kDefaults.listen,
          "host:port to serve on; port 0 picks a free port (printed on stdout)");
ABSL_FLAG(std::string, data_dir, "./ella-data", "RocksDB data directory, created if missing");
ABSL_FLAG(bool, sync_writes, false,
          "fsync the write-ahead log before acknowledging each write: survives power loss, not "
          "only a process crash");
ABSL_FLAG(uint64_t, max_message_bytes, kDefaults.max_message_bytes,
          "largest gRPC message received or sent");
ABSL_FLAG(uint64_t, max_events_per_batch, kDefaultLimits.max_events_per_batch,
          "events per AddEvents call, ids per DeleteEvents call");
ABSL_FLAG(uint32_t, max_top_k, kDefaultLimits.max_top_k, "largest top_k a Retrieve may ask for");
ABSL_FLAG(uint64_t, max_image_bytes, kDefaultLimits.max_image_bytes,
          "largest encoded image (PNG/JPEG) in an event or query");
ABSL_FLAG(uint64_t, max_image_pixels, kDefaultLimits.max_image_pixels,
          "largest decoded image, width x height");
ABSL_FLAG(uint64_t, max_events_per_agent, 0,
          "live events one agent may hold (RESOURCE_EXHAUSTED beyond); 0 = no quota");
ABSL_FLAG(uint64_t, max_bytes_per_agent, 0,
          "bytes one agent may store: records, vectors, images (RESOURCE_EXHAUSTED beyond); "
          "0 = no quota");
ABSL_FLAG(uint64_t, block_cache_mb, 64, "RocksDB block cache in MiB");
ABSL_FLAG(uint64_t, spatial_write_buffer_mb, 256,
          "RocksDB memtable of the spatial family in MiB (up to three are held): voxel blocks "
          "are rewritten as frames arrive, and a larger one collapses more rewrites before "
          "they are flushed and compacted");
ABSL_FLAG(uint32_t, search_threads, 0,
          "threads that work on one large retrieval, the calling one included; 0 = one per core");
ABSL_FLAG(std::string, log_level, "info", "trace, debug, info, warn, error or off");
ABSL_FLAG(bool, auth, false,
          "require a bearer token on every call; the first start creates an admin token in "
          "--admin_token_file");
ABSL_FLAG(bool, allow_unauthenticated_remote, false,
          "serve a non-loopback address without --auth (refused otherwise)");
ABSL_FLAG(std::string, admin_token_file, "",
          "where the first admin token's secret is written (default <data_dir>/admin-token)");
ABSL_FLAG(std::string, token_signing_key_file, "",
          "file with a key of at least 32 bytes (openssl rand -base64 32) that signs tokens; "
          "give every shard the same one so tokens work on all of them");
ABSL_FLAG(std::string, tls_cert, "", "PEM certificate chain: serve TLS (with --tls_key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA certificates: clients must present a certificate signed by one");

int main(int argc, char** argv) {
  ella::DisableLockOrderChecks();
  ella::KeepFreedMemoryForReuse();
  absl::SetProgramUsageMessage(
      "Ella Memory server: episodic memory for embodied agents over gRPC.\n"
      "Usage: ella-memory-server [--listen=127.0.0.1:50051] [--data_dir=./ella-data] ...\n"
      "Flags may be written with dashes or underscores (--data-dir or --data_dir).");
  absl::FlagsUsageConfig usage;
  usage.contains_help_flags = [](absl::string_view file) {
    return absl::EndsWith(file, "server/src/main.cc");
  };
  usage.contains_helpshort_flags = usage.contains_help_flags;
  // Abseil's own --version describes how Abseil was built, not this program.
  usage.version_string = [] {
    return std::string("ella-memory-server " ELLA_VERSION " (" ELLA_BUILD_TYPE
#ifdef NDEBUG
                       ", assertions off"
#else
                       ", assertions on"
#endif
                       ")\n");
  };
  absl::SetFlagsUsageConfig(usage);
  // Accept --data-dir as well as --data_dir: people type both.
  std::vector<std::string> normalised(argv, argv + argc);
  for (std::string& arg : normalised) {
    if (arg.rfind("--", 0) != 0) continue;
    const size_t end = std::min(arg.find('='), arg.size());
    for (size_t i = 2; i < end; ++i) {
      if (arg[i] == '-') arg[i] = '_';
    }
  }
  // Help on -h as well, and with exit status 0 (Abseil's --help exits with 1).
  for (const std::string& arg : normalised) {
    if (arg == "-h" || arg == "--help" || arg == "-help") {
      absl::flags_internal::SetProgramInvocationName(argv[0]);
      absl::flags_internal::FlagsHelp(std::cout, "server/src/main.cc",
                                      absl::flags_internal::HelpFormat::kHumanReadable,
                                      absl::ProgramUsageMessage());
      return 0;
    }
  }
  std::vector<char*> args;
  args.reserve(normalised.size());
  for (std::string& arg : normalised) args.push_back(arg.data());
  absl::ParseCommandLine(static_cast<int>(args.size()), args.data());

  auto logger = spdlog::stderr_color_mt("ella");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(absl::GetFlag(FLAGS_log_level)));

  ella::server::ServerConfig config;
  config.listen = absl::GetFlag(FLAGS_listen);
  config.max_message_bytes = absl::GetFlag(FLAGS_max_message_bytes);
  config.engine.data_dir = absl::GetFlag(FLAGS_data_dir);
  config.engine.sync_writes = absl::GetFlag(FLAGS_sync_writes);
  config.engine.block_cache_bytes = absl::GetFlag(FLAGS_block_cache_mb) << 20;
  config.engine.spatial_write_buffer_bytes = absl::GetFlag(FLAGS_spatial_write_buffer_mb) << 20;
  config.engine.search_threads = absl::GetFlag(FLAGS_search_threads);
  config.auth = absl::GetFlag(FLAGS_auth);
  config.allow_unauthenticated_remote = absl::GetFlag(FLAGS_allow_unauthenticated_remote);
  config.admin_token_file = absl::GetFlag(FLAGS_admin_token_file);
  config.token_signing_key_file = absl::GetFlag(FLAGS_token_signing_key_file);
  config.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  config.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  config.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  ella::engine::EngineLimits& limits = config.engine.limits;
  limits.max_events_per_batch = absl::GetFlag(FLAGS_max_events_per_batch);
  limits.max_top_k = absl::GetFlag(FLAGS_max_top_k);
  limits.max_image_bytes = absl::GetFlag(FLAGS_max_image_bytes);
  limits.max_image_pixels = absl::GetFlag(FLAGS_max_image_pixels);
  limits.max_events_per_agent = absl::GetFlag(FLAGS_max_events_per_agent);
  limits.max_bytes_per_agent = absl::GetFlag(FLAGS_max_bytes_per_agent);
  if (limits.max_events_per_batch == 0 || limits.max_top_k == 0) {
    spdlog::critical("--max_events_per_batch and --max_top_k must be at least 1");
    return 2;
  }

  // Signals are taken by one thread with sigwait, so shutdown runs in normal thread context.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  struct sigaction forward = {};
  forward.sa_handler = ForwardSignal;
  forward.sa_flags = SA_RESTART;
  sigaction(SIGINT, &forward, nullptr);
  sigaction(SIGTERM, &forward, nullptr);

  absl::StatusOr<std::unique_ptr<ella::server::MemoryServer>> server =
      ella::server::MemoryServer::Start(config);
  if (!server.ok()) {
    spdlog::critical("cannot start: {}", server.status().ToString());
    return 1;
  }
  spdlog::info("data directory {} (sync writes {})", config.engine.data_dir,
               config.engine.sync_writes ? "on" : "off");
  // The one line on stdout: scripts and tests wait for it to learn the bound address.
  std::cout << "ella-memory-server listening on " << (*server)->address() << std::endl;

  std::thread signal_thread([&] {
    g_signal_waiter = pthread_self();
    g_signal_waiter_ready.store(true);
    int received = g_early_signal.load();
    if (received == 0) sigwait(&signals, &received);
    spdlog::info("received {}, shutting down", received == SIGINT ? "SIGINT" : "SIGTERM");
    (*server)->Shutdown();
  });
  (*server)->Wait();
  signal_thread.join();
  server->reset();
  spdlog::info("stopped; all acknowledged writes are on disk");
  return 0;
}
