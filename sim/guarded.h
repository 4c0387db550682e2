// Runs a piece of work and turns any exception it throws into its message: for the bodies of
// threads and of main(), which an exception must never leave (std::terminate). The render
// thread, the encoder loop, the figures thread, a Plotter's storing thread and boomsimd's main
// all go through it.
#pragma once

#include <exception>
#include <optional>
#include <string>

namespace boomsim {

template <class Work>
std::optional<std::string> exception_from(Work&& work) noexcept {
  try {
    work();
    return std::nullopt;
  } catch (const std::exception& e) {
    return std::string(e.what());
  } catch (...) {
    return std::string("an exception that is not a std::exception");
  }
}

}  // namespace boomsim
