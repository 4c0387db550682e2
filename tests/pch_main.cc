// The translation unit of the executables that build the tests' precompiled headers
// (tests/CMakeLists.txt); never run.
int main() { return 0; }
