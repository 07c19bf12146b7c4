#include "args.h"

#include <gtest/gtest.h>

namespace ella::cli {
namespace {

const OptionSpec kSpec{{"server", "work-dir", "k", "steps"}, {"json", "help"}};

TEST(ArgsTest, OptionsAnywhereInEitherFormWithRepeatsAndPositionals) {
  absl::StatusOr<Args> args = Args::Parse(
      {"events", "--server=a:1", "add", "--k", "3", "-3.5", "--json", "--k", "5"}, kSpec);
  ASSERT_TRUE(args.ok()) << args.status();
  EXPECT_EQ(args->positional(), (std::vector<std::string>{"events", "add", "-3.5"}));
  EXPECT_EQ(args->Get("server"), "a:1");
  EXPECT_EQ(args->Get("k"), "5");  // the last one
  EXPECT_EQ(args->GetAll("k"), (std::vector<std::string>{"3", "5"}));
  EXPECT_TRUE(args->Has("json"));
  EXPECT_FALSE(args->Has("steps"));
  EXPECT_EQ(args->GetOr("steps", "60"), "60");
}

TEST(ArgsTest, UnderscoresAreDashesAndShortFormsWork) {
  absl::StatusOr<Args> args = Args::Parse({"--work_dir", "/tmp/x", "-k", "2", "-h"}, kSpec);
  ASSERT_TRUE(args.ok()) << args.status();
  EXPECT_EQ(args->Get("work-dir"), "/tmp/x");
  EXPECT_EQ(args->Get("k"), "2");
  EXPECT_TRUE(args->Has("help"));
}

TEST(ArgsTest, DoubleDashEndsOptions) {
  absl::StatusOr<Args> args = Args::Parse({"--", "--json", "-k"}, kSpec);
  ASSERT_TRUE(args.ok()) << args.status();
  EXPECT_EQ(args->positional(), (std::vector<std::string>{"--json", "-k"}));
  EXPECT_FALSE(args->Has("json"));
}

TEST(ArgsTest, ErrorsNameTheOptionAndSuggestTheNearest) {
  const absl::Status unknown = Args::Parse({"--stpes", "3"}, kSpec).status();
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find("unknown option --stpes; did you mean --steps?"),
            absl::string_view::npos)
      << unknown;
  const absl::Status missing = Args::Parse({"--server"}, kSpec).status();
  EXPECT_NE(missing.message().find("--server needs a value"), absl::string_view::npos) << missing;
  const absl::Status valued_switch = Args::Parse({"--json=yes"}, kSpec).status();
  EXPECT_NE(valued_switch.message().find("--json takes no value"), absl::string_view::npos)
      << valued_switch;
}

TEST(ArgsTest, NumbersAreCheckedAndNamed) {
  absl::StatusOr<Args> args = Args::Parse({"--steps", "12.5", "--k", "nan"}, kSpec);
  ASSERT_TRUE(args.ok()) << args.status();
  EXPECT_EQ(*args->GetNumber("steps", 1), 12.5);
  EXPECT_EQ(*args->GetNumber("server", 7), 7);  // absent: the fallback
  const absl::Status bad = args->GetNumber("k", 1).status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("--k: expected a number, got \"nan\""), absl::string_view::npos)
      << bad;
}

}  // namespace
}  // namespace ella::cli
