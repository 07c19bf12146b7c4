#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "ella/memory/v1/episodic_memory.pb.h"

namespace ella::tools::bench {

/// A synthetic but realistic agent memory (the paper's setting): a 600 m x 600 m town whose
/// events cluster at places, 9-hour days with an event every few seconds, and descriptions drawn
/// from per-place topic words so that relevance is meaningful.
struct TownConfig {
  uint32_t seed = 1;                 ///< everything below is a function of the seed
  double size_m = 600.0;             ///< town side (paper: 600 m)
  int places = 40;                   ///< places where events cluster
  double place_spread_m = 4.0;       ///< std-dev of event positions around their place
  int day_hours = 9;                 ///< simulated hours per day (paper: 9 h = 34 200 steps)
  int min_gap_s = 1;                 ///< seconds between consecutive events, uniform in
  int max_gap_s = 6;                 ///< [min_gap_s, max_gap_s]
  bool external_vectors = false;     ///< --paper-dims: vectors made here instead of by the server
  uint32_t text_dim = 1536;          ///< with external_vectors (text-embedding-3-small)
  uint32_t image_dim = 512;          ///< with external_vectors (CLIP ViT-B-32)
  double missing_image_share = 0.3;  ///< with external_vectors: events without an image vector
};

/// Generates events one after another, as an agent would experience them.
class SyntheticTown {
 public:
  explicit SyntheticTown(const TownConfig& config);

  /// The next `count` events in time order.
  std::vector<ella::memory::v1::Event> NextEvents(size_t count);

  /// A query an agent would make now: at a random place, about that place's topic.
  ella::memory::v1::RetrieveRequest MakeQuery(const std::string& agent_id, uint32_t top_k);

  int64_t now_seconds() const { return now_s_; }

 private:
  struct Place {
    std::string name;
    double x, y;
    std::vector<std::string> topic;                    ///< words events here are about
    std::vector<float> text_centroid, image_centroid;  ///< with external vectors
  };
  std::vector<float> Around(const std::vector<float>& centroid, double noise);
  std::string Sentence(const Place& place);

  TownConfig config_;
  std::mt19937_64 rng_;
  std::vector<Place> places_;
  std::vector<std::string> common_words_;
  int64_t start_s_;
  int64_t now_s_;
};

}  // namespace ella::tools::bench
