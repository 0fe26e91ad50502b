// gazecast-fidelity: prints the fidelity report (tests/fidelity/measures.hpp) as a Markdown
// table and exits 1 when a measure falls outside its acceptance band.
//   gazecast-fidelity [SEEDS]   (default 20)

#include "measures.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 20;
  if (seeds < 1 || seeds > 1000) {
    std::fprintf(stderr, "usage: %s [SEEDS 1..1000]\n", argv[0]);
    return 2;
  }
  try {
    int failed = 0;
    std::printf("| measure | gazecast | band | human reference | source |\n");
    std::printf("|---|---|---|---|---|\n");
    for (const auto& r : gazecast::fidelity::report(seeds)) {
      failed += !r.ok();
      std::printf("| %s | %.4g %s%s | %.4g-%.4g | %s | %s |\n", r.measure.c_str(), r.value,
                  r.unit.c_str(), r.ok() ? "" : " **OUT**", r.low, r.high, r.human.c_str(),
                  r.source.c_str());
    }
    std::printf("\n%d seeds; %s\n", seeds,
                failed ? (std::to_string(failed) + " measures outside their band").c_str()
                       : "every measure inside its band");
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gazecast-fidelity: %s\n", e.what());
    return 2;
  }
}
