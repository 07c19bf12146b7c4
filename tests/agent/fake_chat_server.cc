#include "fake_chat_server.h"

#include <fstream>
#include <stdexcept>

namespace ella::agent::testing {

FakeChatServer::FakeChatServer() {
  server_.Post("/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
    RecordedReply reply{"", 500, false};
    {
      std::lock_guard lock(mu_);
      requests_.push_back(nlohmann::json::parse(req.body, nullptr, false));
      last_authorization_ = req.get_header_value("Authorization");
      if (!replies_.empty()) {
        reply = replies_.front();
        replies_.pop_front();
      }
    }
    // Bounded, so that a test that fails before releasing it cannot hang the suite.
    if (reply.held) released_.WaitForNotificationWithTimeout(absl::Seconds(30));
    res.status = reply.status;
    const nlohmann::json body = {
        {"id", "chatcmpl-recorded"},
        {"object", "chat.completion"},
        {"choices",
         nlohmann::json::array({{{"index", 0},
                                 {"message", {{"role", "assistant"}, {"content", reply.content}}},
                                 {"finish_reason", "stop"}}})}};
    res.set_content(reply.status == 200 ? body.dump() : "{\"error\": \"recorded\"}",
                    "application/json");
  });
  // Bound and listening before the constructor returns: a client may connect at once.
  port_ = server_.bind_to_any_port("127.0.0.1");
  if (port_ <= 0) throw std::runtime_error("cannot bind a loopback port");
  thread_ = std::thread([this] { server_.listen_after_bind(); });
}

FakeChatServer::~FakeChatServer() {
  ReleaseHeld();
  server_.stop();
  thread_.join();
}

void FakeChatServer::ReleaseHeld() {
  std::lock_guard lock(mu_);  // Notify() may be called once only
  if (!released_.HasBeenNotified()) released_.Notify();
}

void FakeChatServer::Play(std::vector<RecordedReply> replies) {
  std::lock_guard lock(mu_);
  replies_.assign(replies.begin(), replies.end());
}

std::vector<RecordedReply> FakeChatServer::LoadRecording(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<RecordedReply> replies;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json entry = nlohmann::json::parse(line);
    replies.push_back({entry.at("content").get<std::string>(), entry.value("status", 200)});
  }
  return replies;
}

std::string FakeChatServer::base_url() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/v1";
}

std::vector<nlohmann::json> FakeChatServer::requests() const {
  std::lock_guard lock(mu_);
  return requests_;
}

std::string FakeChatServer::last_authorization() const {
  std::lock_guard lock(mu_);
  return last_authorization_;
}

}  // namespace ella::agent::testing
