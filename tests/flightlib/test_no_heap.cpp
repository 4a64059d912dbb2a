// flightlib's object code references no heap and no exception machinery (docs/architecture.md,
// flightlib's rules): nm over libdosekit_flight.a must show no operator new/delete, malloc family
// or
// __cxa_throw/__cxa_allocate_exception. The same checker must flag a probe object that does.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace {

/// Undefined symbols ("U" lines of nm) of an archive or object.
std::vector<std::string> undefined_symbols(const std::string& path, bool& ok) {
  std::vector<std::string> out;
  const std::string cmd = std::string(DOSEKIT_NM) + " -u '" + path + "' 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ok = p != nullptr;
  if (!ok) return out;
  char line[1024];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    const auto sp = s.find_last_of(' ');
    out.push_back(sp == std::string::npos ? s : s.substr(sp + 1));
  }
  ok = pclose(p) == 0;
  return out;
}

/// The forbidden symbols among `syms` (mangled names of new/delete, C allocation, throwing).
std::vector<std::string> forbidden(const std::vector<std::string>& syms) {
  const char* const exact[] = {
      "malloc",        "calloc",           "realloc",     "free",
      "aligned_alloc", "posix_memalign",   "__cxa_throw", "__cxa_allocate_exception",
      "__cxa_rethrow", "__cxa_begin_catch"};
  // operator new / new[] / delete / delete[] in every overload: _Znwm _Znam _ZdlPv _ZdaPv ...
  const char* const prefixes[] = {"_Znw", "_Zna", "_Zdl", "_Zda"};
  std::vector<std::string> bad;
  for (const std::string& s : syms) {
    bool hit = false;
    for (const char* e : exact) hit = hit || s == e;
    for (const char* pre : prefixes) hit = hit || s.rfind(pre, 0) == 0;
    if (hit) bad.push_back(s);
  }
  return bad;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " ";
  return s;
}

}  // namespace

#ifdef DOSEKIT_FLIGHT_LIB
TEST(NoHeap, CheckerFlagsAnObjectThatAllocatesAndThrows) {
  bool ok = false;
  const auto bad = forbidden(undefined_symbols(DOSEKIT_NO_HEAP_PROBE, ok));
  ASSERT_TRUE(ok) << "nm failed on " << DOSEKIT_NO_HEAP_PROBE;
  const std::string found = join(bad);
  EXPECT_NE(found.find("malloc"), std::string::npos) << found;
  EXPECT_NE(found.find("_Znwm"), std::string::npos) << found;
  EXPECT_NE(found.find("__cxa_throw"), std::string::npos) << found;
  EXPECT_NE(found.find("__cxa_allocate_exception"), std::string::npos) << found;
}

TEST(NoHeap, FlightLibraryReferencesNoHeapAndNoExceptions) {
  bool ok = false;
  const auto syms = undefined_symbols(DOSEKIT_FLIGHT_LIB, ok);
  ASSERT_TRUE(ok) << "nm failed on " << DOSEKIT_FLIGHT_LIB;
  ASSERT_FALSE(syms.empty()) << "no undefined symbols at all: is this the right archive?";
  EXPECT_TRUE(forbidden(syms).empty()) << "forbidden symbols: " << join(forbidden(syms));
}
#else
TEST(NoHeap, NeedsTheHostNm) {
  GTEST_SKIP() << "cross build: run the host test_no_heap";
}
#endif
