// The migration machinery on hand-made schemas (the mission store has one
// version so far): steps run once each, in order, each in its own
// transaction; newer and foreign databases are refused.
#include "gcs_server/storage/schema.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "gcs_server/storage/mission_store.h"
#include "gcs_server/storage/store_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::gcs::internal {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using gcs::testing::ScopedTempDir;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr int32_t kTestApplication = 0x54657374;  // "Test".
constexpr Migration kStepsV1[] = {{1, "CREATE TABLE a (x INTEGER)"}};
constexpr Migration kStepsV2[] = {
    {1, "CREATE TABLE a (x INTEGER)"},
    {2, "ALTER TABLE a ADD COLUMN y TEXT NOT NULL DEFAULT 'two'; INSERT INTO a (x) VALUES (2)"},
};
// Step 2 fails half-way: table b is created, then the INSERT fails.
constexpr Migration kStepsV2Broken[] = {
    {1, "CREATE TABLE a (x INTEGER)"},
    {2, "CREATE TABLE b (z INTEGER); INSERT INTO nowhere VALUES (1)"},
};
constexpr Schema kSchemaV1{kTestApplication, kStepsV1};
constexpr Schema kSchemaV2{kTestApplication, kStepsV2};
constexpr Schema kSchemaV2Broken{kTestApplication, kStepsV2Broken};

class MigrateTest : public ::testing::Test {
 protected:
  std::unique_ptr<Db> OpenDb() {
    auto db = Db::Open(path_, /*read_only=*/false);
    EXPECT_THAT(db, IsOk());
    return db.ok() ? std::move(db).value() : nullptr;
  }
  int64_t Query(Db& db, const char* sql) {
    auto v = db.QueryInt(sql, "test query");
    EXPECT_THAT(v, IsOk());
    return v.ok() ? *v : -1;
  }

  ScopedTempDir dir_;
  const std::string path_ = dir_.File("test.db");
};

TEST_F(MigrateTest, FreshDatabaseGetsEveryStepAndTheApplicationId) {
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, kSchemaV2), IsOk());
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), 2);
  EXPECT_EQ(Query(*db, "PRAGMA application_id"), kTestApplication);
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM a WHERE y = 'two'"), 1);
}

TEST_F(MigrateTest, OlderDatabaseGetsOnlyTheMissingSteps) {
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, kSchemaV1), IsOk());
  ASSERT_THAT(db->Exec("INSERT INTO a (x) VALUES (1)", "test insert"), IsOk());
  ASSERT_THAT(Migrate(*db, kSchemaV2), IsOk());
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), 2);
  // The row of version 1 got the new column's default; step 2 ran once.
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM a"), 2);
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM a WHERE x = 1 AND y = 'two'"), 1);
  ASSERT_THAT(Migrate(*db, kSchemaV2), IsOk());  // Up to date: nothing to do.
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM a"), 2);
}

TEST_F(MigrateTest, FailingStepLeavesTheDatabaseAtThePreviousVersion) {
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, kSchemaV1), IsOk());
  EXPECT_THAT(Migrate(*db, kSchemaV2Broken),
              StatusIs(StatusCode::kInternal,
                       AllOf(HasSubstr(path_), HasSubstr("version 2"), HasSubstr("nowhere"))));
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), 1);
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM sqlite_schema WHERE name = 'b'"), 0);
}

TEST_F(MigrateTest, NewerDatabaseIsRefusedNamingFileAndVersions) {
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, kSchemaV2), IsOk());
  EXPECT_THAT(Migrate(*db, kSchemaV1),
              StatusIs(StatusCode::kFailedPrecondition,
                       AllOf(HasSubstr(path_), HasSubstr("version 2"), HasSubstr("build's 1"))));
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), 2);
}

TEST_F(MigrateTest, DatabaseOfAnotherApplicationIsRefused) {
  auto db = OpenDb();
  ASSERT_THAT(db->Exec("PRAGMA application_id = 1", "test"), IsOk());
  EXPECT_THAT(Migrate(*db, kSchemaV1),
              StatusIs(StatusCode::kFailedPrecondition,
                       AllOf(HasSubstr(path_), HasSubstr("another application"))));
  EXPECT_EQ(Query(*db, "SELECT count(*) FROM sqlite_schema"), 0);
}

TEST_F(MigrateTest, EmptyFileIsANewDatabase) {
  std::ofstream(path_).close();
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, kSchemaV1), IsOk());
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), 1);
}

TEST_F(MigrateTest, MissionStoreSchemaAppliesToAFreshDatabase) {
  auto db = OpenDb();
  ASSERT_THAT(Migrate(*db, MissionStoreSchema()), IsOk());
  EXPECT_EQ(Query(*db, "PRAGMA user_version"), CurrentSchemaVersion());
  EXPECT_EQ(Query(*db, "PRAGMA application_id"), MissionStoreSchema().application_id);
}

}  // namespace
}  // namespace cartomatic::gcs::internal
