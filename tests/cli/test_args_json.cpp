// The CLI plumbing every command relies on: strict option parsing and exact JSON numbers.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "dosekit/cli/args.hpp"
#include "dosekit/cli/json.hpp"
#include "support/run_process.hpp"

using dosekit::cli::Args;
using dosekit::cli::Json;
using dosekit::cli::UsageError;

TEST(Json, NumbersRoundTripWith17SignificantDigits) {
  const double x = 0.1 + 0.2;  // 0.30000000000000004
  EXPECT_EQ(Json::number(x), "0.30000000000000004");
  EXPECT_EQ(std::strtod(Json::number(x).c_str(), nullptr), x);
  EXPECT_EQ(Json::number(1.0 / 0.0), "null");
}

TEST(Json, ObjectsKeepInsertionOrderAndEscapeStrings) {
  Json j = Json::object();
  j.set("b", 1).set("a", "x\"y\n").set("c", Json::array().push(true).push(nullptr));
  EXPECT_EQ(j.dump(), R"({"b":1,"a":"x\"y\n","c":[true,null]})");
  auto parsed = nlohmann::json::parse(j.dump());
  EXPECT_EQ(parsed["a"], "x\"y\n");
}

TEST(Args, ParsesValuesFlagsAndRejectsUnknownOptions) {
  Args a({"--g", "3.71", "--json", "--mu=0.6"}, {"json"});
  EXPECT_DOUBLE_EQ(a.req_double("g"), 3.71);
  EXPECT_DOUBLE_EQ(a.req_double("mu"), 0.6);
  EXPECT_TRUE(a.flag("json"));
  EXPECT_NO_THROW(a.finish());

  Args b({"--g", "1", "--bogus", "2"}, {"json"});
  (void)b.req_double("g");
  try {
    b.finish();
    FAIL() << "unknown option accepted";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "unknown option --bogus");
  }
}

TEST(Args, NamesTheOptionOnBadNumbers) {
  Args a({"--g", "abc"}, {});
  try {
    (void)a.req_double("g");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--g: expected a number, got 'abc'");
  }
  Args n({"--g", "nan"}, {});
  EXPECT_THROW((void)n.req_double("g"), UsageError);
  Args z({"--g", "0"}, {});
  EXPECT_THROW((void)z.req_positive("g"), UsageError);
  Args m({}, {});
  EXPECT_THROW((void)m.req_double("g"), UsageError);
  EXPECT_THROW(Args({"--g"}, {}), UsageError);  // value missing at the end
}

TEST(Cli, UnknownCommandExitsWith2AndSaysSo) {
  auto r = dosekit::test::run_dosekit("frobnicate --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
}

TEST(Help, EveryCommandHasASynopsis) {
  const auto top = dosekit::test::run_dosekit("--help");
  ASSERT_EQ(top.exit_code, 0);
  int seen = 0;
  for (const char* cmd : {"kirya", "dla", "beverloo", "dose", "demo", "figures", "estimate",
                          "packet", "packet decode", "packet encode", "table-header", "dem run",
                          "dem sweep", "hil replay"}) {
    EXPECT_NE(top.out.find(cmd), std::string::npos) << cmd;
    const auto p = dosekit::test::run_dosekit(std::string(cmd) + " --help");
    EXPECT_EQ(p.exit_code, 0) << cmd << ": " << p.err;
    const std::string first = std::string(cmd) == "packet" ? "dosekit packet decode" : std::string("dosekit ") + cmd + " ";
    EXPECT_NE(p.out.find(first), std::string::npos) << p.out;
    EXPECT_NE(p.out.find("docs/"), std::string::npos) << p.out;
    ++seen;
  }
  // No registered command without a synopsis.
  std::size_t listed = 0;
  for (std::size_t at = top.out.find("\n  "); at != std::string::npos; at = top.out.find("\n  ", at + 1)) {
    ++listed;
  }
  EXPECT_EQ(listed, static_cast<std::size_t>(seen)) << top.out;
}
