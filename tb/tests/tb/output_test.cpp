// tb/output.hpp: checked writes, sets committed together (rolled back when a
// rename fails midway), and the stale temporaries of dead processes removed
// while those of live ones are kept.
#include "tb/output.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using clothsoc::tb::commit_together;
using clothsoc::tb::OutputSet;
using clothsoc::tb::PendingFile;
using clothsoc::tb::write_files_together;

namespace {

class OutputTest : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("clothsoc_output_test." + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  static void put(const std::string& p, const std::string& text) { std::ofstream(p) << text; }
  // The names in the folder, sorted, space-separated.
  std::string listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) {
      names.insert(e.path().filename().string());
    }
    std::string s;
    for (const auto& n : names) {
      s += (s.empty() ? "" : " ") + n;
    }
    return s;
  }
  // The pid of a process that has ended (and been reaped).
  static pid_t dead_pid() {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::_exit(0);
    }
    ::waitpid(pid, nullptr, 0);
    return pid;
  }

  fs::path dir_;
};

TEST_F(OutputTest, WritesASetTogether) {
  put(path("a.csv"), "old a");
  write_files_together({{path("a.csv"), "new a", "report"}, {path("a.json"), "new json", "report"}});
  EXPECT_EQ(read(path("a.csv")), "new a");
  EXPECT_EQ(read(path("a.json")), "new json");
  EXPECT_EQ(listing(), "a.csv a.json"); // no temporary, no backup
}

