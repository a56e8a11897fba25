// Writes the annotator tests' synthetic rig sequence into a folder, for
// the browser test (run_browser_test.sh).
//   annotator_make_sequence DIR

#include <cstdio>

#include "tests/annotator/annotator_test_data.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const rir::Status s = rir::annotate::testing::WriteSyntheticSequence(argv[1]);
  if (!s.ok()) {
    std::fprintf(stderr, "%s: %s\n", argv[0], s.ToString().c_str());
    return 1;
  }
  return 0;
}
