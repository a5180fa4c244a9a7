#include <cstdio>

int main() {
  std::puts("ambd: not yet");
  return 0;
}
