// The output directory of a command, written atomically: files go to a temporary
// sibling directory that is renamed into place only when the command succeeds, so
// a failed run leaves no partial output (SPEC §8).
#pragma once

#include <string>

namespace mhbs::app
{
  class OutputDirectory
  {
  public:
    /// `final_path` is the user's --output; nothing is created until open().
    /// `tag` makes the temporary name unique (the same on every MPI rank); only the
    /// `owner` (rank 0) creates, commits or cleans up.
    OutputDirectory(std::string final_path, const std::string &tag, bool owner = true);
    ~OutputDirectory(); ///< removes the temporary directory unless committed

    void open(); ///< creates the temporary directory
    /// Path of a file inside the (temporary) directory.
    std::string file(const std::string &name) const;
    /// Replaces `final_path` by the temporary directory.
    void commit();

    const std::string &final_path() const { return final_; }
    const std::string &work_path() const { return tmp_; }

  private:
    std::string final_, tmp_;
    bool        owner_     = true;
    bool        committed_ = false;
  };

  /// Writes `text` to `path` through a temporary name and a rename.
  void write_file_atomically(const std::string &path, const std::string &text);
} // namespace mhbs::app
