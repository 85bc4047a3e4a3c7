#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "server/cli.h"
#include "server/process/heap_policy.h"

int main(int argc, char** argv) {
  guk::KeepFreedHeap();  // runs reuse the pages the last one freed (server/process/heap_policy.h)
  try {
    return guk::cli::Main(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
}