TEST_F(OutputTest, FailedRenameMidwayRollsTheSetBack) {
  put(path("a.csv"), "old a");
  put(path("b.csv"), "old b");
  // The third target is a non-empty folder: its rename fails after a and b are in place.
  fs::create_directories(dir_ / "c.csv" / "x");
  try {
    write_files_together({{path("a.csv"), "new a", "report"},
                          {path("b.csv"), "new b", "report"},
                          {path("n.csv"), "new n", "report"},
                          {path("c.csv"), "new c", "report"}});
    FAIL() << "no error for a set that cannot be committed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path("c.csv")), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(path("a.csv")), "old a");
  EXPECT_EQ(read(path("b.csv")), "old b");
  EXPECT_FALSE(fs::exists(path("n.csv"))); // there was none before
  EXPECT_EQ(listing(), "a.csv b.csv c.csv");
}

TEST_F(OutputTest, WriteErrorNamesTheTargetAndTheCause) {
  // /dev/full fails every write with ENOSPC; its temporary cannot even be
  // created beside it (a folder we may not write as non-root), so the write
  // goes to a PendingFile whose temporary is a symlink to /dev/full.
  PendingFile f(path("full.csv"), "report");
  fs::create_symlink("/dev/full", f.tmp());
  try {
    f.write("some text");
    FAIL() << "no error writing to /dev/full";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'" + path("full.csv") + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
  }
  EXPECT_EQ(listing(), ""); // the temporary is gone
  EXPECT_TRUE(fs::exists("/dev/full"));
}

TEST_F(OutputTest, StaleTemporariesOfDeadProcessesOnly) {
  const std::string dead = std::to_string(dead_pid());
  ASSERT_NE(::kill(std::stoi(dead), 0), 0);
  const std::string live = std::to_string(::getppid()); // alive: our parent
  for (const std::string& name :
       {"t.vcd.tmp." + dead, "t.vcd.tmp." + dead + ".vcd", "t.vcd.tmp." + dead + ".old", "t.vcd.tmp.probe." + dead,
        "t.vcd.tmp." + live + ".vcd", "t.vcd.tmp." + dead + ".vcdx", "t.vcd.tmp." + dead + ".csv", "t.vcd.tmp.x" + dead,
        "u.vcd.tmp." + dead, "xt.vcd.tmp." + dead}) {
    put(path(name), "x");
  }
  PendingFile f(path("t.vcd"), "trace", ".vcd");
  f.write("trace");
  f.commit();
  const std::set<std::string> kept = {"t.vcd",
                                      "t.vcd.tmp." + dead + ".csv",
                                      "t.vcd.tmp." + dead + ".vcdx",
                                      "t.vcd.tmp." + live + ".vcd",
                                      "t.vcd.tmp.x" + dead,
                                      "u.vcd.tmp." + dead,
                                      "xt.vcd.tmp." + dead};
  std::string expected;
  for (const auto& n : kept) {
    expected += (expected.empty() ? "" : " ") + n;
  }
  EXPECT_EQ(listing(), expected);
}

TEST_F(OutputTest, DiscardedFileCannotBeCommitted) {
  PendingFile f(path("d.csv"), "dump");
  f.write("x");
  f.discard();
  EXPECT_THROW(commit_together({&f}), std::runtime_error);
  EXPECT_EQ(listing(), "");
}

TEST_F(OutputTest, OpenSetHoldsCommitsUntilItsOwnCommit) {
  put(path("d.csv"), "old d");
  OutputSet set;
  {
    PendingFile d(path("d.csv"), "dump");
    d.write("new d");
    d.commit();
  }
  write_files_together({{path("r.csv"), "new r", "report"}, {path("r.json"), "new json", "report"}});
  EXPECT_EQ(read(path("d.csv")), "old d"); // nothing replaced yet
  EXPECT_FALSE(fs::exists(path("r.csv")));
  EXPECT_EQ(set.size(), 3u);
  set.commit();
  EXPECT_EQ(read(path("d.csv")), "new d");
  EXPECT_EQ(read(path("r.csv")), "new r");
  EXPECT_EQ(read(path("r.json")), "new json");
  EXPECT_EQ(listing(), "d.csv r.csv r.json");
  EXPECT_EQ(OutputSet::current(), nullptr);
}

TEST_F(OutputTest, SetDestroyedUncommittedLeavesTheOldFiles) {
  put(path("d.csv"), "old d");
  {
    OutputSet set;
    PendingFile d(path("d.csv"), "dump");
    d.write("new d");
    d.commit();
    PendingFile t(path("t.vcd"), "trace", ".vcd");
    t.write("trace");
    t.commit();
    // A later part fails: the set goes without its commit.
  }
  EXPECT_EQ(read(path("d.csv")), "old d");
  EXPECT_EQ(listing(), "d.csv"); // no trace, no temporary
}

TEST_F(OutputTest, SetWithTwoFilesForOnePathIsRefusedWhole) {
  put(path("r.csv"), "old");
  OutputSet set;
  write_files_together({{path("r.csv"), "report", "report"}});
  {
    PendingFile d(path("r.csv"), "dump");
    d.write("dump");
    d.commit();
  }
  try {
    set.commit();
    FAIL() << "no error for two files at one path";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'" + path("r.csv") + "'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(path("r.csv")), "old");
  EXPECT_EQ(listing(), "r.csv");
}

TEST_F(OutputTest, FilesHandedFromAChildProcessAreCommittedWithTheSet) {
  // The child writes a trace and hands its temporary over (a sweep's point).
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    OutputSet child;
    PendingFile t(path("t.vcd"), "trace", ".vcd");
    t.write("trace");
    t.commit();
    std::string line;
    for (const auto& h : child.release()) {
      line += h.target + "\t" + h.what + "\t" + h.tmp + "\n";
    }
    (void)!::write(fds[1], line.data(), line.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) {
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  ::waitpid(pid, nullptr, 0);
  std::istringstream in(text);
  OutputSet::Handed h;
  std::getline(in, h.target, '\t');
  std::getline(in, h.what, '\t');
  std::getline(in, h.tmp);
  ASSERT_EQ(h.target, path("t.vcd"));
  ASSERT_TRUE(fs::exists(h.tmp)); // released: kept on disk
  {
    OutputSet set;
    set.adopt(h);
    EXPECT_FALSE(fs::exists(h.tmp)); // now under this process's name
    // The stale cleanup of another file for the same target keeps it.
    clothsoc::tb::remove_stale_temporaries(path("t.vcd"));
    write_files_together({{path("s.csv"), "report", "report"}});
    set.commit();
  }
  EXPECT_EQ(read(path("t.vcd")), "trace");
  EXPECT_EQ(listing(), "s.csv t.vcd");
}

TEST_F(OutputTest, AdoptRefusesANameThatIsNotATemporaryOfTheTarget) {
  put(path("other.csv"), "x");
  OutputSet set;
  EXPECT_THROW(set.adopt({path("t.vcd"), "trace", path("other.csv")}), std::runtime_error);
  EXPECT_EQ(read(path("other.csv")), "x");
  EXPECT_EQ(set.size(), 0u);
}

} // namespace
