// A stand-in for `boomsim run JOB --out DIR` that does almost nothing: it makes DIR and writes a
// manifest.json there; as `boomsim validate JOB --print-name ...` it prints a name. daemon_bench
// runs boomsimd with it to measure the daemon's own overhead.
#include <sys/stat.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "validate") return std::puts("tiny") < 0;
  if (argc != 5) return 2;
  const std::string out = argv[4];
  if (mkdir(out.c_str(), 0700) != 0) return 1;
  std::FILE* f = std::fopen((out + "/manifest.json").c_str(), "w");
  if (!f) return 1;
  std::fputs("{\"outputs\": []}\n", f);
  return std::fclose(f) == 0 ? 0 : 1;
}
