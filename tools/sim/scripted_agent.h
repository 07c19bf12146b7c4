// Agents that follow a fixed script, for tests, benchmarks and demonstrations: walk to a place
// (A* on the walk grid), enter, exit, wait until a time, say something, buy, put down. They act
// only through World actions, like any client.
#pragma once

#include <string>
#include <vector>

#include "rng.h"
#include "walk_grid.h"
#include "world.h"

namespace ella::sim {

struct ScriptStep {
  enum Kind { kGoTo, kEnter, kExit, kWaitUntil, kSay, kPick, kPut };
  Kind kind = kWaitUntil;
  std::string text;  ///< place (go to, enter), message (say), item (pick)
  int64_t step = 0;  ///< wait until this world step
  int hand = 0;
  double range_m = 0;  ///< say: 0 is the world's default
};

class ScriptedAgent {
 public:
  ScriptedAgent(int agent, std::vector<ScriptStep> script, const WalkGrid* grid);

  // The next action given the world now (after the previous step).
  Action Next(const World& world);
  bool Done() const { return next_ >= script_.size(); }

 private:
  Action Walk(const World& world, Vec2 goal);

  int agent_;
  std::vector<ScriptStep> script_;
  const WalkGrid* grid_;
  size_t next_ = 0;
  std::vector<Vec2> path_;
  size_t waypoint_ = 0;
  bool acted_ = false;  ///< the current script step has issued its one action
};

// Walks straight, turning away from whatever it bumps into: the cheapest possible client.
class Wanderer {
 public:
  explicit Wanderer(uint64_t seed) : rng_(seed) {}
  Action Next(ActionStatus last);

 private:
  Rng rng_;
};

}  // namespace ella::sim
