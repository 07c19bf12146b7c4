#include <httplib.h>

#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "backbones/answer_parsing.h"
#include "backbones/prompt_render.h"
#include "backbones/prompt_texts.h"
#include "ella/agent/openai_backbone.h"
#include "ella/base/status_macros.h"
#include "spdlog/spdlog.h"

namespace ella::agent {
namespace {

using Json = nlohmann::json;

/// scheme://host[:port] and the path prefix of a base URL.
struct Endpoint {
  std::string origin;
  std::string path;
};

absl::StatusOr<Endpoint> SplitUrl(const std::string& url) {
  const size_t scheme_end = url.find("://");
  if (scheme_end == std::string::npos ||
      (url.compare(0, scheme_end, "http") != 0 && url.compare(0, scheme_end, "https") != 0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "base_url: expected http://HOST[:PORT]/PATH or https://..., got \"", url, "\""));
  }
  const size_t path_start = url.find('/', scheme_end + 3);
  Endpoint e;
  e.origin = url.substr(0, path_start);
  e.path = path_start == std::string::npos ? "" : url.substr(path_start);
  while (!e.path.empty() && e.path.back() == '/') e.path.pop_back();
  if (e.origin.size() <= scheme_end + 3) return absl::InvalidArgumentError("base_url: no host");
  return e;
}

class OpenAiBackbone : public Backbone {
 public:
  OpenAiBackbone(const OpenAiConfig& config, Endpoint endpoint, std::string api_key)
      : config_(config), endpoint_(std::move(endpoint)), api_key_(std::move(api_key)) {}

  absl::StatusOr<DaySchedule> Schedule(const ScheduleRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["memories"] = FormatMemories(r.memories, r.zone);
    DaySchedule schedule;
    RETURN_IF_ERROR(Ask("schedule", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(schedule.activities, ParseActivities(answer, r.now, r.zone));
      return absl::OkStatus();
    }));
    return schedule;
  }

