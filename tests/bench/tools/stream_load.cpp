// The stream benchmark's load (tests/bench/stream_clients.sh): N WebSocket clients of
// GET /api/v1/stream on 127.0.0.1:PORT, each on its own thread reading every frame as fast as
// it comes for SECONDS, then one JSON line: frames and bytes per second over all clients, and
// the longest wait any client had between two harmonics frames (10 Hz when on time).
// Usage: ambd_stream_load PORT CLIENTS SECONDS
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/ws_client.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s PORT CLIENTS SECONDS\n", argv[0]);
    return 2;
  }
  const int port = std::atoi(argv[1]);
  const int clients = std::atoi(argv[2]);
  const double seconds = std::atof(argv[3]);
  if (port <= 0 || clients <= 0 || clients > 1000 || !(seconds > 0.0 && seconds <= 3600.0)) {
    std::fprintf(stderr, "bad arguments\n");
    return 2;
  }
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<int> connected{0};
  std::atomic<int> failed{0};
  std::mutex m;
  double worst_gap_s = 0.0;
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(seconds * 1000));
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&] {
      ambd::test::WsClient ws;
      if (ws.connect(port, {}) != 101) {
        ++failed;
        return;
      }
      ++connected;
      auto last = std::chrono::steady_clock::now();
      double gap = 0.0;
      while (std::chrono::steady_clock::now() < until) {
        const auto text = ws.read(5.0);
        if (!text) {
          ++failed;
          break;
        }
        ++frames;
        bytes += text->size();
        if (text->rfind("{\"type\":\"harmonics\"", 0) == 0) {
          const auto now = std::chrono::steady_clock::now();
          gap = std::max(gap, std::chrono::duration<double>(now - last).count());
          last = now;
        }
      }
      const std::lock_guard lock(m);
      worst_gap_s = std::max(worst_gap_s, gap);
    });
  }
  for (auto& t : threads) t.join();
  std::printf(
      "{\"clients\":%d,\"connected\":%d,\"failed\":%d,\"frames_per_s\":%.1f,"
      "\"bytes_per_s\":%.0f,\"worst_harmonics_gap_s\":%.3f}\n",
      clients, connected.load(), failed.load(), static_cast<double>(frames.load()) / seconds,
      static_cast<double>(bytes.load()) / seconds, worst_gap_s);
  return failed.load() == 0 ? 0 : 1;
}
