// Runs the `mhbs` program (optionally under mpirun) and captures exit code,
// stdout and stderr — for the end-to-end tests.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <utility>

namespace mhbs::test
{
  struct CliResult
  {
    int         code = -1;
    std::string out, err;
  };

  /// Suite.Test and the process id: tests run concurrently under ctest -j, and
  /// two runs writing one --output are refused (the output-directory lock).
  inline std::string test_id()
  {
    const auto *t = testing::UnitTest::GetInstance()->current_test_info();
    return std::string(t->test_suite_name()) + "." + t->name() + "." + std::to_string(::getpid());
  }

  /// `prefix` goes before the executable (e.g. "mpirun -np 2").
  inline CliResult run_mhbs(const std::string &args, const std::string &prefix = "")
  {
    const std::string      errfile = testing::TempDir() + "mhbs_cli_err_" + test_id() + ".txt";
    const std::string      cmd = prefix + (prefix.empty() ? "" : " ") + MHBS_EXECUTABLE + " " + args + " 2>" + errfile;
    CliResult              r;
    FILE                  *p = popen(cmd.c_str(), "r");
    std::array<char, 4096> buf;
    while (fgets(buf.data(), buf.size(), p))
      r.out += buf.data();
    const int status = pclose(p);
    r.code           = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (FILE *e = fopen(errfile.c_str(), "r"))
      {
        while (fgets(buf.data(), buf.size(), e))
          r.err += buf.data();
        fclose(e);
      }
    return r;
  }

  /// `args --output dir --resume` with a changed parameter: refused with exit
  /// code 2 and a message starting with `message`.
  inline void expect_resume_refused(const std::string &args, const std::string &dir, const std::string &message)
  {
    const CliResult r = run_mhbs(args + " --output " + dir + " --resume");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err.rfind(message, 0), 0u) << r.err;
  }

  /// `args --output dir --resume`: succeeds and says `note` on stderr.
  inline CliResult expect_resumed(const std::string &args, const std::string &dir, const std::string &note)
  {
    CliResult r = run_mhbs(args + " --output " + dir + " --resume");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find(note), std::string::npos) << r.err;
    return r;
  }

  /// A fresh (non-existent) output directory under the test temp dir.
  inline std::string fresh_output_dir(const std::string &name)
  {
    const std::string d = testing::TempDir() + "mhbs_cli_" + test_id() + "_" + name;
    std::filesystem::remove_all(d);
    return d;
  }

  /// The working directory DIR.tmp-* of a running or dead run, or "".
  inline std::string working_dir_of(const std::string &dir)
  {
    const std::filesystem::path d(dir);
    for (const auto &e : std::filesystem::directory_iterator(d.parent_path()))
      if (e.path().filename().string().rfind(d.filename().string() + ".tmp-", 0) == 0)
        return e.path().string();
    return "";
  }

  /// Starts `mhbs args --output dir`, waits (≤ 60 s) until `file` exists in its
  /// working directory, then SIGKILLs it (no handler runs: a crash). Returns the
  /// dead run's working directory and whether the kill ended it (false: it had
  /// finished first).
  inline std::pair<std::string, bool> kill_when_written(const std::string &args, const std::string &dir,
                                                        const std::string &file)
  {
    const pid_t pid = fork();
    if (pid == 0)
      {
        freopen("/dev/null", "w", stderr);
        freopen("/dev/null", "w", stdout);
        execl("/bin/sh", "sh", "-c", (std::string("exec ") + MHBS_EXECUTABLE + " " + args + " --output " + dir).c_str(),
              (char *)nullptr);
        _exit(127);
      }
    if (pid < 0)
      return {"", false};
    const auto  until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::string work;
    while (std::chrono::steady_clock::now() < until)
      {
        work = working_dir_of(dir);
        if (!work.empty() && std::filesystem::exists(work + "/" + file))
          break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    return {work, WIFSIGNALED(status)};
  }
} // namespace mhbs::test
