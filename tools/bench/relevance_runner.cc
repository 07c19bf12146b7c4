#include "relevance_runner.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

#include "absl/strings/str_cat.h"

namespace ella::tools::bench {
namespace {

absl::StatusOr<std::vector<std::string>> Sentences(const nlohmann::json& j, const char* key,
                                                   size_t line) {
  if (!j.contains(key) || !j[key].is_array() || j[key].empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("line ", line, ": \"", key, "\" must be a non-empty list of sentences"));
  }
  std::vector<std::string> out;
  for (const nlohmann::json& s : j[key]) {
    if (!s.is_string() || s.get<std::string>().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("line ", line, ": \"", key, "\" holds something not a sentence"));
    }
    out.push_back(s.get<std::string>());
  }
  return out;
}

double Dot(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || b.empty() || a.size() != b.size()) return 0;
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}

}  // namespace

absl::StatusOr<std::vector<RelevanceQuery>> LoadRelevanceSet(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::vector<RelevanceQuery> set;
  std::set<std::string> ids;
  std::string text;
  for (size_t line = 1; std::getline(in, text); ++line) {
    if (text.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (!j.is_object())
      return absl::InvalidArgumentError(absl::StrCat("line ", line, ": not JSON"));
    RelevanceQuery q;
    for (auto [key, field] : {std::pair{"id", &q.id}, {"topic", &q.topic}, {"query", &q.query}}) {
      if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty()) {
        return absl::InvalidArgumentError(absl::StrCat("line ", line, ": \"", key, "\" missing"));
      }
      *field = j[key].get<std::string>();
    }
    absl::StatusOr<std::vector<std::string>> relevant = Sentences(j, "relevant", line);
    if (!relevant.ok()) return relevant.status();
    absl::StatusOr<std::vector<std::string>> distractors = Sentences(j, "distractors", line);
    if (!distractors.ok()) return distractors.status();
    q.relevant = *std::move(relevant);
    q.distractors = *std::move(distractors);
    for (const std::string& d : q.distractors) {
      if (std::find(q.relevant.begin(), q.relevant.end(), d) != q.relevant.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat("line ", line, ": \"", d, "\" is both relevant and a distractor"));
      }
    }
    if (!ids.insert(q.id).second) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line, ": id ", q.id, " repeated"));
    }
    set.push_back(std::move(q));
  }
  return set;
}

RelevanceResult EvaluateEmbedder(
    const std::vector<RelevanceQuery>& set,
    const std::function<std::vector<float>(absl::string_view)>& embed) {
  // The corpus: every sentence of the set once, in the set's order.
  std::vector<std::string> corpus;
  std::map<std::string, size_t> index;
  for (const RelevanceQuery& q : set) {
    for (const auto* list : {&q.relevant, &q.distractors}) {
      for (const std::string& s : *list) {
        if (index.emplace(s, corpus.size()).second) corpus.push_back(s);
      }
    }
  }
  std::vector<std::vector<float>> vectors;
  vectors.reserve(corpus.size());
  for (const std::string& s : corpus) vectors.push_back(embed(s));

  RelevanceResult result;
  result.documents = corpus.size();
  std::vector<size_t> order(corpus.size());
  std::vector<double> score(corpus.size());
  for (const RelevanceQuery& q : set) {
    const std::vector<float> query = embed(q.query);
    for (size_t d = 0; d < corpus.size(); ++d) score[d] = Dot(query, vectors[d]);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return score[a] > score[b]; });
    std::set<size_t> relevant;
    for (const std::string& s : q.relevant) relevant.insert(index.at(s));
    size_t in_top = 0;
    double reciprocal = 0;
    for (size_t rank = 0; rank < order.size(); ++rank) {
      if (!relevant.contains(order[rank])) continue;
      if (rank < 10) ++in_top;
      if (reciprocal == 0) reciprocal = 1.0 / static_cast<double>(rank + 1);
    }
    const double recall = static_cast<double>(in_top) / static_cast<double>(relevant.size());
    for (RelevanceScore* s : {&result.all, &result.by_topic[q.topic]}) {
      ++s->queries;
      s->recall_at_10 += recall;
      s->mrr += reciprocal;
    }
  }
  const auto mean = [](RelevanceScore& s) {
    if (s.queries == 0) return;
    s.recall_at_10 /= static_cast<double>(s.queries);
    s.mrr /= static_cast<double>(s.queries);
  };
  mean(result.all);
  for (auto& [topic, s] : result.by_topic) mean(s);
  return result;
}

}  // namespace ella::tools::bench
