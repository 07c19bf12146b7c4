#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "ella/agent/backbone.h"

namespace ella::agent {

/// A backbone that asks any OpenAI-compatible chat-completions endpoint (vLLM, llama.cpp
/// server, Ollama, OpenAI): POST {base_url}/chat/completions in JSON mode, with the prompts of
/// agent/prompts/. An answer that is not the JSON a call expects is asked for again, up to
/// max_attempts; then React falls back to "no reaction" (counted in stats()) and the other calls
/// return the last error.
struct OpenAiConfig {
  /// Up to and including the API version, e.g. http://127.0.0.1:8000/v1 or
  /// https://api.openai.com/v1.
  std::string base_url;
  std::string model;  ///< the "model" field of every request
  /// The environment variable holding the API key (sent as a bearer token); an unset variable
  /// sends none, as local servers expect.
  std::string api_key_env = "OPENAI_API_KEY";
  std::chrono::milliseconds timeout{60000};  ///< per request, connecting included
  int max_attempts = 3;                      ///< per call: 1 + retries
  /// Wait before the first retry; doubled for each next one.
  std::chrono::milliseconds initial_backoff{500};
  double temperature = 0.0;
  /// When set, every prompt and answer is appended to this file as one JSON line.
  std::string trace_path;
};

/// INVALID_ARGUMENT naming the field for a config that cannot work (no URL, no model, ...).
absl::StatusOr<std::unique_ptr<Backbone>> MakeOpenAiBackbone(const OpenAiConfig& config);

}  // namespace ella::agent
