// test/support's Process with real child processes (/bin/sh): exit codes, output once it has
// exited, lines in order, stdin to a child that is gone, and cleanup of what a child left behind.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <thread>

#include "test/support/process.hpp"

using namespace naostack::test;
using namespace std::chrono_literals;

TEST(Process, ExitCodeOrOneHundredTwentyEightPlusTheSignal)
{
  Process exits({"/bin/sh", "-c", "exit 3"});
  EXPECT_EQ(exits.wait(5s), 3);
  Process killed({"/bin/sleep", "30"});
  EXPECT_EQ(killed.wait(50ms), -1) << "still running";
  killed.signal(SIGKILL);
  EXPECT_EQ(killed.wait(5s), 128 + SIGKILL);
}

TEST(Process, OutputIsCompleteOnceItExitedAndLinesComeInOrder)
{
  Process p({"/bin/sh", "-c", "echo first; echo second >&2; echo third"}, {}, {.merge_stderr = true});
  ASSERT_EQ(p.wait(5s), 0);
  ASSERT_EQ(p.line_count(), 3u) << p.out();
  EXPECT_EQ(p.out(), "first\nsecond\nthird\n");
  EXPECT_EQ(p.wait_for("ird", 1s), 2) << "substring, from the start";
  EXPECT_EQ(p.wait_for("first", 1s, 1), -1) << "not at or after line 1";
  EXPECT_EQ(p.next_line_starting("sec", 1s), "second");
  EXPECT_EQ(p.next_line_starting("first", 100ms), "") << "the cursor is past it";
  EXPECT_LE(p.line(0).t_ns, p.line(2).t_ns);
}

TEST(Process, StderrGoesToItsOwnFileUnlessMerged)
{
  Process p({"/bin/sh", "-c", "echo out; echo err >&2"});
  ASSERT_EQ(p.wait(5s), 0);
  EXPECT_EQ(p.out(), "out\n");
  EXPECT_EQ(p.err(), "err\n");
}

TEST(Process, WriteLineToAChildThatIsGoneThrowsInsteadOfSigpipe)
{
  Process cat({"/bin/sh", "-c", "read line; echo \"got $line\""}, {}, {.feed_stdin = true});
  cat.write_line("hello");
  EXPECT_EQ(cat.next_line_starting("got", 5s), "got hello");
  ASSERT_EQ(cat.wait(5s), 0);
  EXPECT_THROW(cat.write_line("again"), std::runtime_error);
  Process no_stdin({"/bin/true"});
  EXPECT_THROW(no_stdin.write_line("x"), std::logic_error);
}

TEST(Process, WhatTheChildLeftInItsGroupIsKilledWithIt)
{
  pid_t grandchild = 0;
  {
    Process p({"/bin/sh", "-c", "sleep 30 </dev/null >/dev/null 2>&1 & echo $!"});
    ASSERT_EQ(p.wait(5s), 0);
    grandchild = std::stoi(p.line(0).text);
    ASSERT_EQ(::kill(grandchild, 0), 0) << "sleep runs on after the shell exited";
  }
  // Gone, or a zombie waiting for init to reap it.
  ASSERT_TRUE(wait_until(
      [&] {
        const std::string stat = read_file("/proc/" + std::to_string(grandchild) + "/stat");
        return stat.empty() || stat.find(") Z ") != std::string::npos;
      },
      5s));
}

TEST(Process, EmptyArgvIsAClearError)
{
  EXPECT_THROW(Process({}), std::invalid_argument);
}
