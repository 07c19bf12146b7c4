#pragma once

// A real HTTP server on loopback that plays a recorded model: each chat-completions request is
// answered with the next recorded reply, and every request is kept for the test to inspect.
#include <httplib.h>

#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"

namespace ella::agent::testing {

/// One recorded reply: the message content of a 200 answer, or another HTTP status.
struct RecordedReply {
  std::string content;
  int status = 200;
  /// The reply waits for ReleaseHeld() first (a model that is too slow for the client).
  bool held = false;
};

class FakeChatServer {
 public:
  /// Listens on 127.0.0.1 at a port the system picks, path prefix /v1.
  FakeChatServer();
  ~FakeChatServer();

  /// Replies to play, in order; a request beyond them gets HTTP 500.
  void Play(std::vector<RecordedReply> replies);
  /// Lets held replies go (the destructor does too, so that it never waits on one).
  void ReleaseHeld();
  /// The replies of tests/agent/recorded_model.jsonl ({"content": ...} per line).
  static std::vector<RecordedReply> LoadRecording(const std::string& path);

  std::string base_url() const;
  /// The bodies of the requests received so far, parsed.
  std::vector<nlohmann::json> requests() const;
  /// The Authorization header of the last request ("" if none).
  std::string last_authorization() const;

 private:
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  absl::Notification released_;
  mutable std::mutex mu_;
  std::deque<RecordedReply> replies_;
  std::vector<nlohmann::json> requests_;
  std::string last_authorization_;
};

}  // namespace ella::agent::testing
