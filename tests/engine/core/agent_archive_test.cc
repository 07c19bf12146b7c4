// Agent archives: an agent's whole memory out of one engine and into another.
#include "ella/engine/agent_archive.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include "core/key_codec.h"
#include "core/rocks_storage.h"
#include "ella/engine/engine.h"
#include "engine_fixture.h"
#include "spatial_helpers.h"
#include "test_images.h"

namespace ella::engine {
namespace {

using testing::kDay1;
using testing::kHour;

/// Writes the whole archive of `agent` in chunks of `chunk_bytes`.
std::string ExportAll(Engine& engine, const std::string& agent, size_t chunk_bytes = 4096) {
  absl::StatusOr<std::unique_ptr<AgentExport>> out = engine.ExportAgent(agent);
  EXPECT_TRUE(out.ok()) << out.status();
  if (!out.ok()) return "";
  std::string archive, chunk;
  while (true) {
    absl::StatusOr<bool> more = (*out)->Next(chunk, chunk_bytes);
    EXPECT_TRUE(more.ok()) << more.status();
    if (!more.ok() || !*more) break;
    archive += chunk;
  }
  EXPECT_EQ((*out)->bytes(), archive.size());
  return archive;
}

/// Feeds the archive in pieces of `piece` bytes, then finishes.
absl::StatusOr<AgentInfo> ImportAll(Engine& engine, const std::string& archive, bool replace,
                                    size_t piece = 1000) {
  ImportOptions options;
  options.replace = replace;
  options.batch_bytes = 4096;  // many commits: a failure must undo them
  std::unique_ptr<AgentImport> in = engine.ImportAgent(options);
  for (size_t at = 0; at < archive.size(); at += piece) {
    RETURN_IF_ERROR(in->Append(absl::string_view(archive).substr(at, piece)));
  }
  return in->Finish();
}

/// Records in the per-agent families of a closed database, read with the engine's own storage.
size_t RecordsOfAgents(const std::string& data_dir) {
  RocksStorage::Config config;
  config.path = data_dir;
  absl::StatusOr<std::unique_ptr<RocksStorage>> storage = RocksStorage::Open(config);
  EXPECT_TRUE(storage.ok()) << storage.status();
  if (!storage.ok()) return 0;
  size_t records = 0;
  for (Family family : kAgentFamilies) {
    std::unique_ptr<rocksdb::Iterator> it = (*storage)->NewIterator(family, rocksdb::ReadOptions());
    for (it->SeekToFirst(); it->Valid(); it->Next()) ++records;
  }
  return records;
}

class AgentArchiveTest : public testing::EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ann");
    std::vector<Event> events;
    for (int i = 0; i < 300; ++i) {
      Event e = MakeEvent(kDay1 + i * kHour / 10, i % 17, i % 5, "Ann saw bread at the bakery",
                          i % 2 ? "Bakery" : "Park");
      if (i % 50 == 0) e.image = testing::MakeSceneImage(48, 32, 40, 200, 40, 10, 8);
      events.push_back(std::move(e));
    }
    ASSERT_TRUE(engine_->episodic().AddEvents("ann", events).ok());
    KnowledgeItem item;
    item.subject = "Bob";
    item.predicate = "works_at";
    item.object = "Sunrise Bakery";
    item.text = "Bob works at Sunrise Bakery.";
    item.valid_from = kDay1;
    ASSERT_TRUE(engine_->semantic().AddKnowledge("ann", {item}, true).ok());
    testing::SyntheticWorld world;
    world.boxes.push_back({{6, -3, 0}, {9, 3, 3}, {200, 40, 40}, 1});
    testing::ObserveWorld(*engine_, "ann", world, {{{0, 0, 1.5}, {8, 0, 0.5}}});
  }

  /// A second engine in its own directory.
  std::unique_ptr<Engine> OpenOther(const std::string& name) {
    Engine::Config config;
    config.data_dir = dir_.Sub(name);
    absl::StatusOr<std::unique_ptr<Engine>> opened = Engine::Open(config);
    EXPECT_TRUE(opened.ok()) << opened.status();
    return opened.ok() ? *std::move(opened) : nullptr;
  }

  static RetrievalQuery Query() {
    RetrievalQuery q;
    q.time = kDay1 + 40 * kHour;
    q.location = Vec3{3, 2, 0};
    q.text = "bread at the bakery";
    q.read_only = true;
    return q;
  }

