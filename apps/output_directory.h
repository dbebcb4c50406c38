// The output directory of a command (`--output DIR`), under a policy that never
// loses a user's files (README "Output directories"):
//
// - results are written into a fresh sibling `DIR.tmp-<id>` and replace DIR only
//   when the command succeeds, by an atomic exchange of the two names (Linux
//   renameat2 RENAME_EXCHANGE), so a crash at any moment leaves either the old or
//   the new results under DIR, never neither and never a mixture;
// - DIR may be absent, an empty directory, or an earlier output of the same
//   command holding nothing but the files it wrote (its `.mhbs-output` manifest
//   lists them); anything else is refused unless `--overwrite`;
// - never, not even with --overwrite: `/`, the home directory, the current
//   directory or one of its parents, a directory that holds an input of the run,
//   a path that is not a directory, a mount point (no rename can replace it) or
//   a place that cannot be written (a read-only DIR or parent);
// - a run that dies leaves its `DIR.tmp-<id>`; while it runs it holds a lock on
//   `.lock` inside, so a later run knows it is dead: one that left a checkpoint
//   can be continued with `--resume` (the directory is adopted and finished),
//   any other is removed.
#pragma once

#include <string>
#include <vector>

namespace mhbs::app
{
  class OutputDirectory
  {
  public:
    struct Options
    {
      bool overwrite = false; ///< --overwrite: replace a directory the policy would keep
      bool resume    = false; ///< --resume: continue DIR from its newest checkpoint
    };

    /// `path` is the user's --output; `command` names the mhbs command. Only the
    /// `owner` (MPI rank 0) touches the file system. Nothing happens until open().
    OutputDirectory(std::string path, std::string command, Options options, bool owner = true);
    /// Removes the temporary directory unless committed (or kept for --resume),
    /// and the parent directories that open() created.
    ~OutputDirectory();
    OutputDirectory(const OutputDirectory &)            = delete;
    OutputDirectory &operator=(const OutputDirectory &) = delete;

    /// Owner only: checks the policy for DIR against the run's `inputs` (files or
    /// directories it reads; the directory it continues from may be DIR itself)
    /// and creates the working directory (or, with --resume, adopts the one of an
    /// interrupted run). Throws InputError with one line and changes nothing if
    /// the policy refuses.
    void open(const std::vector<std::string> &inputs);
    /// Non-owners: the working directory and resume source that the owner
    /// opened (MPI broadcast).
    void set_work_path(const std::string &work, const std::string &resume_from);

    /// Path of a file inside the working directory.
    std::string file(const std::string &name) const;
    /// With --resume: the directory holding the checkpoint to continue from (the
    /// working directory itself when an interrupted run was adopted, or DIR).
    const std::string &resume_from() const { return resume_from_; }

    /// Writes the manifest and swaps the working directory into DIR's place.
    void commit();
    /// After an interruption: keep the working directory if it holds a
    /// checkpoint (it can be resumed); returns whether it was kept.
    bool keep_if_resumable();

    const std::string &final_path() const { return user_path_; }
    const std::string &work_path() const { return work_; }

  private:
    std::string              user_path_, command_;
    std::string              target_;          ///< DIR, absolute, symbolic links resolved
    std::string              work_;            ///< the working directory
    std::string              resume_from_;     ///< see resume_from()
    std::vector<std::string> stale_;           ///< dead runs' working directories of DIR
    std::vector<std::string> created_parents_; ///< made by open(), deepest last
    Options                  options_;
    bool                     owner_     = true;
    bool                     committed_ = false;
    bool                     keep_      = false;
    int                      lock_fd_   = -1;

    void check_target(const std::vector<std::string> &inputs) const;
    void scan_siblings();
    void choose_resume_source();
  };

  /// fsync of every file and directory under `dir`, and of `dir`: its contents
  /// are on disk before a rename publishes them (power-cut safety of the swap).
  void sync_tree(const std::string &dir);

  /// Whether directory `dir` is the root of a mount (a file system or a bind
  /// mount): its mount differs from its parent's, so no rename can move or
  /// replace it (EBUSY). False if either cannot be examined.
  bool is_mount_point(const std::string &dir);

  /// Writes `text` to `path` through a temporary name and a rename.
  void write_file_atomically(const std::string &path, const std::string &text);
} // namespace mhbs::app
