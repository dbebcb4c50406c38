// The output-directory policy (README "Output directories"): a run never deletes
// a user's files, replaces an earlier output atomically, refuses dangerous
// targets even with --overwrite, and cleans up after interruptions.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using mhbs::test::run_mhbs;

namespace
{
  /// A fresh sandbox directory with a file that must survive every test.
  struct Sandbox
  {
    fs::path root;
    explicit Sandbox(const std::string &name)
      : root(fs::path(testing::TempDir()) / ("mhbs_policy_" + name))
    {
      fs::remove_all(root);
      fs::create_directories(root / "work");
      std::ofstream(root / "work" / "precious.txt") << "user data\n";
    }
    std::string in_work() const { return "cd '" + (root / "work").string() + "' &&"; }
    bool        precious_intact() const
    {
      std::ifstream in(root / "work" / "precious.txt");
      std::string   s;
      std::getline(in, s);
      return s == "user data";
    }
    /// Working directories (DIR.tmp-*) left next to `dir`.
    int leftovers(const fs::path &dir) const
    {
      int n = 0;
      for (const auto &e : fs::directory_iterator(dir.parent_path()))
        n += e.path().filename().string().rfind(dir.filename().string() + ".tmp-", 0) == 0;
      return n;
    }
  };

  void expect_one_line_refusal(const mhbs::test::CliResult &r, const std::string &what)
  {
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << what << ": one line: " << r.err;
    EXPECT_NE(r.err.find("--output"), std::string::npos) << what << ": names the option: " << r.err;
  }
} // namespace

TEST(OutputPolicy, NeverTheCurrentDirectoryItsParentsRootOrHome)
{
  // Before the fix `--output .` deleted the whole current directory tree.
  Sandbox    box("cwd");
  const auto home = box.root / "home";
  fs::create_directories(home);
  std::ofstream(home / ".profile") << "# user\n";
  for (const std::string &target : std::vector<std::string>{".", "..", "./", "/", home.string()})
    for (const char *flag : {"", " --overwrite"})
      {
        const auto r = run_mhbs("hydrate --output " + target + flag, box.in_work() + " HOME='" + home.string() + "'");
        expect_one_line_refusal(r, target + flag);
        EXPECT_TRUE(box.precious_intact()) << target << flag;
        EXPECT_TRUE(fs::exists(home / ".profile")) << target << flag;
      }
}

TEST(OutputPolicy, ForeignFilesAreKeptUnlessOverwrite)
{
  // A non-empty directory that mhbs did not write, and a regular file.
  Sandbox    box("foreign");
  const auto dir = box.root / "work";
  auto       r   = run_mhbs("hydrate --output '" + dir.string() + "/precious.txt'");
  expect_one_line_refusal(r, "a regular file");
  EXPECT_TRUE(box.precious_intact());

  fs::create_directories(box.root / "mine");
  std::ofstream(box.root / "mine" / "notes.txt") << "keep me\n";
  r = run_mhbs("hydrate --output '" + (box.root / "mine").string() + "'");
  expect_one_line_refusal(r, "a foreign directory");
  EXPECT_TRUE(fs::exists(box.root / "mine" / "notes.txt"));
  EXPECT_EQ(box.leftovers(box.root / "mine"), 0);

  r = run_mhbs("hydrate --overwrite --output '" + (box.root / "mine").string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(box.root / "mine" / "notes.txt")) << "--overwrite replaces it as asked";
  EXPECT_TRUE(fs::exists(box.root / "mine" / "summary.json"));
}

