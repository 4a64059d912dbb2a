// `dosekit demo [--json]` (v1): Kirya and Beverloo mass flow rates and DLA emptying times for the
// paper's sandstone simulant at Earth, Mars and Moon gravity (choices in models_report.hpp).
#include <cstdio>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"

namespace dosekit::cli {
namespace {

int run_demo(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const bool json = a.flag("json");
  a.finish();
  const DemoSettings s;
  const auto rows = models_table(s, default_bodies());
  if (json) {
    emit(models_table_json(s, rows), true);
  } else {
    std::fputs(models_table_text(s, rows).c_str(), stdout);
  }
  return 0;
}

}  // namespace
DOSEKIT_COMMAND("demo",
                "Flow rates and emptying times of the sandstone simulant on Earth, Mars, Moon",
                run_demo);
}  // namespace dosekit::cli