  Reaction React(const ReactionRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["place"] = r.place;
    values["memories"] = FormatMemories(r.memories, r.zone);
    values["schedule"] = FormatActivities(r.remaining, r.zone);
    values["agents_in_view"] = FormatList(r.agents_in_view);
    values["objects_in_view"] = FormatList(r.objects_in_view);
    Reaction reaction;
    const absl::Status status = Ask("reaction", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(reaction, ParseReaction(answer, r.now, r.zone));
      return absl::OkStatus();
    });
    if (!status.ok()) {
      std::lock_guard lock(mu_);
      ++stats_.fallbacks;
      spdlog::warn("backbone: no usable reaction for {} ({}); carrying on with the schedule",
                   r.character.name, std::string(status.message()));
      return Reaction{ReactionKind::kNothing, "the backbone gave no usable answer", {}, "", ""};
    }
    return reaction;
  }

  absl::StatusOr<Utterance> Utter(const UtteranceRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["place"] = r.place;
    values["partner"] = r.partner;
    values["memories"] = FormatMemories(r.memories, r.zone);
    values["conversation"] = FormatConversation(r.conversation);
    Utterance utterance;
    RETURN_IF_ERROR(Ask("utterance", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(utterance, ParseUtterance(answer));
      return absl::OkStatus();
    }));
    return utterance;
  }

  absl::StatusOr<std::string> Summarize(const SummaryRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["participants"] = FormatList(r.participants);
    values["conversation"] = FormatConversation(r.conversation);
    std::string summary;
    RETURN_IF_ERROR(Ask("summary", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(summary, ParseSummary(answer));
      return absl::OkStatus();
    }));
    return summary;
  }

  absl::StatusOr<int> RateImportance(const ImportanceRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["kind"] = r.kind;
    values["description"] = r.description;
    int importance = 0;
    RETURN_IF_ERROR(Ask("importance", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(importance, ParseImportance(answer));
      return absl::OkStatus();
    }));
    return importance;
  }

  absl::StatusOr<std::vector<ExtractedFact>> ExtractKnowledge(const KnowledgeRequest& r) override {
    std::map<std::string, std::string> values = CharacterValues(r.character, r.now, r.zone);
    values["text"] = r.text;
    std::vector<ExtractedFact> facts;
    RETURN_IF_ERROR(Ask("knowledge", values, [&](const Json& answer) -> absl::Status {
      ASSIGN_OR_RETURN(facts, ParseFacts(answer));
      return absl::OkStatus();
    }));
    return facts;
  }

  BackboneStats stats() const override {
    std::lock_guard lock(mu_);
    return stats_;
  }

 private:
  /// Renders the call's prompt, asks until `accept` takes an answer or the attempts run out.
  template <typename Accept>
  absl::Status Ask(const std::string& call, const std::map<std::string, std::string>& values,
                   Accept accept) {
    ASSIGN_OR_RETURN(std::string system, RenderTemplate(*PromptText("system"), values));
    ASSIGN_OR_RETURN(std::string prompt, RenderTemplate(*PromptText(call), values));
    {
      std::lock_guard lock(mu_);
      ++stats_.calls;
    }
    absl::Status last;
    std::chrono::milliseconds backoff = config_.initial_backoff;
    for (int attempt = 1; attempt <= config_.max_attempts; ++attempt) {
      if (attempt > 1) {
        {
          std::lock_guard lock(mu_);
          ++stats_.retries;
        }
        std::this_thread::sleep_for(backoff);  // the endpoint's own pace, not synchronisation
        backoff *= 2;
      }
      absl::StatusOr<std::string> content = Post(system, prompt);
      absl::Status status = content.status();
      if (content.ok()) {
        const Json answer = Json::parse(*content, nullptr, /*allow_exceptions=*/false);
        status = answer.is_discarded() ? absl::InvalidArgumentError("the answer is not JSON")
                                       : accept(answer);
      }
      Trace(call, attempt, prompt, content.ok() ? *content : "", status);
      if (status.ok()) return status;
      last =
          absl::Status(status.code(), absl::StrCat(call, " (attempt ", attempt, " of ",
                                                   config_.max_attempts, "): ", status.message()));
      spdlog::info("backbone: {}", std::string(last.message()));
      // A refused request (bad key, unknown model) will not change by asking again.
      if (status.code() == absl::StatusCode::kPermissionDenied ||
          status.code() == absl::StatusCode::kFailedPrecondition) {
        break;
      }
    }
    return last;
  }

  /// One chat-completions request; the answer's message content.
  absl::StatusOr<std::string> Post(const std::string& system, const std::string& prompt) {
    const Json body = {
        {"model", config_.model},
        {"temperature", config_.temperature},
        {"response_format", {{"type", "json_object"}}},
        {"messages", Json::array({{{"role", "system"}, {"content", system}},
                                  {{"role", "user"}, {"content", prompt}}})},
    };
    httplib::Client client(endpoint_.origin);
    const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(config_.timeout);
    const auto micros =
        std::chrono::duration_cast<std::chrono::microseconds>(config_.timeout - seconds);
    client.set_connection_timeout(seconds.count(), micros.count());
    client.set_read_timeout(seconds.count(), micros.count());
    client.set_write_timeout(seconds.count(), micros.count());
    httplib::Headers headers;
    if (!api_key_.empty()) headers.emplace("Authorization", "Bearer " + api_key_);
    const std::string url = endpoint_.path + "/chat/completions";
    httplib::Result result = client.Post(url, headers, body.dump(), "application/json");
    if (!result) {
      const httplib::Error error = result.error();
      const std::string where = absl::StrCat(endpoint_.origin, url);
      if (error == httplib::Error::Read || error == httplib::Error::Write ||
          error == httplib::Error::ConnectionTimeout) {
        return absl::DeadlineExceededError(
            absl::StrCat("no answer from ", where, " within ", config_.timeout.count(), " ms"));
      }
      return absl::UnavailableError(
          absl::StrCat("cannot reach ", where, ": ", httplib::to_string(error)));
    }
    if (result->status == 401 || result->status == 403) {
      return absl::PermissionDeniedError(
          absl::StrCat("HTTP ", result->status, " from ", endpoint_.origin, url,
                       ": check the API key in $", config_.api_key_env));
    }
    if (result->status == 404 || result->status == 400) {
      return absl::FailedPreconditionError(
          absl::StrCat("HTTP ", result->status, " from ", endpoint_.origin, url, " (model \"",
                       config_.model, "\"): ", result->body.substr(0, 300)));
    }
    if (result->status != 200) {
      return absl::UnavailableError(
          absl::StrCat("HTTP ", result->status, " from ", endpoint_.origin, url));
    }
    const Json response = Json::parse(result->body, nullptr, /*allow_exceptions=*/false);
    if (response.is_discarded() || !response.contains("choices") ||
        !response["choices"].is_array() || response["choices"].empty() ||
        !response["choices"][0].contains("message") ||
        !response["choices"][0]["message"].contains("content") ||
        !response["choices"][0]["message"]["content"].is_string()) {
      return absl::InvalidArgumentError("the response has no choices[0].message.content");
    }
    return response["choices"][0]["message"]["content"].get<std::string>();
  }

  void Trace(const std::string& call, int attempt, const std::string& prompt,
             const std::string& answer, const absl::Status& status) {
    if (config_.trace_path.empty()) return;
    const Json line = {
        {"call", call},           {"attempt", attempt},
        {"model", config_.model}, {"prompt", prompt},
        {"answer", answer},       {"status", status.ok() ? "ok" : status.ToString()}};
    std::lock_guard lock(mu_);
    std::ofstream out(config_.trace_path, std::ios::app);
    out << line.dump() << "\n";
  }

  const OpenAiConfig config_;
  const Endpoint endpoint_;
  const std::string api_key_;
  mutable std::mutex mu_;  ///< guards stats_ and the trace file
  BackboneStats stats_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Backbone>> MakeOpenAiBackbone(const OpenAiConfig& config) {
  ASSIGN_OR_RETURN(Endpoint endpoint, SplitUrl(config.base_url));
  if (config.model.empty()) return absl::InvalidArgumentError("model: required");
  if (config.max_attempts < 1) return absl::InvalidArgumentError("max_attempts: must be >= 1");
  if (config.timeout.count() <= 0) return absl::InvalidArgumentError("timeout: must be > 0");
  if (config.initial_backoff.count() < 0) {
    return absl::InvalidArgumentError("initial_backoff: must be >= 0");
  }
  const char* key = config.api_key_env.empty() ? nullptr : std::getenv(config.api_key_env.c_str());
  return std::make_unique<OpenAiBackbone>(config, std::move(endpoint), key ? key : "");
}

}  // namespace ella::agent
