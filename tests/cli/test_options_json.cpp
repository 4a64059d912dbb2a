// The CLI plumbing every command relies on: strict option values declared on CLI11 options,
// the one-line messages of bad input, and JSON output whose numbers read back exactly.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>

#include "dosekit/cli/json.hpp"
#include "dosekit/cli/options.hpp"
#include "support/run_process.hpp"

using dosekit::cli::Json;
using dosekit::cli::UsageError;
namespace cli = dosekit::cli;

namespace {

/// Parses `args` (after the program name) into `app`; returns "" or the one-line message.
std::string parse(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI::App::parse(vector&) takes them reversed
  try {
    app.parse(args);
    return "";
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_message(app, e);
  }
}

}  // namespace

TEST(Json, NumbersRoundTripAndNonFiniteIsNull) {
  const double x = 0.1 + 0.2;  // 0.30000000000000004
  Json j = Json::object();
  j["x"] = x;
  j["inf"] = 1.0 / 0.0;
  j["n"] = std::int64_t{3};
  EXPECT_EQ(cli::dump_json(j), R"({"x":0.30000000000000004,"inf":null,"n":3})");
  EXPECT_EQ(nlohmann::json::parse(cli::dump_json(j))["x"].get<double>(), x);
  for (double v : {3.71, 1e-300, 2900.0, 0.1, 1.0 / 3.0, 6.02214076e23}) {
    Json k = v;
    EXPECT_EQ(std::strtod(cli::dump_json(k).c_str(), nullptr), v) << cli::dump_json(k);
  }
  EXPECT_EQ(cli::dump_json(cli::opt_json(std::optional<double>())), "null");
}

TEST(Json, ObjectsKeepInsertionOrderAndEscapeStrings) {
  Json j = Json::object();
  j["b"] = 1;
  j["a"] = "x\"y\n";
  j["c"] = Json::array({true, nullptr});
  j["b"] = 2;  // replacing keeps the place
  EXPECT_EQ(cli::dump_json(j), R"({"b":2,"a":"x\"y\n","c":[true,null]})");
  EXPECT_EQ(nlohmann::json::parse(cli::dump_json(j))["a"], "x\"y\n");
  Json bad = std::string("\xff");  // not UTF-8: replaced, not thrown
  EXPECT_NO_THROW((void)cli::dump_json(bad));
}

TEST(Options, StrictNumbersNameTheOption) {
  EXPECT_EQ(cli::parse_double("3.71", "--g"), 3.71);
  EXPECT_EQ(cli::parse_double("0.30000000000000004", "--g"), 0.1 + 0.2);
  for (const char* bad : {"abc", "", "3.7x", "nan", "inf", "1e999", "1 "}) {
    EXPECT_THROW((void)cli::parse_double(bad, "--g"), UsageError) << bad;
  }
  try {
    (void)cli::parse_double("abc", "--g");
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "--g: expected a number, got 'abc'");
  }
  EXPECT_EQ(cli::parse_int("010", "--n"), 10);  // base 10, never octal
  EXPECT_THROW((void)cli::parse_int("0x10", "--n"), UsageError);
  EXPECT_THROW((void)cli::parse_int("1.5", "--n"), UsageError);
  EXPECT_EQ(cli::parse_double_list("1.62,3.71", "--g"), (std::vector<double>{1.62, 3.71}));
  EXPECT_THROW((void)cli::parse_double_list("1.62,,3", "--g"), UsageError);
  EXPECT_EQ(cli::format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(cli::format_number(-1.0), "-1");
}

TEST(Options, DeclaredChecksGiveOneLineNamingTheOption) {
  auto app = [](double& g, std::optional<double>& p, std::int64_t& n, std::string& shape) {
    auto a = std::make_unique<CLI::App>("t", "t");
    cli::add_double(*a, "--g", g, "gravity (m/s^2)")->required()->check(cli::check::positive());
    cli::add_double(*a, "--p", p, "probability (-)")->check(cli::check::in_range(0.0, 1.0));
    cli::add_int(*a, "--n", n, "count")->check(cli::check::at_least(100));
    a->add_option("--shape", shape)->check(CLI::IsMember({"circle", "square"}));
    return a;
  };
  double g = 0.0;
  std::optional<double> p;
  std::int64_t n = 600;
  std::string shape;
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "3.71", "--n", "0150", "--p=0.5"}), "");
  EXPECT_EQ(g, 3.71);
  EXPECT_EQ(n, 150);  // base 10: "0150" is not octal
  EXPECT_EQ(p, 0.5);
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "-1"}), "--g must be > 0, got -1");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "abc"}), "--g: expected a number, got 'abc'");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "inf"}),
            "--g: expected a finite number, got 'inf'");
  EXPECT_EQ(parse(*app(g, p, n, shape), {}), "--g is required");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "1", "--p", "1.5"}),
            "--p must be in [0, 1], got 1.5");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "1", "--n", "10"}), "--n must be >= 100, got 10");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "1", "--n", "1e3"}),
            "--n: expected an integer, got '1e3'");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "1", "--bogus", "2"}), "unknown option --bogus");
  EXPECT_EQ(parse(*app(g, p, n, shape), {"--g", "1", "--bogus=2"}), "unknown option --bogus");
  EXPECT_NE(parse(*app(g, p, n, shape), {"--g", "1", "--shape", "hexagon"}).find("--shape"),
            std::string::npos);
  EXPECT_NE(parse(*app(g, p, n, shape), {"--g"}).find("--g"), std::string::npos);
}

TEST(Cli, UnknownCommandExitsWith2AndSaysSo) {
  auto r = dosekit::test::run_dosekit("frobnicate --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
  r = dosekit::test::run_dosekit("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("commands:"), std::string::npos);
  r = dosekit::test::run_dosekit("dem frob");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "dosekit dem: unknown subcommand 'frob' (run or sweep)\n");
}

TEST(Help, EveryCommandHasASynopsis) {
  const auto top = dosekit::test::run_dosekit("--help");
  ASSERT_EQ(top.exit_code, 0);
  int seen = 0;
  for (const char* cmd :
       {"kirya", "dla", "beverloo", "dose", "demo", "figures", "estimate", "packet",
        "packet decode", "packet encode", "table-header", "dem run", "dem sweep", "hil replay"}) {
    EXPECT_NE(top.out.find(cmd), std::string::npos) << cmd;
    const auto p = dosekit::test::run_dosekit(std::string(cmd) + " --help");
    EXPECT_EQ(p.exit_code, 0) << cmd << ": " << p.err;
    const std::string first = std::string(cmd) == "packet" ? "dosekit packet decode"
                                                           : std::string("dosekit ") + cmd + " ";
    EXPECT_NE(p.out.find(first), std::string::npos) << p.out;
    EXPECT_NE(p.out.find("docs/"), std::string::npos) << p.out;
    ++seen;
  }
  // No registered command without a synopsis.
  std::size_t listed = 0;
  for (std::size_t at = top.out.find("\n  "); at != std::string::npos;
       at = top.out.find("\n  ", at + 1)) {
    ++listed;
  }
  EXPECT_EQ(listed, static_cast<std::size_t>(seen)) << top.out;
  // Options come with their units.
  const auto k = dosekit::test::run_dosekit("kirya --help");
  EXPECT_NE(k.out.find("--g"), std::string::npos);
  EXPECT_NE(k.out.find("(m/s^2)"), std::string::npos) << k.out;
  EXPECT_NE(dosekit::test::run_dosekit("beverloo --help").out.find("circle"), std::string::npos);
}
