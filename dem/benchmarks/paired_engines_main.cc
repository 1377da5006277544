// Paired benchmark of two DEM engine versions A and B in one process (see
// paired_engines.sh): first their results are compared bit for bit (2D and
// 3D; linear, Hertz, rolling and torsion; two threads), then both step the
// same saved dense packing alternately, and the best and median rounds are
// compared. On a loaded machine single runs of dem_benchmark scatter by
// +-15 %; with the same engine on both sides the ratios here scatter by a
// few per cent (docs/performance.md), so effects of about 5 % are resolved.
//
//   paired_engines ROUNDS PARTICLES
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#define DECLARE(s)                                                                       \
  std::string s##_packing(int dim, unsigned int n, int law, bool rolling);               \
  double s##_run(int dim, const std::string& state, unsigned int steps,                  \
                 unsigned int threads, std::uint64_t* hash);
DECLARE(A)
DECLARE(B)

int main(int argc, char** argv)
{
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 15;
  const unsigned int n = argc > 2 ? std::atoi(argv[2]) : 20000;
  int differ = 0;
  // law 0 linear, 1 Hertz
  const int cases[][4] = {{2, 0, 0, 1}, {3, 0, 0, 1}, {2, 1, 0, 1}, {3, 1, 0, 1},
                          {2, 0, 1, 1}, {3, 0, 1, 1}, {3, 0, 0, 2}};
  for (const auto& c : cases)
  {
    // Each engine generates its own packing (the state formats of two
    // revisions may differ); equal engines generate equal packings.
    const std::string state_a = A_packing(c[0], 1500, c[1], c[2]),
                      state_b = B_packing(c[0], 1500, c[1], c[2]);
    std::uint64_t ha = 0, hb = 0;
    A_run(c[0], state_a, 400, c[3], &ha);
    B_run(c[0], state_b, 400, c[3], &hb);
    std::printf("%dD %s%s, %d thread(s): %s\n", c[0], c[1] ? "Hertz" : "linear",
                c[2] ? " + rolling, torsion" : "", c[3],
                ha == hb ? "identical" : "DIFFERENT");
    differ += ha != hb;
  }
  const unsigned int steps = std::max(1u, 2000000u / n);
  for (int dim = 2; dim <= 3; ++dim)
  {
    const std::string state_a = A_packing(dim, n, 0, false),
                      state_b = B_packing(dim, n, 0, false);
    std::vector<double> ta, tb;
    std::uint64_t h = 0;
    for (int r = 0; r < rounds; ++r)
    {
      ta.push_back(A_run(dim, state_a, steps, 1, &h));
      tb.push_back(B_run(dim, state_b, steps, 1, &h));
    }
    std::sort(ta.begin(), ta.end());
    std::sort(tb.begin(), tb.end());
    auto rate = [&](double t) { return n * double(steps) / t / 1e6; };
    const int mid = rounds / 2;
    std::printf(
        "%dD linear, %u particles, %u steps x %d rounds: A best %.2f median %.2f, "
        "B best %.2f median %.2f M particle-steps per CPU s; B/A best %.3f "
        "median %.3f\n",
        dim, n, steps, rounds, rate(ta[0]), rate(ta[mid]), rate(tb[0]), rate(tb[mid]),
        ta[0] / tb[0], ta[mid] / tb[mid]);
  }
  return differ ? 1 : 0;
}