  /// What a user sees of the agent: its counts, a retrieval, a knowledge query, its places.
  static std::string Fingerprint(Engine& engine, const std::string& agent) {
    std::string f;
    const absl::StatusOr<AgentInfo> info = engine.agents().Get(agent);
    const absl::StatusOr<RetrievalResult> retrieved = engine.episodic().Retrieve(agent, Query());
    KnowledgeQuery k;
    k.text = "where does Bob work";
    const absl::StatusOr<KnowledgeResult> knowledge = engine.semantic().Query(agent, k);
    const absl::StatusOr<std::vector<PlaceInfo>> places = engine.spatial().Places(agent);
    if (!info.ok() || !retrieved.ok() || !knowledge.ok() || !places.ok()) {
      ADD_FAILURE() << "agent " << agent << " cannot be read";
      return "";
    }
    absl::StrAppend(&f, info->event_count, "|", info->episodic_bytes, "|", info->semantic_bytes,
                    "|", info->spatial_bytes, "|", info->embedding.text_model, "\n");
    for (const ScoredEvent& e : retrieved->results) {
      absl::StrAppend(&f, e.event.event_id, ":", e.score, ":", e.event.image.size(), " ");
    }
    for (const ScoredKnowledge& s : knowledge->results) {
      absl::StrAppend(&f, "\n", s.item.text, ":", s.similarity);
    }
    for (const PlaceInfo& p : *places) {
      absl::StrAppend(&f, "\n", p.place, ":", p.voxels, ":", p.occupancy.obstacle_cells);
    }
    return f;
  }
};

TEST_F(AgentArchiveTest, RoundTripIntoAnotherServerKeepsEverything) {
  const std::string archive = ExportAll(*engine_, "ann");
  std::unique_ptr<Engine> other = OpenOther("other");
  // The other server already has agents, so the imported one gets another internal id.
  for (const char* id : {"x", "y"}) {
    AgentSpec spec;
    spec.agent_id = id;
    ASSERT_TRUE(other->agents().Create(spec, 0).ok());
  }
  absl::StatusOr<AgentInfo> imported = ImportAll(*other, archive, false);
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->agent_id, "ann");
  EXPECT_EQ(imported->event_count, 300u);
  EXPECT_EQ(Fingerprint(*other, "ann"), Fingerprint(*engine_, "ann"));
  // Writes continue with the next ids, and everything survives a restart.
  const uint64_t next = (*other->episodic().AddEvents("ann", {MakeEvent(kDay1, 1, 1, "later")}))[0];
  EXPECT_EQ(next, 301u);
  const std::string after = Fingerprint(*other, "ann");
  other.reset();
  other = OpenOther("other");
  EXPECT_EQ(Fingerprint(*other, "ann"), after);
  // The re-exported archive holds the same records (one event more).
  EXPECT_GT(ExportAll(*other, "ann").size(), archive.size());
}

TEST_F(AgentArchiveTest, ExistingAgentIsAlreadyExistsUnlessReplaced) {
  const std::string archive = ExportAll(*engine_, "ann");
  ASSERT_TRUE(engine_->episodic().AddEvents("ann", {MakeEvent(kDay1, 1, 1, "after export")}).ok());
  const std::string newer = Fingerprint(*engine_, "ann");
  absl::StatusOr<AgentInfo> refused = ImportAll(*engine_, archive, false);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_NE(refused.status().message().find("--replace"), std::string::npos);
  EXPECT_EQ(Fingerprint(*engine_, "ann"), newer);

  absl::StatusOr<AgentInfo> replaced = ImportAll(*engine_, archive, true);
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  EXPECT_EQ(replaced->event_count, 300u);
  std::unique_ptr<Engine> fresh = OpenOther("fresh");
  ASSERT_TRUE(ImportAll(*fresh, archive, false).ok());
  EXPECT_EQ(Fingerprint(*engine_, "ann"), Fingerprint(*fresh, "ann"));
  // The replaced agent's records are gone: a restart finds one agent with the archive's data.
  Reopen();
  EXPECT_EQ(engine_->agents().List().size(), 1u);
  EXPECT_EQ(Fingerprint(*engine_, "ann"), Fingerprint(*fresh, "ann"));
}

TEST_F(AgentArchiveTest, DamagedOrTruncatedArchivesLeaveNothing) {
  const std::string archive = ExportAll(*engine_, "ann");
  std::unique_ptr<Engine> other = OpenOther("other");
  const auto expect_refused = [&](const std::string& bytes, absl::StatusCode code,
                                  const std::string& words) {
    absl::StatusOr<AgentInfo> r = ImportAll(*other, bytes, false, 777);
    EXPECT_EQ(r.status().code(), code) << r.status();
    EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status();
    EXPECT_TRUE(other->agents().List().empty());
  };
  expect_refused("not an archive at all", absl::StatusCode::kInvalidArgument, "ELLAAGT1");
  expect_refused(archive.substr(0, archive.size() / 2), absl::StatusCode::kInvalidArgument,
                 "truncated");
  std::string flipped = archive;
  flipped[archive.size() / 2] ^= 0x01;
  // A flipped byte fails the checksum, or makes a record malformed before it.
  absl::StatusOr<AgentInfo> r = ImportAll(*other, flipped, false);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  EXPECT_TRUE(other->agents().List().empty());
  std::string schema = archive;
  schema[12] = 9;  // the storage schema version
  expect_refused(schema, absl::StatusCode::kFailedPrecondition, "schema version 9");
  expect_refused(archive + "x", absl::StatusCode::kInvalidArgument, "after the end");

  // Nothing of the failed imports is left in RocksDB, and a good import still works.
  other.reset();
  EXPECT_EQ(RecordsOfAgents(dir_.Sub("other")), 0u);
  other = OpenOther("other");
  ASSERT_TRUE(ImportAll(*other, archive, false).ok());
  EXPECT_EQ(Fingerprint(*other, "ann"), Fingerprint(*engine_, "ann"));
}

