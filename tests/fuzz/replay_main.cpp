// Replays a fuzz corpus through LLVMFuzzerTestOneInput without libFuzzer, so that any compiler
// can build it and ctest can run it (test fuzz_config_corpus_replay).
//
//   fuzz_config_replay PATH...   each PATH a file or a directory (its files, recursively)
//
// Inputs run in sorted path order; each name is printed before it runs, so that a crash or a
// sanitizer report names its input. Exit 0 after the last input; 1 when no input was found.
// A finding aborts the process (see config_fuzz.cpp), which ctest reports as a failure.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (fs::is_directory(arg)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg))
        if (entry.is_regular_file()) inputs.push_back(entry.path());
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "fuzz_config_replay: %s: no such file or directory\n", argv[i]);
      return 1;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: fuzz_config_replay CORPUS_DIR_OR_FILE...  (no input found)\n");
    return 1;
  }
  for (const fs::path& p : inputs) {
    std::printf("replay %s\n", p.string().c_str());
    std::fflush(stdout);
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) {
      std::fprintf(stderr, "fuzz_config_replay: cannot read %s\n", p.string().c_str());
      return 1;
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("fuzz_config_replay: %zu inputs, no finding\n", inputs.size());
  return 0;
}
