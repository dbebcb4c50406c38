#include "apps/output_directory.h"

#include "micro/input_error.h"

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace mhbs::app
{
  OutputDirectory::OutputDirectory(std::string final_path, const std::string &tag, bool owner)
    : final_(std::move(final_path))
    , owner_(owner)
  {
    while (final_.size() > 1 && final_.back() == '/')
      final_.pop_back();
    tmp_ = final_ + ".tmp-" + tag;
  }

  OutputDirectory::~OutputDirectory()
  {
    if (owner_ && !committed_ && !tmp_.empty())
      {
        std::error_code ec;
        fs::remove_all(tmp_, ec);
      }
  }

  void OutputDirectory::open()
  {
    std::error_code ec;
    const fs::path  parent = fs::path(final_).parent_path();
    if (!parent.empty())
      fs::create_directories(parent, ec);
    fs::remove_all(tmp_, ec);
    if (!fs::create_directories(tmp_, ec) && ec)
      throw InputError("output", final_, "cannot create the output directory: " + ec.message());
  }

  std::string OutputDirectory::file(const std::string &name) const { return tmp_ + "/" + name; }

  void OutputDirectory::commit()
  {
    std::error_code ec;
    fs::remove_all(final_, ec);
    fs::rename(tmp_, final_, ec);
    if (ec)
      throw InputError("output", final_, "cannot move results into place: " + ec.message());
    committed_ = true;
  }

  void write_file_atomically(const std::string &path, const std::string &text)
  {
    const std::string tmp = path + ".part";
    {
      std::ofstream out(tmp);
      out << text;
      if (!out)
        throw InputError("cannot write '" + path + "'");
    }
    fs::rename(tmp, path);
  }
} // namespace mhbs::app
