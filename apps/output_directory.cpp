#include "apps/output_directory.h"

#include "micro/durable_file.h"
#include "micro/input_error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace mhbs::app
{
  namespace
  {
    constexpr const char *manifest_name = ".mhbs-output";
    constexpr const char *lock_name     = ".lock";

    /// `a` equals `b` or is one of its parents (both absolute and normalised).
    bool contains(const fs::path &a, const fs::path &b)
    {
      auto ia = a.begin(), ib = b.begin();
      for (; ia != a.end() && !ia->empty(); ++ia, ++ib)
        if (ib == b.end() || *ia != *ib)
          return false;
      return true;
    }

    fs::path resolved(const fs::path &p)
    {
      std::error_code ec;
      fs::path        r = fs::weakly_canonical(fs::absolute(p, ec), ec);
      if (ec || r.empty())
        r = fs::absolute(p).lexically_normal();
      // "a/b/" has an empty last component; drop it so that filename() is "b".
      if (!r.has_filename() && r.has_parent_path() && r != r.root_path())
        r = r.parent_path();
      return r;
    }

    /// The deepest existing directory of `p` (itself or a parent).
    fs::path existing_ancestor(fs::path p)
    {
      std::error_code ec;
      while (!p.empty() && p != p.root_path() && !fs::exists(p, ec))
        p = p.parent_path();
      return p.empty() ? fs::path("/") : p;
    }

    /// Why the results could not be put at `t`, before any work: "" if they can.
    /// The swap renames the working directory into t's place, so t must not be a
    /// mount point, and the working directory is made beside t (the parent must
    /// be writable), and the old results are removed from t (t must be writable).
    std::string unwritable_reason(const fs::path &t, bool exists)
    {
      if (exists && is_mount_point(t.string()))
        return "is a mount point, which the final rename cannot replace; allowed: a directory inside it, or "
               "another directory";
      const fs::path parent = existing_ancestor(t.parent_path());
      for (const fs::path &p : exists ? std::vector<fs::path>{parent, t} : std::vector<fs::path>{parent})
        if (::access(p.c_str(), W_OK) != 0)
          return "cannot be written (" + p.string() + ": " + std::strerror(errno) +
                 "); allowed: a directory in a writable place";
      return "";
    }

    struct Manifest
    {
      bool                  valid = false;
      std::string           command;
      std::set<std::string> files;
    };

    Manifest read_manifest(const fs::path &dir)
    {
      Manifest      m;
      std::ifstream in(dir / manifest_name);
      if (!in)
        return m;
      try
        {
          const auto j = nlohmann::json::parse(in);
          m.command    = j.at("command").get<std::string>();
          for (const auto &f : j.value("files", nlohmann::json::array()))
            m.files.insert(f.get<std::string>());
          m.valid = true;
        }
      catch (const std::exception &)
        {
          m.valid = false;
        }
      return m;
    }

    /// Every non-directory below `dir`, relative to it, without the bookkeeping files.
    std::vector<std::string> files_below(const fs::path &dir)
    {
      std::vector<std::string> out;
      std::error_code          ec;
      for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
           it.increment(ec))
        {
          if (it->is_directory(ec))
            continue;
          const std::string rel = fs::relative(it->path(), dir, ec).generic_string();
          if (rel != manifest_name && rel != lock_name)
            out.push_back(rel);
        }
      std::sort(out.begin(), out.end());
      return out;
    }

    /// Newest modification time of a checkpoint file (checkpoint*.h5 of wellbore,
    /// checkpoint*.json of campaign) in `dir` (min(): none). The
    /// file clock's epoch may lie in the future (libstdc++: 2174), so compare times,
    /// never their counts.
    fs::file_time_type newest_checkpoint(const fs::path &dir)
    {
      fs::file_time_type newest = fs::file_time_type::min();
      std::error_code    ec;
      for (const auto &e : fs::directory_iterator(dir, ec))
        {
          const std::string n    = e.path().filename().string();
          const auto        ends = [&](const std::string &x) {
            return n.size() > x.size() && n.compare(n.size() - x.size(), x.size(), x) == 0;
          };
          if (n.rfind("checkpoint", 0) == 0 && (ends(".h5") || ends(".json")))
            newest = std::max(newest, e.last_write_time(ec));
        }
      return newest;
    }

    bool has_checkpoint(const fs::path &dir) { return newest_checkpoint(dir) != fs::file_time_type::min(); }

    /// Takes the lock of a working directory; -1 if another live process holds it.
    int try_lock(const fs::path &dir, bool create)
    {
      const int fd = ::open((dir / lock_name).c_str(), O_RDWR | O_CLOEXEC | (create ? O_CREAT : 0), 0644);
      if (fd < 0)
        return create ? -2 : -3; // -3: no lock file (an interrupted mkdir, or not ours)
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
        {
          ::close(fd);
          return -1;
        }
      return fd;
    }

    /// Crash tests: MHBS_CRASH_AT=<name> kills the process at that point (SIGKILL:
    /// no handler, no cleanup), as a power cut would.
    void crash_point(const char *name)
    {
      if (const char *at = std::getenv("MHBS_CRASH_AT"); at && !std::strcmp(at, name))
        std::raise(SIGKILL);
    }

    void write_manifest(const fs::path &dir, const std::string &command, bool complete)
    {
      nlohmann::json j = {{"mhbs_output", 1}, {"command", command}, {"complete", complete}};
      if (complete)
        j["files"] = files_below(dir);
      write_file_atomically((dir / manifest_name).string(), j.dump(1) + "\n");
    }
  } // namespace

  OutputDirectory::OutputDirectory(std::string path, std::string command, Options options, bool owner)
    : user_path_(std::move(path))
    , command_(std::move(command))
    , options_(options)
    , owner_(owner)
  {
    while (user_path_.size() > 1 && user_path_.back() == '/')
      user_path_.pop_back();
  }

  OutputDirectory::~OutputDirectory()
  {
    if (!owner_ || committed_)
      return;
    if (lock_fd_ >= 0)
      ::close(lock_fd_);
    std::error_code ec;
    if (!keep_ && !work_.empty())
      fs::remove_all(work_, ec);
    for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it)
      fs::remove(*it, ec); // only if still empty
  }

  void OutputDirectory::check_target(const std::vector<std::string> &inputs) const
  {
    const fs::path t      = target_;
    auto           refuse = [&](const std::string &why) { throw InputError("--output", user_path_, why); };
    if (t == t.root_path())
      refuse("is the root directory; allowed: a new or empty directory, or an earlier output of mhbs " + command_);
    if (const char *home = std::getenv("HOME"); home && *home && resolved(home) == t)
      refuse("is the home directory; allowed: a new or empty directory, or an earlier output of mhbs " + command_);
    std::error_code ec;
    const fs::path  cwd = resolved(fs::current_path(ec));
    if (contains(t, cwd))
      refuse(std::string(t == cwd ? "is" : "contains") +
             " the current directory; allowed: a directory that holds neither the current directory nor an input");
    for (const auto &in : inputs)
      {
        const fs::path i = resolved(in);
        // The directory a run continues from may be DIR itself (same command, checked below).
        if (contains(t, i) && !(i == t && fs::is_directory(i, ec)))
          refuse("holds the input '" + in + "', which the run would replace; allowed: a directory that holds no input");
      }
    const auto st = fs::status(t, ec);
    if (!fs::exists(st))
      {
        if (const std::string why = unwritable_reason(t, false); !why.empty())
          refuse(why);
        return;
      }
    const std::string or_overwrite = " (--overwrite replaces it)";
    if (!fs::is_directory(st))
      refuse("exists and is not a directory; allowed: a new or empty directory, or an earlier output of mhbs " +
             command_);
    if (const std::string why = unwritable_reason(t, true); !why.empty())
      refuse(why);
    if (fs::is_empty(t, ec))
      return;
    if (options_.overwrite)
      return;
    const Manifest m = read_manifest(t);
    if (!m.valid)
      refuse("is a non-empty directory that mhbs did not write; allowed: a new or empty directory, or an earlier "
             "output of mhbs " +
             command_ + or_overwrite);
    if (m.command != command_)
      refuse("holds the output of 'mhbs " + m.command + "'; allowed: an earlier output of mhbs " + command_ +
             or_overwrite);
    for (const auto &f : files_below(t))
      if (!m.files.count(f))
        refuse("holds '" + f + "', which mhbs did not write; allowed: only the files of an earlier run" + or_overwrite);
  }

  void OutputDirectory::scan_siblings()
  {
    const fs::path    t = target_, parent = t.parent_path();
    const std::string prefix = t.filename().string() + ".tmp-";
    std::error_code   ec;
    if (!fs::is_directory(parent, ec))
      return;
    for (const auto &e : fs::directory_iterator(parent, ec))
      {
        const std::string n = e.path().filename().string();
        if (n.rfind(prefix, 0) != 0 || !e.is_directory(ec))
          continue;
        const int fd = try_lock(e.path(), false);
        if (fd == -1)
          throw InputError("--output", user_path_,
                           "another mhbs run is writing it (its working directory " + e.path().string() +
                               " is locked); allowed: wait for that run, or another --output");
        if (fd >= 0)
          ::close(fd);
        else if (read_manifest(e.path()).valid == false && !fs::is_empty(e.path(), ec))
          continue; // not a working directory of ours: leave it alone
        stale_.push_back(e.path().string());
      }
    std::sort(stale_.begin(), stale_.end());
  }

  void OutputDirectory::choose_resume_source()
  {
    std::string        best;
    fs::file_time_type best_time = fs::file_time_type::min();
    auto               consider  = [&](const std::string &dir) {
      if (read_manifest(dir).command != command_)
        return;
      if (const auto t = newest_checkpoint(dir); t > best_time)
        best = dir, best_time = t;
    };
    for (const auto &d : stale_)
      consider(d);
    std::error_code ec;
    if (fs::is_directory(target_, ec))
      consider(target_);
    if (best.empty())
      throw InputError("--resume", user_path_,
                       "nothing to continue: neither an interrupted run nor a checkpoint of mhbs " + command_ +
                           " there; allowed: run without --resume");
    resume_from_ = best;
    if (best != target_)
      {
        work_ = best; // adopt the interrupted run's directory and finish it
        keep_ = true; // never delete it if this attempt fails too
        stale_.erase(std::find(stale_.begin(), stale_.end(), best));
      }
  }

  void OutputDirectory::open(const std::vector<std::string> &inputs)
  {
    target_ = resolved(user_path_).string();
    check_target(inputs);
    scan_siblings();
    if (options_.resume)
      choose_resume_source();

    // A run's explicit input (restart/directory = an interrupted run) is never swept.
    for (const auto &in : inputs)
      stale_.erase(std::remove(stale_.begin(), stale_.end(), resolved(in).string()), stale_.end());
    std::error_code ec;
    // Working directories of dead runs: those without a checkpoint hold nothing
    // worth keeping; those with one stay until this run succeeds.
    std::vector<std::string> resumable;
    for (const auto &d : stale_)
      if (has_checkpoint(d) && read_manifest(d).command == command_)
        resumable.push_back(d);
      else
        fs::remove_all(d, ec);
    stale_ = resumable;
    for (const auto &d : stale_)
      std::cerr << "mhbs: note: " << d << " holds an interrupted run; this run replaces it (--resume continues it)\n";

    if (work_.empty())
      {
        // Parents first, remembering which ones this run made (removed again on failure).
        std::vector<fs::path> missing;
        for (fs::path p = fs::path(target_).parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path())
          missing.push_back(p);
        for (auto it = missing.rbegin(); it != missing.rend(); ++it)
          {
            if (!fs::create_directory(*it, ec) && ec)
              throw InputError("--output", user_path_,
                               "cannot create the directory " + it->string() + ": " + ec.message());
            created_parents_.push_back(it->string());
          }
        const std::string base = target_ + ".tmp-" + std::to_string(::getpid());
        work_                  = base;
        for (int k = 1; fs::exists(work_, ec); ++k)
          work_ = base + "-" + std::to_string(k);
        if (!fs::create_directory(work_, ec))
          {
            work_.clear();
            throw InputError("--output", user_path_, "cannot create the output directory: " + ec.message());
          }
      }
    lock_fd_ = try_lock(work_, true);
    if (lock_fd_ < 0)
      throw InputError("--output", user_path_, "cannot lock the working directory " + work_);
    write_manifest(work_, command_, false);
  }

  void OutputDirectory::set_work_path(const std::string &work, const std::string &resume_from)
  {
    work_        = work;
    resume_from_ = resume_from;
  }

  std::string OutputDirectory::file(const std::string &name) const { return work_ + "/" + name; }

  bool OutputDirectory::keep_if_resumable()
  {
    if (owner_ && !work_.empty() && has_checkpoint(work_))
      keep_ = true;
    return keep_;
  }

  void OutputDirectory::commit()
  {
    write_manifest(work_, command_, true);
    std::error_code ec;
    fs::remove(fs::path(work_) / lock_name, ec);
    sync_tree(work_); // a power cut after the swap must find the files' data, not empty names
    crash_point("swap");
    if (!fs::exists(fs::symlink_status(target_, ec)))
      {
        if (std::rename(work_.c_str(), target_.c_str()) != 0)
          throw InputError("--output", user_path_,
                           std::string("cannot move results into place: ") + std::strerror(errno));
      }
    else if (::renameat2(AT_FDCWD, work_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0)
      fs::remove_all(work_, ec); // the old results, now under the working name
    else if (errno == EINVAL || errno == ENOSYS)
      {
        // No atomic exchange on this file system: move the old results aside
        // first, so that a crash in between leaves them under DIR.old-<pid>.
        const std::string aside = target_ + ".old-" + std::to_string(::getpid());
        if (std::rename(target_.c_str(), aside.c_str()) != 0 || std::rename(work_.c_str(), target_.c_str()) != 0)
          throw InputError("--output", user_path_,
                           std::string("cannot move results into place: ") + std::strerror(errno));
        fs::remove_all(aside, ec);
      }
    else
      throw InputError("--output", user_path_, std::string("cannot move results into place: ") + std::strerror(errno));
    const std::string parent = fs::path(target_).parent_path().string();
    sync_directory(parent.empty() ? "." : parent); // the swap itself
    if (lock_fd_ >= 0)
      ::close(lock_fd_), lock_fd_ = -1;
    committed_ = true;
    for (const auto &d : stale_) // superseded interrupted runs
      fs::remove_all(d, ec);
  }

  void sync_tree(const std::string &dir)
  {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_regular_file(ec))
        sync_file(it->path().string());
      else if (it->is_directory(ec))
        sync_directory(it->path().string());
    sync_directory(dir);
  }

  bool is_mount_point(const std::string &dir)
  {
    // The mount id tells bind mounts apart too (same device as the parent);
    // kernels before 5.8 report none: then the device numbers decide.
    struct statx a
    {
    }, b{};
    const std::string parent = dir + "/..";
    if (::statx(AT_FDCWD, dir.c_str(), 0, STATX_MNT_ID, &a) != 0 ||
        ::statx(AT_FDCWD, parent.c_str(), 0, STATX_MNT_ID, &b) != 0)
      return false;
    if ((a.stx_mask & STATX_MNT_ID) && (b.stx_mask & STATX_MNT_ID))
      return a.stx_mnt_id != b.stx_mnt_id;
    return a.stx_dev_major != b.stx_dev_major || a.stx_dev_minor != b.stx_dev_minor;
  }

  void write_file_atomically(const std::string &path, const std::string &text)
  {
    const std::string tmp = path + ".part";
    {
      std::ofstream out(tmp);
      out << text;
      out.flush();
      if (!out)
        throw InputError("cannot write '" + path + "'");
    }
    sync_file(tmp);
    rename_durably(tmp, path);
  }
} // namespace mhbs::app
