// Runs the `mhbs` program (optionally under mpirun) and captures exit code,
// stdout and stderr — for the end-to-end tests.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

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

  /// A fresh (non-existent) output directory under the test temp dir.
  inline std::string fresh_output_dir(const std::string &name)
  {
    const std::string d = testing::TempDir() + "mhbs_cli_" + test_id() + "_" + name;
    std::filesystem::remove_all(d);
    return d;
  }
} // namespace mhbs::test
