#include "synthetic_town.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace ella::tools::bench {
namespace {

constexpr int64_t kDay1Seconds = 1746090000;  // 2025-05-01T09:00:00Z
constexpr int kTopicWords = 6;
const char* const kVocabulary[] = {
    "coffee",  "latte",    "bread",    "apples",   "books",    "jazz",     "party",   "picnic",
    "river",   "train",    "ticket",   "office",   "meeting",  "report",   "garden",  "flowers",
    "soccer",  "school",   "lesson",   "market",   "fish",     "bakery",   "cake",    "music",
    "guitar",  "movie",    "theatre",  "museum",   "painting", "bus",      "station", "hotel",
    "room",    "dinner",   "pasta",    "pizza",    "salad",    "gym",      "yoga",    "library",
    "poem",    "chess",    "bridge",   "fountain", "statue",   "church",   "bell",    "tea",
    "cookies", "sandwich", "bike",     "car",      "rain",     "umbrella", "hat",     "shoes",
    "dress",   "gift",     "birthday", "wedding",  "election", "mayor",    "vote",    "festival"};
const char* const kNames[] = {"Alice",   "Bob",   "Carol",  "Dan",   "Eve",
                              "Frank",   "Grace", "Heidi",  "Ivan",  "Judy",
                              "Mallory", "Niaj",  "Olivia", "Peggy", "Rupert"};
const char* const kVerbs[] = {"talked about", "saw",         "bought",    "asked about",
                              "remembered",   "heard about", "looked at", "planned"};

std::vector<float> Normalised(std::vector<float> v) {
  double norm = 0;
  for (float x : v) norm += static_cast<double>(x) * x;
  const float inv = norm > 0 ? static_cast<float>(1.0 / std::sqrt(norm)) : 0.0f;
  for (float& x : v) x *= inv;
  return v;
}

}  // namespace

SyntheticTown::SyntheticTown(const TownConfig& config)
    : config_(config), rng_(config.seed), start_s_(kDay1Seconds), now_s_(kDay1Seconds) {
  std::uniform_real_distribution<double> coordinate(0.0, config.size_m);
  std::uniform_int_distribution<size_t> word(0, std::size(kVocabulary) - 1);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  for (const char* w : kVocabulary) common_words_.push_back(w);
  for (int p = 0; p < config.places; ++p) {
    Place place;
    place.name = absl::StrCat("Place ", p);
    place.x = coordinate(rng_);
    place.y = coordinate(rng_);
    for (int w = 0; w < kTopicWords; ++w) place.topic.push_back(kVocabulary[word(rng_)]);
    if (config.external_vectors) {
      place.text_centroid.resize(config.text_dim);
      place.image_centroid.resize(config.image_dim);
      for (float& v : place.text_centroid) v = gauss(rng_);
      for (float& v : place.image_centroid) v = gauss(rng_);
      place.text_centroid = Normalised(place.text_centroid);
      place.image_centroid = Normalised(place.image_centroid);
    }
    places_.push_back(std::move(place));
  }
}

std::vector<float> SyntheticTown::Around(const std::vector<float>& centroid, double noise) {
  std::normal_distribution<float> gauss(0.0f,
                                        static_cast<float>(noise / std::sqrt(centroid.size())));
  std::vector<float> v(centroid);
  for (float& x : v) x += gauss(rng_);
  return Normalised(std::move(v));
}

std::string SyntheticTown::Sentence(const Place& place) {
  std::uniform_int_distribution<size_t> topic(0, place.topic.size() - 1);
  std::uniform_int_distribution<size_t> name(0, std::size(kNames) - 1);
  std::uniform_int_distribution<size_t> verb(0, std::size(kVerbs) - 1);
  std::uniform_int_distribution<size_t> common(0, common_words_.size() - 1);
  return absl::StrCat(kNames[name(rng_)], " ", kVerbs[verb(rng_)], " the ",
                      place.topic[topic(rng_)], " and the ", place.topic[topic(rng_)], " near ",
                      common_words_[common(rng_)], " at ", place.name);
}

std::vector<ella::memory::v1::Event> SyntheticTown::NextEvents(size_t count) {
  std::uniform_int_distribution<int> gap(config_.min_gap_s, config_.max_gap_s);
  std::uniform_int_distribution<size_t> place_index(0, places_.size() - 1);
  std::normal_distribution<double> spread(0.0, config_.place_spread_m);
  std::bernoulli_distribution missing_image(config_.missing_image_share);
  std::vector<ella::memory::v1::Event> events;
  events.reserve(count);
  // An agent stays at a place for a while: keep the place for a run of events.
  size_t current = place_index(rng_);
  for (size_t i = 0; i < count; ++i) {
    now_s_ += gap(rng_);
    const int64_t day_seconds = int64_t{config_.day_hours} * 3600;
    if ((now_s_ - start_s_) % 86400 >= day_seconds) now_s_ += 86400 - day_seconds;  // overnight
    if (i % 50 == 0) current = place_index(rng_);
    const Place& place = places_[current];
    ella::memory::v1::Event& e = events.emplace_back();
    e.mutable_created_at()->set_seconds(now_s_);
    e.mutable_location()->set_x(place.x + spread(rng_));
    e.mutable_location()->set_y(place.y + spread(rng_));
    e.set_place(place.name);
    e.set_kind(i % 10 == 0 ? "conversation" : "observation");
    e.set_description(Sentence(place));
    if (config_.external_vectors) {
      const std::vector<float> text = Around(place.text_centroid, 0.8);
      e.mutable_text_embedding()->Add(text.begin(), text.end());
      if (!missing_image(rng_)) {
        const std::vector<float> image = Around(place.image_centroid, 0.8);
        e.mutable_image_embedding()->Add(image.begin(), image.end());
      }
    }
  }
  return events;
}

ella::memory::v1::RetrieveRequest SyntheticTown::MakeQuery(const std::string& agent_id,
                                                           uint32_t top_k) {
  std::uniform_int_distribution<size_t> place_index(0, places_.size() - 1);
  std::normal_distribution<double> spread(0.0, config_.place_spread_m * 5);
  const Place& place = places_[place_index(rng_)];
  ella::memory::v1::RetrieveRequest q;
  q.set_agent_id(agent_id);
  q.mutable_time()->set_seconds(now_s_);
  q.mutable_location()->set_x(place.x + spread(rng_));
  q.mutable_location()->set_y(place.y + spread(rng_));
  q.set_top_k(top_k);
  q.set_read_only(true);  // every method sees the same store
  if (config_.external_vectors) {
    const std::vector<float> text = Around(place.text_centroid, 1.0);
    const std::vector<float> image = Around(place.image_centroid, 1.0);
    q.mutable_text_embedding()->Add(text.begin(), text.end());
    q.mutable_image_embedding()->Add(image.begin(), image.end());
  } else {
    q.set_text(absl::StrCat("what happened with the ", place.topic[0], " and ", place.topic[1]));
  }
  return q;
}

}  // namespace ella::tools::bench
