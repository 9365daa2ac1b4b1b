// A progress bar on stderr for long work (a bar on a terminal, a line every 10 % otherwise).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>

namespace naostack::logtool {

class Progress {
public:
  Progress(const char* what, uint64_t total) : what_(what), total_(total ? total : 1), tty_(isatty(2) != 0) {}
  ~Progress() { done(); }
  void update(uint64_t pos)
  {
    const int pct = static_cast<int>(pos * 100 / total_);
    if (pct == last_) return;
    if (tty_) {
      char bar[41];
      const int fill = pct * 40 / 100;
      for (int i = 0; i < 40; ++i) bar[i] = i < fill ? '#' : '.';
      bar[40] = 0;
      std::fprintf(stderr, "\r%s [%s] %3d%%", what_, bar, pct);
    } else if (pct / 10 != last_ / 10) {
      std::fprintf(stderr, "%s: %d%%\n", what_, pct);
    }
    last_ = pct;
  }
  void done()
  {
    if (finished_) return;
    finished_ = true;
    if (tty_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

private:
  const char* what_;
  uint64_t total_;
  bool tty_;
  int last_ = -1;
  bool finished_ = false;
};

}  // namespace naostack::logtool