TEST(OutputPolicy, AnInputIsNeverInsideTheOutput)
{
  // `mhbs hydrate case/case.prm --output case` deleted the .prm being read.
  Sandbox    box("input");
  const auto c = box.root / "case";
  fs::create_directories(c);
  std::ofstream(c / "case.prm") << "subsection state\n  set sigma_w = 12e6\nend\n";
  for (const char *flag : {"", " --overwrite"})
    {
      const auto r = run_mhbs("hydrate '" + (c / "case.prm").string() + "' --output '" + c.string() + "'" + flag);
      expect_one_line_refusal(r, std::string("input inside") + flag);
      EXPECT_TRUE(fs::exists(c / "case.prm"));
    }
  // Next to it is fine.
  const auto r = run_mhbs("hydrate '" + (c / "case.prm").string() + "' --output '" + (box.root / "out").string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(OutputPolicy, AnEarlierOutputOfTheSameCommandIsReplacedOthersAreNot)
{
  Sandbox           box("rerun");
  const std::string d = (box.root / "A").string();
  ASSERT_EQ(run_mhbs("hydrate --set state/sigma_w=5e6 --output " + d).code, 0);
  auto r = run_mhbs("hydrate --set state/sigma_w=20e6 --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(d + "/summary.json"));
  EXPECT_NEAR(j["E_MH"].get<double>() / 1e6, 325.8, 0.1) << "the new results replaced the old";
  EXPECT_EQ(box.leftovers(d), 0) << "no working directory left";

  // A file the user added, or another command's output: refused, nothing lost.
  std::ofstream(d + "/notes.txt") << "mine\n";
  expect_one_line_refusal(run_mhbs("hydrate --output " + d), "user file in an earlier output");
  EXPECT_TRUE(fs::exists(d + "/notes.txt"));
  fs::remove(d + "/notes.txt");
  expect_one_line_refusal(run_mhbs("surrogate --output " + d), "another command's output");
  EXPECT_TRUE(fs::exists(d + "/summary.json"));
}

TEST(OutputPolicy, AKillAtTheSwapKeepsTheOldResults)
{
  // MHBS_CRASH_AT=swap kills the run (SIGKILL) right before its results replace
  // DIR: the old results must still be there, whole; the next run sweeps the
  // dead run's working directory and succeeds.
  Sandbox           box("swap");
  const std::string d = (box.root / "A").string();
  ASSERT_EQ(run_mhbs("hydrate --set state/sigma_w=5e6 --output " + d).code, 0);
  const std::string before = [&] {
    std::ifstream in(d + "/summary.json");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const auto killed = run_mhbs("hydrate --set state/sigma_w=20e6 --output " + d, "MHBS_CRASH_AT=swap");
  EXPECT_NE(killed.code, 0);
  std::ifstream in(d + "/summary.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), before);
  EXPECT_EQ(box.leftovers(d), 1) << "the killed run's working directory";
  ASSERT_EQ(run_mhbs("hydrate --set state/sigma_w=20e6 --output " + d).code, 0);
  EXPECT_EQ(box.leftovers(d), 0) << "swept by the next run";
}

TEST(OutputPolicy, FailedRunsLeaveNoParentsBehind)
{
  Sandbox    box("parents");
  const auto r = run_mhbs("hydrate --set state/sigma_w=1e6 --output '" + (box.root / "x/y/z").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(box.root / "x")) << "parents made for the output are removed again";
}

TEST(OutputPolicy, TerminationSignalRemovesTheWorkingDirectory)
{
  // SIGTERM during a run without checkpoints: exit 128 + 15, one line, nothing
  // left (neither DIR nor DIR.tmp-*). A 2000-disk biaxial preparation runs for
  // seconds, long enough to be interrupted.
  Sandbox           box("sigterm");
  const std::string d   = (box.root / "B").string();
  const pid_t       pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0)
    {
      const std::string err = (box.root / "err.txt").string();
      freopen(err.c_str(), "w", stderr);
      freopen("/dev/null", "w", stdout);
      execl(MHBS_EXECUTABLE, MHBS_EXECUTABLE, "biaxial", "--set", "sample/particles=2000", "--output", d.c_str(),
            (char *)nullptr);
      _exit(127);
    }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (box.leftovers(d) == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(300)); // inside the DEM loop
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "terminated by the signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  std::ifstream     in(box.root / "err.txt");
  const std::string err(std::istreambuf_iterator<char>(in), {});
  // Progress lines may come first; the error is the last line, and the only one.
  const auto last = err.rfind('\n', err.size() - 2);
  EXPECT_EQ(err.find("mhbs: error:"), last + 1) << err;
  EXPECT_NE(err.find("interrupted by signal 15", last + 1), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d));
  EXPECT_EQ(box.leftovers(d), 0);
}

TEST(OutputPolicy, HelpOnEveryCommand)
{
  for (const char *c : {"hydrate", "surrogate", "biaxial", "wellbore", "campaign", "fit", "compare"})
    {
      const auto r = run_mhbs(std::string(c) + " --help");
      EXPECT_EQ(r.code, 0) << c << ": " << r.err;
      EXPECT_EQ(r.out.rfind(std::string("usage: mhbs ") + c, 0), 0u) << r.out;
      EXPECT_NE(r.out.find("set "), std::string::npos) << c << ": lists the parameters";
    }
  const auto r = run_mhbs("hydrate --resume --output " + mhbs::test::fresh_output_dir("resume_hydrate"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
}

TEST(OutputPolicy, AMountPointOrAnUnwritablePlaceIsRefusedBeforeAnyWork)
{
  // A mount point cannot be renamed: the run computed everything, then failed at
  // the swap (EBUSY) and lost its results. It is refused up front, even with
  // --overwrite (which would otherwise accept a non-empty /proc). /proc is a
  // mount point on Linux; skipped where it is not a separate file system.
  struct stat a
  {
  }, b{};
  if (stat("/proc", &a) != 0 || stat("/", &b) != 0 || a.st_dev == b.st_dev)
    GTEST_SKIP() << "/proc is not a separate file system here";
  for (const char *extra : {"", " --overwrite"})
    {
      const auto r = run_mhbs(std::string("hydrate --set state/sigma_w=10e6 --output /proc") + extra);
      expect_one_line_refusal(r, "/proc");
      EXPECT_NE(r.err.find("is a mount point"), std::string::npos) << r.err;
    }
  // An unwritable parent: /proc/sys refuses writes even to root; a chmod 0555
  // directory does for other users.
  Sandbox box("readonly");
  fs::create_directories(box.root / "ro");
  fs::permissions(box.root / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  for (const std::string parent : {(box.root / "ro").string(), std::string("/proc/sys")})
    if (access(parent.c_str(), W_OK) != 0)
      {
        const auto r = run_mhbs("hydrate --set state/sigma_w=10e6 --output " + parent + "/out");
        expect_one_line_refusal(r, parent);
        EXPECT_NE(r.err.find("cannot be written (" + parent), std::string::npos) << r.err;
      }
  fs::permissions(box.root / "ro", fs::perms::owner_all);
}