TEST_F(AgentArchiveTest, RecordsOfAnImportCutShortByACrashGoAtTheNextStart) {
  engine_.reset();
  const size_t records = RecordsOfAgents(dir_.Sub("db"));
  {
    // What a server killed mid-import leaves: its marker and records under the reserved id.
    RocksStorage::Config config;
    config.path = dir_.Sub("db");
    std::unique_ptr<RocksStorage> storage = *RocksStorage::Open(config);
    rocksdb::WriteBatch batch;
    batch.Put(storage->handle(Family::kMeta), keys::ImportMarker(77), "");
    batch.Put(storage->handle(Family::kEvents), keys::EventKey(77, 1), "half an import");
    batch.Put(storage->handle(Family::kSpatial), keys::AgentPrefix(77) + "x", "more");
    ASSERT_TRUE(storage->Write(batch).ok());
  }
  ASSERT_EQ(RecordsOfAgents(dir_.Sub("db")), records + 2);
  Open();
  EXPECT_EQ(engine_->agents().List().size(), 1u);
  engine_.reset();
  EXPECT_EQ(RecordsOfAgents(dir_.Sub("db")), records);
  RocksStorage::Config config;
  config.path = dir_.Sub("db");
  std::unique_ptr<RocksStorage> storage = *RocksStorage::Open(config);
  EXPECT_FALSE(storage->Get(Family::kMeta, keys::ImportMarker(77))->has_value());
}

TEST_F(AgentArchiveTest, RecordsTheServerCannotReadAreInvalidEvenWithAGoodChecksum) {
  const std::string archive = ExportAll(*engine_, "ann");
  const auto le32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v |= uint32_t{static_cast<uint8_t>(archive[at + i])} << (8 * i);
    return v;
  };
  const auto append = [](std::string& out, uint64_t v, size_t bytes) {
    for (size_t i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  };
  // The header and the agent record as exported, then one event record that is not a record.
  std::string crafted = archive.substr(0, 16 + 9 + le32(17) + le32(21));
  const std::string key = keys::EventKey(0, 1).substr(keys::kAgentPrefixBytes);
  crafted.push_back(static_cast<char>(Family::kEvents));
  append(crafted, key.size(), 4);
  append(crafted, 5, 4);
  crafted += key + "\xff\xff\xff\xff\xff";
  const uint32_t crc = static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(crafted.data()), static_cast<uInt>(crafted.size())));
  crafted.push_back(static_cast<char>(0xFF));
  append(crafted, 2, 8);
  append(crafted, crc, 4);
  std::unique_ptr<Engine> other = OpenOther("other");
  absl::StatusOr<AgentInfo> r = ImportAll(*other, crafted, false);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  EXPECT_NE(r.status().message().find("archive: "), std::string::npos) << r.status();
  EXPECT_TRUE(other->agents().List().empty());
}

TEST_F(AgentArchiveTest, ExportOfAMissingAgentIsNotFound) {
  EXPECT_EQ(engine_->ExportAgent("nobody").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(engine_->ExportAgent("").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(AgentArchiveTest, ExportIsOneSnapshot) {
  absl::StatusOr<std::unique_ptr<AgentExport>> out = engine_->ExportAgent("ann");
  ASSERT_TRUE(out.ok());
  std::string archive, chunk;
  ASSERT_TRUE(*(*out)->Next(chunk, 100));
  archive += chunk;
  // Written after the export began: not in the archive.
  ASSERT_TRUE(engine_->episodic().AddEvents("ann", {MakeEvent(kDay1, 1, 1, "too late")}).ok());
  while (*(*out)->Next(chunk, 100)) archive += chunk;
  std::unique_ptr<Engine> other = OpenOther("other");
  absl::StatusOr<AgentInfo> imported = ImportAll(*other, archive, false);
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->event_count, 300u);
}

}  // namespace
}  // namespace ella::engine
