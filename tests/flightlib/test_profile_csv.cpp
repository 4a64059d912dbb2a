// The one CSV form of a gravity profile (profile_csv.hpp): the header forms, the rules that
// refuse a row (each naming its line and column), the flight profile's capacity, the messages.
#include "dosekit/flight/profile_csv.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace dosekit::flight;

struct Read {
  ProfileCsvResult result;
  std::vector<GravityPoint> points;
};

Read read(std::string_view text) {
  Read r;
  r.result = read_profile_csv(text, [&r](const GravityPoint& p) {
    r.points.push_back(p);
    return Status::ok;
  });
  return r;
}

std::string message(const ProfileCsvResult& r) {
  char buf[256];
  const std::size_t n = format_profile_csv_fault(r, "p.csv", buf);
  EXPECT_LT(n, sizeof buf);
  return buf;
}

TEST(ProfileCsv, ReadsEachHeaderFormIntoTheAxisConvention) {
  const Read a = read("t_s,g_m_s2\n0,1.62\n1,19.62\n");
  ASSERT_TRUE(a.result.ok());
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.points[1].t_s, 1.0);
  EXPECT_EQ(a.points[1].g_m_s2, 19.62);
  EXPECT_EQ(a.points[1].gx_m_s2, 0.0);

  const Read lateral = read("# tilt\nt_s,g_m_s2,gx_m_s2,gy_m_s2\r\n\n0, 9 ,1,-1\r\n1,9,3,1\n");
  ASSERT_TRUE(lateral.result.ok());
  EXPECT_EQ(lateral.result.layout, ProfileCsvLayout::axis_lateral);
  EXPECT_EQ(lateral.points[0].g_m_s2, 9.0);
  EXPECT_EQ(lateral.points[0].gy_m_s2, -1.0);
  EXPECT_EQ(lateral.points[1].gx_m_s2, 3.0);

  // The older names read the same columns; the vector form is z up the axis: g = -gz.
  EXPECT_TRUE(read("t_s,g\n0,1\n").result.ok());
  EXPECT_TRUE(read("t_s,g_m_s2,gx,gy\n0,1,0,0\n").result.ok());
  const Read v = read("t_s,gx,gy,gz\n0,1,0,-9\n2,3,0,-5\n");
  ASSERT_TRUE(v.result.ok());
  EXPECT_EQ(v.result.layout, ProfileCsvLayout::vector_z_up);
  EXPECT_EQ(v.points[0].g_m_s2, 9.0);
  EXPECT_EQ(v.points[1].gx_m_s2, 3.0);
}

TEST(ProfileCsv, NumbersAreTheCorrectlyRoundedDoublesOfTheirText) {
  const Read r = read("t_s,g_m_s2\n0.1,3.7210000000000001\n+2.5e-1,1e-300\n");
  ASSERT_TRUE(r.result.ok());
  EXPECT_EQ(r.points[0].t_s, 0.1);
  EXPECT_EQ(r.points[0].g_m_s2, 3.721);
  EXPECT_EQ(r.points[1].t_s, 0.25);
  EXPECT_EQ(r.points[1].g_m_s2, 1e-300);
}

TEST(ProfileCsv, EachRefusalNamesItsLineAndColumn) {
  EXPECT_EQ(message(read("").result), "p.csv: empty profile (no header 't_s,g_m_s2')");
  EXPECT_EQ(message(read("# only a comment\n\n").result).find("empty profile"), 7u);
  EXPECT_EQ(message(read("\ntime,g\n0,1\n").result),
            "p.csv:2: expected the header 't_s,g_m_s2' or 't_s,g_m_s2,gx_m_s2,gy_m_s2', got "
            "'time,g'");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,1\n1,2,3\n").result), "p.csv:3: expected 2 columns, got 3");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,abc\n").result),
            "p.csv:2: column g_m_s2: expected a number, got 'abc'");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,1x\n").result),
            "p.csv:2: column g_m_s2: expected a number, got '1x'");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,\n").result),
            "p.csv:2: column g_m_s2: expected a number, got ''");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,1\n1,nan\n").result),
            "p.csv:3: column g_m_s2: not a finite number, got 'nan'");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,1\n1,1e999\n").result),
            "p.csv:3: column g_m_s2: not a finite number, got '1e999'");
  EXPECT_EQ(message(read("t_s,g_m_s2\n0,1\n1,2\n1,3\n").result),
            "p.csv:4: t_s must increase strictly, got 1");
  const Read stopped = read("t_s,g_m_s2\n0,1\n1,2\n1,3\n");
  EXPECT_EQ(stopped.result.rows, 2u);  // the rows before the fault reached the sink
  EXPECT_EQ(stopped.points.size(), 2u);
}

TEST(ProfileCsv, TheFlightProfileRefusesNegativeGravityAndRowsBeyondItsCapacity) {
  GravityProfile<double, 2> p;
  ProfileCsvResult r = read_profile_csv("t_s,g_m_s2\n0,1\n1,2\n", p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(p.size(), 2u);
  EXPECT_EQ(p.view().g_m_s2[1], 2.0);

  r = read_profile_csv("t_s,g_m_s2\n0,1\n1,2\n2,3\n", p);
  EXPECT_EQ(r.fault, ProfileCsvFault::sink_refused);
  EXPECT_EQ(r.sink_status, Status::capacity_exceeded);
  EXPECT_EQ(r.line, 4u);
  EXPECT_EQ(message(r), "p.csv:4: point refused (capacity_exceeded)");

  r = read_profile_csv("t_s,g_m_s2\n0,-1\n", p);
  EXPECT_EQ(r.sink_status, Status::invalid_parameter);
  EXPECT_EQ(p.size(), 0u);  // cleared first

  GravityProfile<Fix64, 4> fx;
  ASSERT_TRUE(read_profile_csv("t_s,g_m_s2\n0,1.625\n", fx).ok());
  EXPECT_EQ(fx.view().g_m_s2[0].to_double(), 1.625);
}

TEST(ProfileCsv, AMessageLongerThanTheBufferIsCutAndTerminated) {
  const ProfileCsvResult r = read("t_s,g_m_s2\n0,abcdefghijklmnopqrstuvwxyz\n").result;
  char small[16];
  const std::size_t n = format_profile_csv_fault(r, "p.csv", small);
  EXPECT_GT(n, sizeof small);
  EXPECT_EQ(std::string(small), "p.csv:2: column");
}

}  // namespace
